"""A box in the hand's path (the issue "Safe in contact"): configs/fr3.yaml on franky-sim's MuJoCo FR3 (fr3.xml,
``plant.mjcf``) with a 6 cm box where the hand passes, with the collision detector (``safety.collision``, on by
default for a MuJoCo file) and without it. Prints the first contact (MuJoCo's), when the run stopped and why, the
largest contact force, and, without the detector, how long the arm pushed.

    python benchmarks/collision_box.py [--at 2.74] [--duration 6]

A measurement, not a test: nothing here asserts (tests/test_collision_guard.py asserts the same scene's bounds).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.sim.loop import simulate_sampled

ROOT = Path(__file__).resolve().parents[1]
HALF = 0.03  #: the box's half size [m]


def box_scene(at: np.ndarray, out: Path, half: float = HALF) -> Path:
    """franky-sim's fr3.xml with a fixed box of half size ``half`` centred at ``at`` (world frame), its meshes
    beside it (``meshes/``, linked to franky-sim's, as the MuJoCo-file plant finds fr3.xml's)."""
    import franky_sim

    src = Path(franky_sim.__file__).parent / "assets" / "fr3.xml"
    text = src.read_text()
    if not (out.parent / "meshes").exists():
        (out.parent / "meshes").symlink_to(src.parent / "meshes", target_is_directory=True)
    box = (f'<body name="box" pos="{at[0]:.6f} {at[1]:.6f} {at[2]:.6f}"><geom name="box" type="box" '
           f'size="{half} {half} {half}" rgba="0.8 0.2 0.2 1"/></body>\n    </worldbody>')  # fmt: skip
    out.write_text(text.replace("</worldbody>", box, 1))
    return out


def hand_at(t: float, config: Path = ROOT / "configs" / "fr3.yaml") -> np.ndarray:
    """Where configs/fr3.yaml's reference puts the hand's TCP (fr3_hand_tcp) at ``t``."""
    import pinocchio as pin

    cfg = load_config(config)
    robot = load_model(gp.find_robot("fr3").urdf, cfg)
    ref = cfg.build(robot).controller.reference
    fid = robot.model.getFrameId("fr3_hand_tcp")
    q = robot.configuration(ref(t).q)
    pin.framesForwardKinematics(robot.model, robot.data, q)
    return np.array(robot.data.oMf[fid].translation)


class Watched:
    """The MuJoCo-file plant, its contacts with the box watched: the first one's time and the largest force."""

    def __init__(self, plant):
        self.inner, self.first, self.force, self.touching = plant, None, 0.0, []
        self.box = plant._mj.mj_name2id(plant.model, plant._mj.mjtObj.mjOBJ_GEOM, "box")

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def advance(self, F, h):
        self.inner.advance(F, h)
        d, mj = self.inner.data, self.inner._mj
        f = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            if self.box in (c.geom1, c.geom2):
                w = np.zeros(6)
                mj.mj_contactForce(self.inner.model, d, i, w)
                f += abs(w[0])
        if f > 0:
            self.touching.append(self.inner.t)
            if self.first is None:
                self.first = self.inner.t
        self.force = max(self.force, f)


def run(scene: Path, duration: float, *sets: str):
    cfg = load_config(ROOT / "configs" / "fr3.yaml", ["plant.engine=mujoco", f"plant.mjcf={scene}",
                                                      f"simulation.duration={duration}", *sets])  # fmt: skip
    robot = load_model(gp.find_robot("fr3").urdf, cfg)
    r = cfg.build(robot)
    plant = Watched(r.make_plant())
    res = simulate_sampled(r.controller, plant, r.q0, r.u0, r.options, r.loop, safety=r.safety)
    return res, plant


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--at", type=float, default=2.74, help="the box is where the reference puts the hand then [s]")
    p.add_argument("--duration", type=float, default=6.0)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        scene = box_scene(hand_at(args.at), Path(tmp) / "fr3_box.xml")
        for label, sets in (("with the detector (the default)", ()),
                            ("without it (safety.collision.enabled=false)", ("safety.collision={enabled: false}",))):
            res, plant = run(scene, args.duration, *sets)
            pushed = (plant.touching[-1] - plant.first) if plant.touching else 0.0
            first = f"{plant.first:.4f} s" if plant.first is not None else "none"
            print(f"{label}: first contact {first}; status {res.status} at t = {res.final_time:.4f} s"
                  + (f" ({1e3 * (res.final_time - plant.first):.1f} ms after it)" if plant.first is not None else "")
                  + f"; largest contact force {plant.force:.4g} N; in contact over {1e3 * pushed:.0f} ms"
                  + (f"\n  {res.message}" if res.message else ""), flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
