"""How far the momentum observer's residual leaves its baseline without a contact: the peak of |r - r_b| per
joint over runs of the shipped configs on their plants (the collision detector of gid_pin/sim/collision_guard.py
with ``reaction: none``), against the default threshold (0.2 x the effort limit). The thresholds' measurement
of docs/safety.md.

    python benchmarks/collision_thresholds.py [--duration 10]

A measurement, not a test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.studies.robustness import cases

ROOT = Path(__file__).resolve().parents[1]
ARMS = [("fr3", "fr3", "fr3_hand"), ("fr3", "fr3_task", "fr3_hand"), ("fr3", "fr3_waypoints", "fr3_hand"),
        ("panda", "panda", "panda_hand"), ("panda", "panda_task", "panda_hand"), ("ur5", "ur5", "wrist_3_link"),
        ("ur5", "ur5_task", "wrist_3_link")]  # fmt: skip


def fr3_xml() -> str | None:
    try:
        import franky_sim
    except ImportError:
        return None
    return str(Path(franky_sim.__file__).parent / "assets" / "fr3.xml")


def peak(robot_name: str, config: str, sets: list[str], duration: float) -> tuple[np.ndarray, np.ndarray, str]:
    urdf = gp.find_robot(robot_name).urdf
    cfg = load_config(ROOT / "configs" / f"{config}.yaml",
                      [f"simulation.duration={duration}", "safety.collision={enabled: true, reaction: none}", *sets])
    robot = load_model(urdf, cfg)
    res = cfg.build(robot).simulate()
    c = res.safety["collision"]
    return np.array(c["peak"]), np.array(c["threshold"]), res.status


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0)
    args = p.parse_args()
    worst = 0.0
    for robot_name, config, link in ARMS:
        effort = load_model(gp.find_robot(robot_name).urdf, load_config(ROOT / "configs" / f"{config}.yaml"))
        realistic = next(c for c in cases(link, None, effort.effort_limits()) if c.name == "realistic")
        plants = [("pinocchio nominal", []), ("pinocchio realistic", list(realistic.overrides)),
                  ("mujoco (URDF)", ["plant.engine=mujoco"])]  # fmt: skip
        if robot_name == "fr3" and fr3_xml():
            plants.append(("mujoco fr3.xml", ["plant.engine=mujoco", f"plant.mjcf={fr3_xml()}"]))
        for name, sets in plants:
            try:
                pk, th, status = peak(robot_name, config, sets, args.duration)
            except gp.GIDError as exc:
                print(f"{config:14s} {name:20s} not run: {exc}")
                continue
            ratio = pk / th
            worst = max(worst, float(np.max(ratio)))
            j = int(np.argmax(ratio))
            print(f"{config:14s} {name:20s} {status:9s} peak/threshold max {ratio[j]:.3f} (joint {j + 1}: "
                  f"{pk[j]:.3g} of {th[j]:.3g}); peaks " + " ".join(f"{x:.3g}" for x in pk), flush=True)
    print(f"worst peak / threshold: {worst:.3f}" if math.isfinite(worst) else "")


if __name__ == "__main__":
    main()
