"""Benchmark: the GID step beside its own Pinocchio calls, and the closed loops beside Drake, in one run.

    python benchmarks/bench_step.py            # the full table (a few minutes)
    python benchmarks/bench_step.py --quick    # a smoke run (seconds): RP and a 2-link chain, few repetitions

For each model (RP arm, UR5, Panda with fingers locked, serial chains of n revolute links,
talos_full with a fixed base), medians of repeated calls, BLAS pinned to one thread:

- ``calls (Py)``: the two Pinocchio calls the law makes (nonLinearEffects, computeRNEADerivatives,
  which also gives M), each timed alone from Python and summed; ``calls (C++)``: the same two
  calls timed in a C++ loop inside the compiled core (:mod:`gid_pin.control.native`), its floor;
- ``law (C++)``: one evaluation of the law timed in that C++ loop; ``law``: the law called from
  Python (``controller(t, q, u, u_r)``, the reference sampled, the ControlStep built);
  ``step()``: the public ``step()`` around it (argument checks, the watchdog, the u_r update);
- ``numba law``: the same law on the numba fallback (``GID_PIN_NATIVE=0``); ``ref``: the law on the
  reference path; ``Kron``: with the Kronecker-sum gain of (70) (up to n = 30);
- ``CT``: one computed-torque step M (q_r_ddot - Kd e_dot - Kp e) + C + G, one RNEA call;
- closed loops, real-time factor RTF = simulated s / wall s of a 10 s run: ``RK4`` the continuous
  loop at 1 ms (four law evaluations, four ABA per step), ``sampled`` the 1 kHz loop against the
  Pinocchio plant at its default plant_dt = 0.1 ms and at plant_dt = 1 ms;
- the gain alone: the compiled closed form against the Kronecker solve (70).

Then the peer rows: Drake's InverseDynamicsController on the same Panda task (benchmarks/drake_peer.py,
the optional ``bench`` extra; skipped with a note where pydrake is missing), and the exponent of
step()'s cost against n over the chains n = 10..50.  Read the ratios, not the absolute numbers: the
machine is shared.
"""

from __future__ import annotations

import argparse
import importlib.util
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
import drake_peer  # noqa: E402
from models import benchmark_models  # noqa: E402

import gid_pin as gp  # noqa: E402
from gid_pin.control import fastlaw, law, native  # noqa: E402
from gid_pin.sim.loop import simulate_sampled  # noqa: E402
from gid_pin.sim.plants import PinocchioPlant, PlantSpec  # noqa: E402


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
    core = "compiled core in use" if native.available() else f"compiled core not in use ({native.reason()})"
    return f"{cpu}, {os.cpu_count()} cores; {versions}; BLAS 1 thread; {core}"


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
    numba = gp.GIDController(robot, ref, params, implementation="numba")
    slow = gp.GIDController(robot, ref, params, implementation="reference")
    row = {"model": name, "n": n}
    calls = {
        "crba": lambda: pin.crba(m, d, q),
        "nle": lambda: pin.nonLinearEffects(m, d, q, u),
        "gravity": lambda: pin.computeGeneralizedGravity(m, d, q),
        "rnea_derivatives": lambda: pin.computeRNEADerivatives(m, d, q, u_r, z),
    }
    row.update({k: per_call(f, budget / 8) for k, f in calls.items()})
    row["made"] = row["nle"] + row["rnea_derivatives"]  # what the law calls (M comes with the derivatives)
    row["native"] = fast._core is not None
    if row["native"]:
        s = ref(t)
        core = fast._core
        reps = max(10, int(budget / 8 / 20e-6))
        row["made_cxx"] = statistics.median(core.time_calls(q, u, u_r, reps) for _ in range(5))
        row["law_cxx"] = statistics.median(core.time_law(q, u, u_r, s.q, s.qd, s.qdd, reps) for _ in range(5))
        row["aba_cxx"] = statistics.median(core.time_aba(q, u, u, reps) for _ in range(5))
    row["gid"] = per_call(lambda: fast(t, q, u, u_r), budget / 4)
    row["numba"] = per_call(lambda: numba(t, q, u, u_r), budget / 8)
    fast.reset(0.0, q, u)
    # the benchmark's state asks some chains for more than 10 x their effort limits: a watchdog with infinite
    # bounds does the same work per step (its compiled check runs all the same) and never trips
    fast.watchdog = gp.Watchdog(force_factor=math.inf, error_bound=math.inf)

    def public_step():  # the public step(), its checks and u_r update included (u_r put back: same work each call)
        fast._u_r = u_r
        fast.step(t, q, u, 1e-3)

    row["step"] = per_call(public_step, budget / 4)
    # the same step() with the default compensation (the URDF's friction, the momentum observer and the Coulomb friction
    # learnt from it, one C++ call; the state is the same every call, so no reversal's fit is made: a fit, 6 x 4, is
    # made once per reversal of a joint)
    inner = gp.GIDController(robot, ref, params, watchdog=gp.Watchdog(force_factor=math.inf, error_bound=math.inf))
    observer = gp.MomentumObserver(robot, 100.0, 200.0)
    comp = gp.Compensated(inner, [observer, gp.ReversalCoulomb(robot, observer)], gp.ModelFriction.of(robot))
    comp.reset(0.0, q, u)

    def compensated_step():
        inner._u_r = u_r
        comp.step(t, q, u, 1e-3)

    row["step_comp"] = per_call(compensated_step, budget / 4)
    row["comp_native"] = comp._core is not None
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
    x0, u0 = gp.default_initial(robot, ref(0.0).q)
    loop = gp.GIDController(robot, ref, params)  # the default watchdog, as a user runs it
    opts = gp.SimulationOptions(duration=rtf_duration, dt=1e-3, log_interval=max(0.01, rtf_duration / 100))
    res = gp.simulate(loop, x0, u0, opts)
    row["rk4"] = res.wall_time_s / max(res.steps, 1)
    row["rtf"] = res.final_time / res.wall_time_s
    row["status"] = [res.status]
    sopts = gp.SimulationOptions(duration=rtf_duration, mode="sampled", control_rate=1000.0,
                                 log_interval=max(0.01, rtf_duration / 100))  # fmt: skip
    for key, plant_dt in (("sampled", 1e-4), ("sampled_1ms", 1e-3)):
        res = simulate_sampled(loop, PinocchioPlant(robot, PlantSpec(plant_dt=plant_dt)), x0, u0, sopts)
        row[key] = res.final_time / res.wall_time_s
        row["status"].append(res.status)
    return row


def drake_rows(models: dict, duration: float) -> tuple[list[dict], str]:
    """Drake's InverseDynamicsController on the Panda task, continuous RK3 and discrete, each at 1 ms."""
    why = drake_peer.available()
    if why or "panda" not in models:
        return [], why or "no Panda in this run"
    robot = models["panda"]
    ref = gp.default_reference(robot)
    x0, _ = gp.default_initial(robot, ref(0.0).q)
    locked = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
    rows = []
    for mode in ("rk3", "discrete"):
        r = drake_peer.run(gp.find_robot("panda").urdf, locked, ref, robot.coordinates(x0), duration, mode)
        rows.append({"mode": mode, **r})
    return rows, ""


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


def task_rows(budget: float) -> list[tuple[str, float]]:
    """The Panda task of configs/panda_task.yaml: one step() of each task controller at a state on the circle (the
    watchdog's bounds infinite, so each does the same work every call), and the joint-space GID's step() on the
    compiled core with configs/panda.yaml's parameters, for the ratios the issue "Task space" asks."""
    from gid_pin.config.config import load_config, load_model

    root = Path(__file__).resolve().parents[1]
    cfg = load_config(root / "configs" / "panda_task.yaml", ["controller.compensation=none",
                                                              "controller.model_friction=false"])  # fmt: skip
    robot = load_model(gp.find_robot("panda").urdf, cfg)
    q0 = cfg.build(robot).q0
    u = 0.1 * np.ones(robot.nv)
    free = gp.Watchdog(force_factor=math.inf, error_bound=math.inf)
    out = []
    labels = {"gid": "task GID, compiled core", "gid_python": "task GID, Python law", "operational_space": "OSC",
              "cartesian_impedance": "Cartesian impedance", "task_qp": "task_qp (ProxQP, QP included)",
              "pink_gid": "pink + joint GID (the joint GID's step; pink's IK paid at reset)"}  # fmt: skip
    for kind in ("gid", "gid_python", "operational_space", "cartesian_impedance", "task_qp", "pink_gid"):
        if kind in ("task_qp", "pink_gid") and importlib.util.find_spec({"task_qp": "proxsuite",
                                                                          "pink_gid": "pink"}[kind]) is None:
            continue
        sets = [f"controller.type={kind.replace('_python', '')}", "simulation.duration=0.05"]
        c = load_config(root / "configs" / "panda_task.yaml", ["controller.compensation=none",
                                                                "controller.model_friction=false", *sets])  # fmt: skip
        ctl = c.build(robot).controller
        if kind == "gid_python":
            ctl = gp.TaskSpaceGIDController(robot, ctl.frame, ctl.reference, ctl.params, ctl.objectives,
                                            implementation="python")  # fmt: skip
        ctl.watchdog = free
        ctl.reset(0.0, q0, u)
        out.append((labels[kind], per_call(lambda ctl=ctl: ctl.step(0.3, q0, u, 1e-3), budget)))
    joint_cfg = load_config(root / "configs" / "panda.yaml", ["controller.compensation=none"])
    joint = load_model(gp.find_robot("panda").urdf, joint_cfg)
    jc = joint_cfg.build(joint).controller
    jc = getattr(jc, "inner", jc)
    jc.watchdog = free
    x0 = joint.configuration(joint_cfg.reference(joint)(0.3).q)
    jc.reset(0.0, x0, u)
    u_r = jc.reference_velocity.copy()

    def joint_step():
        jc._u_r = u_r
        jc.step(0.3, x0, u, 1e-3)

    out.append(("joint-space GID step(), compiled core (configs/panda.yaml)", per_call(joint_step, budget)))
    return out


def print_task_rows(trows: list[tuple[str, float]]) -> None:
    by = dict(trows)
    gid, joint = by["task GID, compiled core"], by["joint-space GID step(), compiled core (configs/panda.yaml)"]
    qp = next((v for k, v in trows if k.startswith("task_qp")), None)
    print("\n| Panda task (configs/panda_task.yaml) | step() [us] | / task GID, compiled |")
    print("|---|---|---|")
    for k, v in trows:
        print(f"| {k} | {us(v)} | {v / gid:.2f} |")
    print(f"\ntask GID (compiled) / joint-space GID step(): {gid / joint:.2f} (the issue asks at most 2)")
    if qp is not None:
        print(f"task GID (compiled) / task_qp: {gid / qp:.2f} (the issue asks at most 0.5)")


def us(x: float | None) -> str:
    return "-" if x is None else (f"{x * 1e6:.1f}" if x < 1e-2 else f"{x * 1e6:.0f}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: RP and a 2-link chain, short budgets")
    ap.add_argument("--budget", type=float, default=2.0, help="seconds of timing per quantity and model")
    ap.add_argument("--rtf-duration", type=float, default=10.0, help="simulated seconds for the real-time factor")
    ap.add_argument("--task", action="store_true", help="only the Panda task rows (task GID beside its peers)")
    args = ap.parse_args(argv)
    if args.task:
        print(machine())
        with threadpool_limits(limits=1, user_api="blas"):
            trows = task_rows(args.budget)
        print_task_rows(trows)
        return 0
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
        for impl in ("fast", "numba"):
            gp.GIDController(warm, gp.default_reference(warm), gp.GIDParameters(Q=np.eye(warm.nv)), impl)(
                0.0, warm.neutral, np.zeros(warm.nv), np.zeros(warm.nv)
            )
        rows = [bench_model(k, v, args.budget, args.rtf_duration, kron_max_n=30) for k, v in models.items()]
        grows = gain_rows(args.budget / 4, gain_sizes)

    drows, why = drake_rows(models, args.rtf_duration)
    print(
        "\n| model | n | calls (Py) [us] | calls (C++) [us] | law (C++) [us] | law [us] | step() [us] "
        "| step() / law | step() / calls (C++) | numba law [us] | reference path [us] | Kronecker [us] "
        "| computed torque [us] | RK4 step [us] | RK4 RTF | sampled RTF | sampled RTF, plant 1 ms |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        cxx = r.get("made_cxx")
        per_cxx = "-" if cxx is None else f"{r['step'] / cxx:.2f}"
        print(f"| {r['model']} | {r['n']} | {us(r['made'])} | {us(cxx)} | {us(r.get('law_cxx'))} | {us(r['gid'])} | "
              f"{us(r['step'])} | {r['step'] / r['gid']:.2f} | {per_cxx} | {us(r['numba'])} | "
              f"{us(r['gid_reference'])} | {us(r.get('kron'))} | {us(r['ct'])} | {us(r['rk4'])} | {r['rtf']:.0f} | "
              f"{r['sampled']:.0f} | {r['sampled_1ms']:.0f} |")  # fmt: skip
    if not all(r["native"] for r in rows):
        print(f"\n(the compiled core is not in use: {native.reason()}; the C++ columns are empty)")
    print("\n| model | n | step() [us] | step() with the default compensation [us] | ratio |")
    print("|---|---|---|---|---|")
    for r in rows:
        how = "" if r["comp_native"] else " (Python)"
        print(f"| {r['model']} | {r['n']} | {us(r['step'])} | {us(r['step_comp'])}{how} | "
              f"{r['step_comp'] / r['step']:.2f} |")  # fmt: skip
    if drows:
        pr = next(r for r in rows if r["model"] == "panda")
        print("\n| Panda, 10 s tracking | real-time factor | GID RK4 / this |")
        print("|---|---|---|")
        print(f"| gid_pin, continuous RK4 at 1 ms (law at every stage) | {pr['rtf']:.0f} | 1.00 |")
        print(f"| gid_pin, sampled 1 kHz, Pinocchio plant at 0.1 ms | {pr['sampled']:.0f} | "
              f"{pr['rtf'] / pr['sampled']:.2f} |")  # fmt: skip
        print(f"| gid_pin, sampled 1 kHz, Pinocchio plant at 1 ms | {pr['sampled_1ms']:.0f} | "
              f"{pr['rtf'] / pr['sampled_1ms']:.2f} |")  # fmt: skip
        for d in drows:
            what = {"rk3": "RK3 at a fixed 1 ms", "discrete": "discrete at 1 ms"}[d["mode"]]
            print(f"| Drake, MultibodyPlant + InverseDynamicsController, {what} | {d['rtf']:.0f} | "
                  f"{pr['rtf'] / d['rtf']:.2f} |")  # fmt: skip
    else:
        print(f"\n(Drake's peer rows skipped: {why})")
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
        span = f"n = {chains[0]['n']}..{chains[-1]['n']}"
        for key, what in (("step", "step()"), ("law_cxx", "the law in C++"), ("made_cxx", "its two calls in C++")):
            if all(key in r for r in chains):
                slope = np.polyfit(np.log([r["n"] for r in chains]), np.log([r[key] for r in chains]), 1)[0]
                print(f"\ncost of {what} ~ n^{slope:.2f} over the chains {span} (least squares on log-log)")
    if not args.quick:
        with threadpool_limits(limits=1, user_api="blas"):
            print_task_rows(task_rows(args.budget))
    bad = [r["model"] for r in rows if any(s != "ok" for s in r["status"])]
    if bad:
        print(f"\nthe RTF runs diverged for: {', '.join(bad)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
