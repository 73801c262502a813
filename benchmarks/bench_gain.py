"""Benchmark: the closed-form gain against the Kronecker solve of (70), side by side in one run.

    python benchmarks/bench_gain.py

Prints, for each n, the time per call of each and their ratio; and the cost of one
evaluation of the whole law on the RP arm and on the Panda (7 joints) with each solver.
Times are medians of repeated runs, BLAS pinned to one thread; read the ratios, not the
absolute numbers (the machine is shared).
"""

from __future__ import annotations

import statistics
import timeit
from pathlib import Path

import numpy as np
from example_robot_data import robots_loader
from threadpoolctl import threadpool_limits

import gid_pin as gp
from gid_pin import law

ROOT = Path(__file__).resolve().parents[1]


def per_call(fn, number):
    return statistics.median(timeit.repeat(fn, number=number, repeat=5)) / number


def gain_table():
    print("| n | closed form [us] | Kronecker (70) [us] | Kronecker / closed |")
    print("|---|---|---|---|")
    rng = np.random.default_rng(0)
    for n in (2, 7, 15, 30):
        A, R = rng.normal(size=n), rng.normal(size=(n, n))
        Pt = law.perturbed_nullprojector(A, 0.9)
        number = 2000 if n < 15 else 20
        tc = per_call(lambda A=A, R=R: law.nullprojected_gain(A, 0.9, R), 2000)
        tk = per_call(lambda Pt=Pt, R=R: law.nullprojected_gain_kronecker(Pt, R), number)
        print(f"| {n} | {tc * 1e6:.1f} | {tk * 1e6:.1f} | {tk / tc:.1f} |")


def law_table():
    print("\n| arm | law, closed form [us] | law, Kronecker [us] | ratio |")
    print("|---|---|---|---|")
    rp = gp.load_urdf(ROOT / "urdf" / "rp.urdf")
    panda = gp.load_urdf(
        robots_loader.ROBOTS["panda"]().df_path, locked_joints={"panda_finger_joint1": 0, "panda_finger_joint2": 0}
    )
    for name, robot, ref in (
        ("RP (n=2)", rp, gp.PaperRPReference()),
        ("Panda (n=7)", panda, gp.Sinusoid(np.zeros(7), 0.3 * np.ones(7), 0.2 * np.ones(7), np.zeros(7))),
    ):
        n = robot.nv
        q = robot.configuration(np.full(n, 0.4))
        u, u_r = np.full(n, 0.1), np.full(n, 0.2)
        times = []
        for solver in ("closed_form", "kronecker"):
            ctrl = gp.GIDController(robot, ref, gp.GIDParameters(Q=60 * np.eye(n), sylvester=solver))
            times.append(per_call(lambda c=ctrl, q=q, u=u, u_r=u_r: c(0.3, q, u, u_r), 500))
        print(f"| {name} | {times[0] * 1e6:.0f} | {times[1] * 1e6:.0f} | {times[1] / times[0]:.2f} |")


if __name__ == "__main__":
    with threadpool_limits(limits=1, user_api="blas"):
        gain_table()
        law_table()
