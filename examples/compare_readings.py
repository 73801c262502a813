"""Run the paper's RP example under each reading of the paper and print a table.

Every reading is the law as printed (``guard: none``) with the paper's Q = 60 I (126); the
last row is configs/rp.yaml as shipped (the ``feedforward`` guard, Q = 2.5 I, see docs/robustness.md's
"Bounded at the goal") with the paper's other readings.

    python examples/compare_readings.py [--duration 40] [--jobs 2]

For each reading: status, |e_q| at t = 5, 10, 20, 40 s, the peak |F| per joint, and the
worst servo-constraint leak |A P_leak| (only the literal gain has one).
"""

from __future__ import annotations

import argparse
import copy
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import yaml

from gid_pin import from_mapping, load_urdf, simulate

ROOT = Path(__file__).resolve().parents[1]
READINGS = {
    "default": {},
    "nullspace_gain: literal": {"nullspace_gain": "literal"},
    "reference_velocity: desired": {"reference_velocity": "desired"},
    "reference_inverse: dsgi": {"reference_inverse": "dsgi"},
    "scaling: squared": {"scaling": "squared"},
    "scaling: none (exact CCGI)": {"scaling": "none"},
    "beta: 0 (no damped CCNP)": {"beta": 0.0},
    "guard: feedforward, Q = 2.5 I (configs/rp.yaml)": {"guard": "feedforward", "Q": 2.5},
}


def run_one(args):
    label, change, duration = args
    data = yaml.safe_load((ROOT / "configs" / "rp.yaml").read_text())
    data = copy.deepcopy(data)
    data["controller"].update({"guard": "none", "Q": 60, **change})  # the paper's law and its Q = 60 I (126)
    data["simulation"]["duration"] = duration
    robot = load_urdf(ROOT / "urdf" / "rp.urdf")
    run = from_mapping(data).build(robot)
    res = simulate(run.controller, run.q0, run.u0, run.options)
    errs = {t: res.error_norm_at(t) if t <= res.final_time + 1e-9 else float("nan") for t in (5, 10, 20, 40)}
    peak = {j: float(abs(res.F[:, i]).max()) for i, j in enumerate(res.joint_names)}
    return label, res.status, res.final_time, errs, peak, res.message


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=40.0)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    jobs = [(label, change, a.duration) for label, change in READINGS.items()]
    with ProcessPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(run_one, jobs))
    print("| reading | status | |e_q(5)| | |e_q(10)| | |e_q(20)| | |e_q(40)| | peak |F_theta| [N m] | peak |F_d| [N] |")
    print("|---|---|---|---|---|---|---|---|")
    for label, status, t_end, errs, peak, msg in rows:
        st = status if status == "ok" else f"{status} at {t_end:.3g} s ({msg})"
        e = " | ".join(f"{errs[t]:.2e}" for t in (5, 10, 20, 40))
        print(f"| {label} | {st} | {e} | {peak['theta']:.1f} | {peak['d']:.1f} |")


if __name__ == "__main__":
    main()
