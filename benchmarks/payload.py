"""A payload the arm carries (the issue "Safe in contact", item 2): configs/fr3.yaml on franky-sim's MuJoCo FR3
(fr3.xml as ``plant.mjcf``) with a 1 kg body fixed 5 cm beyond the hand, the controller's model without it and
with it (``robot.payload``). Prints the largest ‖e_q‖ of the last 10 s of each.

    python benchmarks/payload.py [--mass 1.0] [--duration 30]

A measurement, not a test: nothing here asserts (tests/test_payload.py asserts the model's side).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import gid_pin as gp
from gid_pin.config.config import load_config, load_model

ROOT = Path(__file__).resolve().parents[1]


def payload_scene(mass: float, out: Path, offset: float = 0.05) -> Path:
    """fr3.xml with a body of ``mass`` [kg] fixed ``offset`` [m] along the hand's z (its meshes linked beside)."""
    import franky_sim

    src = Path(franky_sim.__file__).parent / "assets" / "fr3.xml"
    text = src.read_text()
    head = text.index('<body name="hand"')
    close = text.index(">", head) + 1
    load = (f'<body name="load" pos="0 0 {offset}"><inertial pos="0 0 0" mass="{mass}" '
            'diaginertia="1e-4 1e-4 1e-4"/></body>')  # fmt: skip
    out.write_text(text[:close] + load + text[close:])
    if not (out.parent / "meshes").exists():
        (out.parent / "meshes").symlink_to(src.parent / "meshes", target_is_directory=True)
    return out


def tail(scene: Path, duration: float, *sets: str) -> tuple[str, float]:
    cfg = load_config(ROOT / "configs" / "fr3.yaml", ["plant.engine=mujoco", f"plant.mjcf={scene}",
                                                      f"simulation.duration={duration}", *sets])  # fmt: skip
    res = cfg.build(load_model(gp.find_robot("fr3").urdf, cfg)).simulate()
    e = np.linalg.norm(res.e_q, axis=1)
    return res.status, float(e[res.t >= res.t[-1] - 10.0].max())


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mass", type=float, default=1.0)
    p.add_argument("--duration", type=float, default=30.0)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        scene = payload_scene(args.mass, Path(tmp) / "fr3_load.xml")
        given = f"robot.payload={{mass: {args.mass}, com: [0, 0, 0.05], link: fr3_hand}}"
        for label, sets in (("the model without it", ()), ("robot.payload given", (given,))):
            status, worst = tail(scene, args.duration, *sets)
            print(f"{args.mass:g} kg beyond the hand, {label}: {status}, max |e_q| over the last 10 s {worst:.3e} rad",
                  flush=True)


if __name__ == "__main__":
    main()
