"""A planner's trajectory as the reference: a 50 Hz joint-space plan in a CSV file, tracked by the default controller.

    python examples/planner_csv.py --write          # (re)write planner_ur5.csv and planner_panda.csv here
    gid-sim --robot ur5 --config examples/planner_ur5.yaml
    gid-sim --robot panda --config examples/planner_panda.yaml
    python examples/planner_csv.py                  # the same runs through the library: the same numbers

The plans are what a sampling planner's smoothed output looks like: a few waypoints in joint space, joined by
minimum-jerk segments, sampled at 50 Hz, positions only (the config's reference.type: csv interpolates them with a
clamped cubic spline, C^2, at rest at both ends).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
#: the plans' waypoints [rad] (inside each arm's limits), 4 s at 50 Hz
WAYPOINTS = {
    "ur5": [[0.0, -1.2, 1.4, -1.6, -1.5, 0.0], [0.4, -1.0, 1.2, -1.3, -1.3, 0.5], [0.2, -1.4, 1.7, -1.8, -1.6, 0.9],
            [-0.3, -1.1, 1.3, -1.5, -1.4, 0.3]],
    "panda": [[0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8], [0.3, -0.1, 0.2, -1.8, 0.3, 1.6, 1.1],
              [-0.2, -0.4, 0.4, -2.2, -0.2, 2.0, 0.6], [0.1, -0.2, -0.1, -1.9, 0.1, 1.7, 0.9]],
}  # fmt: skip
RATE, DURATION = 50.0, 4.0


def plan(points: list[list[float]]) -> tuple[np.ndarray, np.ndarray]:
    """(t, q): minimum-jerk segments through the waypoints, sampled at RATE over DURATION."""
    p = np.array(points)
    t = np.arange(0.0, DURATION + 1e-9, 1.0 / RATE)
    seg = DURATION / (len(p) - 1)
    k = np.minimum((t // seg).astype(int), len(p) - 2)
    s = np.clip((t - k * seg) / seg, 0.0, 1.0)
    w = s**3 * (10 - 15 * s + 6 * s * s)
    return t, p[k] + w[:, None] * (p[k + 1] - p[k])


def write(robot: str) -> Path:
    import gid_pin as gp

    names = gp.load_urdf(gp.find_robot(robot).urdf, {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
                         if robot == "panda" else None).joint_names  # fmt: skip
    t, q = plan(WAYPOINTS[robot])
    path = HERE / f"planner_{robot}.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["t", *names])
        for ti, qi in zip(t, q, strict=True):
            w.writerow([f"{ti:.3f}", *(f"{x:.6f}" for x in qi)])
    return path


def run(robot: str) -> float:
    """The plan's run through the library, as gid-sim runs it: the tail's largest |e_q| [rad]."""
    import gid_pin as gp
    from gid_pin.config.config import load_config, load_model

    cfg = load_config(HERE / f"planner_{robot}.yaml")
    res = cfg.build(load_model(gp.find_robot(robot).urdf, cfg)).simulate()
    return res.tail_max(3.0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--write", action="store_true", help="write the CSV files")
    args = p.parse_args(argv)
    for robot in WAYPOINTS:
        if args.write:
            print(f"wrote {write(robot)}")
        else:
            print(f"{robot}: the last 3 s within {run(robot):.3e} rad of the plan")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
