"""Benchmark: the GID step beside its own Pinocchio calls, side by side in one run.

    python benchmarks/bench_step.py            # the full table (a few minutes)
    python benchmarks/bench_step.py --quick    # a smoke run (seconds): RP and a 2-link chain, few repetitions

For each model (RP arm, UR5, Panda with fingers locked, serial chains of n revolute links,
talos_full with a fixed base), medians of repeated calls, BLAS pinned to one thread:

- ``calls made``: the two Pinocchio calls the fast path makes, each timed alone from Python and
  summed (nonLinearEffects, computeRNEADerivatives, which also gives M); the four calls of the
  paper's objects (with crba and computeGeneralizedGravity) are printed below the table;
- ``GID law``: one evaluation of the law (closed-form gain, :mod:`gid_pin.control.fastlaw`);
  ``step()``: the public ``step()`` around it (argument checks, the watchdog, the u_r update);
  ``ref``: the law on the reference path; ``Kron``: with the Kronecker-sum gain of (70) (up to
  n = 30);
- ``CT``: one computed-torque step M (q_r_ddot - Kd e_dot - Kp e) + C + G, one RNEA call
  (the reference sampled and the error formed, as the GID step does);
- ``RK4``: one closed-loop RK4 step (four law evaluations, four ABA), and the real-time
  factor RTF = simulated s / wall s of a 10 s run at 1 ms;
- the gain alone: the compiled closed form against the Kronecker solve (70).

Then it fits the exponent of the GID step's cost against n over the chains n = 10..50.
Read the ratios, not the absolute numbers: the machine is shared.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import time
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
from models import benchmark_models  # noqa: E402

import gid_pin as gp  # noqa: E402
from gid_pin.control import fastlaw, law  # noqa: E402


def per_call(fn, budget: float) -> float:
    """Median time per call [s] over 5 repeats, each repeat sized to about budget/5 seconds."""
    fn()
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    number = max(1, int(budget / 5 / one))
    return statistics.median(timeit.repeat(fn, number=number, repeat=5)) / number


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import scipy

    versions = (f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
                f"pinocchio {pin.__version__}, numba {numba.__version__}")  # fmt: skip
    return f"{cpu}, {os.cpu_count()} cores; {versions}; BLAS 1 thread"


def bench_model(name: str, robot: gp.RobotModel, budget: float, rtf_duration: float, kron_max_n: int) -> dict:
    n = robot.nv
    m, d = robot.model, robot.data
    ref = gp.default_reference(robot)
    rng = np.random.default_rng(1)
    t = 0.3
    q = robot.configuration(ref(t).q + 0.3 * rng.normal(size=n) / math.sqrt(n))
    u, u_r, z = 0.5 * rng.normal(size=n), 0.5 * rng.normal(size=n), np.zeros(n)
    params = gp.GIDParameters(Q=60 * np.eye(n), a1=6.0, a2=8.0)
    fast = gp.GIDController(robot, ref, params)
    slow = gp.GIDController(robot, ref, params, implementation="reference")
    row = {"model": name, "n": n}
    calls = {
        "crba": lambda: pin.crba(m, d, q),
        "nle": lambda: pin.nonLinearEffects(m, d, q, u),
        "gravity": lambda: pin.computeGeneralizedGravity(m, d, q),
        "rnea_derivatives": lambda: pin.computeRNEADerivatives(m, d, q, u_r, z),
    }
    row.update({k: per_call(f, budget / 8) for k, f in calls.items()})
    row["pin"] = sum(row[k] for k in calls)
    row["made"] = row["nle"] + row["rnea_derivatives"]  # what the fast path calls (M comes with the derivatives)
    row["gid"] = per_call(lambda: fast(t, q, u, u_r), budget / 4)
    fast.reset(0.0, q, u)
    # the benchmark's state asks some chains for more than 10 x their effort limits: a watchdog with infinite
    # bounds does the same work per step (its compiled check runs all the same) and never trips
    fast.watchdog = gp.Watchdog(force_factor=math.inf, error_bound=math.inf)

    def public_step():  # the public step(), its checks and u_r update included (u_r put back: same work each call)
        fast._u_r = u_r
        fast.step(t, q, u, 1e-3)

    row["step"] = per_call(public_step, budget / 4)
    row["gid_reference"] = per_call(lambda: slow(t, q, u, u_r), budget / 8)
    if n <= kron_max_n:
        kron = gp.GIDController(robot, ref, gp.GIDParameters(Q=60 * np.eye(n), a1=6.0, a2=8.0, sylvester="kronecker"))
        row["kron"] = per_call(lambda: kron(t, q, u, u_r), budget / 8)
    Kp, Kd = 16.0, 8.0

    def computed_torque():
        r = ref(t)
        e = robot.difference(robot.configuration(r.q), q) if not robot.flat else q - r.q
        return pin.rnea(m, d, q, u, r.qdd - Kd * (u - r.qd) - Kp * e)

    row["ct"] = per_call(computed_torque, budget / 8)
    opts = gp.SimulationOptions(duration=rtf_duration, dt=1e-3, log_interval=max(0.01, rtf_duration / 100))
    x0 = robot.configuration(ref(0.0).q + 0.1)
    res = gp.simulate(fast, x0, np.zeros(n), opts)
    row["rk4"] = res.wall_time_s / res.steps
    row["rtf"] = res.final_time / res.wall_time_s
    row["status"] = res.status
    return row


def gain_rows(budget: float, sizes) -> list[dict]:
    rows = []
    rng = np.random.default_rng(0)
    for n in sizes:
        A, R = rng.normal(size=n), rng.normal(size=(n, n))
        nrm2 = float(A @ A)
        Pt = law.perturbed_nullprojector(A, 0.9)
        fastlaw.closed_form_gain(A, nrm2, 0.9, R, law.A_ZERO, law.SINGULAR_TOL)
        rows.append({
            "n": n,
            "compiled": per_call(lambda A=A, R=R, s=nrm2: fastlaw.closed_form_gain(A, s, 0.9, R, 1e-300, 1e-12),
                                 budget),
            "numpy": per_call(lambda A=A, R=R: law.nullprojected_gain(A, 0.9, R), budget),
            "kron": per_call(lambda Pt=Pt, R=R: law.nullprojected_gain_kronecker(Pt, R), budget),
        })  # fmt: skip
    return rows


def us(x: float | None) -> str:
    return "-" if x is None else (f"{x * 1e6:.1f}" if x < 1e-2 else f"{x * 1e6:.0f}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: RP and a 2-link chain, short budgets")
    ap.add_argument("--budget", type=float, default=2.0, help="seconds of timing per quantity and model")
    ap.add_argument("--rtf-duration", type=float, default=10.0, help="simulated seconds for the real-time factor")
    args = ap.parse_args(argv)
    if args.quick:
        args.budget, args.rtf_duration = 0.05, 0.05
        models = benchmark_models(chain_sizes=(2,), talos=False)
        models = {k: models[k] for k in ("rp", "chain2")}
        gain_sizes = (2, 7)
    else:
        models = benchmark_models()
        gain_sizes = (2, 7, 15, 30)
    print(machine())
    with threadpool_limits(limits=1, user_api="blas"):
        fastlaw.step  # noqa: B018
        warm = next(iter(models.values()))  # compile the kernel before timing anything
        gp.GIDController(warm, gp.default_reference(warm), gp.GIDParameters(Q=np.eye(warm.nv)))(
            0.0, warm.neutral, np.zeros(warm.nv), np.zeros(warm.nv)
        )
        rows = [bench_model(k, v, args.budget, args.rtf_duration, kron_max_n=30) for k, v in models.items()]
        grows = gain_rows(args.budget / 4, gain_sizes)

    print(
        "\n| model | n | calls made [us] | GID law [us] | law / calls | step() [us] | step() / law "
        "| step() / calls | reference path [us] | Kronecker step [us] | Kronecker / GID | computed torque [us] "
        "| GID / CT | RK4 step [us] | RTF |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        kron = r.get("kron")
        kron_ratio = "-" if kron is None else f"{kron / r['gid']:.1f}"
        print(f"| {r['model']} | {r['n']} | {us(r['made'])} | {us(r['gid'])} | {r['gid'] / r['made']:.2f} | "
              f"{us(r['step'])} | {r['step'] / r['gid']:.2f} | {r['step'] / r['made']:.2f} | "
              f"{us(r['gid_reference'])} | {us(kron)} | {kron_ratio} | "
              f"{us(r['ct'])} | {r['gid'] / r['ct']:.1f} | {us(r['rk4'])} | {r['rtf']:.0f} |")  # fmt: skip
    print("\nPinocchio calls, each alone [us]: " + "; ".join(
        f"{r['model']}: crba {us(r['crba'])}, nle {us(r['nle'])}, gravity {us(r['gravity'])}, "
        f"rnea_derivatives {us(r['rnea_derivatives'])}" for r in rows))  # fmt: skip
    print(
        "\n| n | closed-form gain, compiled [us] | closed form, numpy [us] | Kronecker (70) [us] "
        "| Kronecker / compiled |"
    )
    print("|---|---|---|---|---|")
    for g in grows:
        ratio = g["kron"] / g["compiled"]
        print(f"| {g['n']} | {us(g['compiled'])} | {us(g['numpy'])} | {us(g['kron'])} | {ratio:.0f} |")
    chains = [r for r in rows if r["model"].startswith("chain") and r["n"] >= 10]
    if len(chains) >= 2:
        slope = np.polyfit(np.log([r["n"] for r in chains]), np.log([r["gid"] for r in chains]), 1)[0]
        span = f"n = {chains[0]['n']}..{chains[-1]['n']}"
        print(f"\nGID step cost ~ n^{slope:.2f} over the chains {span} (least squares on log-log)")
    bad = [r["model"] for r in rows if r["status"] != "ok"]
    if bad:
        print(f"\nthe RTF runs diverged for: {', '.join(bad)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
