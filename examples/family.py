"""Every fixed-base model of example-robot-data through the generic default config.

    python examples/family.py [--duration 10] [--jobs 2] [--readme docs/arms.md] [--only ur5,panda]
                              [--guard none --Q 60]    (the law as printed, with its former gains)

For each model: load it (locking, and saying so, the joints that keep it from loading:
mimic joints with the joint they mimic, joints that move no mass), run configs/default.yaml
(the default reference and initial state, its guard and Q) in the continuous mode for the
given duration, and classify:

- converged: |e_q(T)| < 1e-3 rad and every peak |F| within the URDF's effort limit;
- limit exceeded: converged, but some joint's peak |F| is above its effort limit;
- not converged / diverged: the law's own result, with the divergence message;
- model: the model cannot be used (the loader's reason).

It prints a Markdown table and, with --readme, writes it between the page's
``<!-- family-table -->`` markers.
"""

from __future__ import annotations

import argparse
import copy
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

import gid_pin as gp
from gid_pin.dynamics.robots import find_robot, load_with_locks, robot_names

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-3
START, END = "<!-- family-table -->", "<!-- /family-table -->"


def run_one(name: str, duration: float, guard: str | None = None, Q: float | None = None) -> dict:
    row: dict = {"robot": name}
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:  # a hand's non-physical inertias: accepted, and said
            warnings.simplefilter("always", gp.URDFWarning)
            robot, locked, reasons = load_with_locks(find_robot(name).urdf, nonphysical_inertia="warn")
        if any("nonphysical_inertia" in str(w.message) for w in caught):
            reasons = [*reasons, "non-physical inertia accepted"]
    except gp.GIDError as exc:
        row.update(result="model", why=str(exc).split(": ", 1)[-1])
        return row
    data = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
    data = copy.deepcopy(data)
    data.setdefault("simulation", {})["duration"] = duration
    data["simulation"]["mode"] = "continuous"  # the table is the continuous-time law (gp.simulate)
    if guard is not None:
        data["controller"]["guard"] = guard
    if Q is not None:
        data["controller"]["Q"] = Q
    data["robot"] = {"locked_joints": locked, "nonphysical_inertia": "warn"}
    run = gp.from_mapping(data, name).build(robot)
    res = gp.simulate(run.controller, run.q0, run.u0, run.options)
    effort = robot.effort_limits()
    peak = np.max(np.abs(res.F), axis=0)
    finite = np.isfinite(effort)
    ratio = np.where(finite, peak / np.where(finite, effort, 1.0), np.nan)
    worst = int(np.nanargmax(ratio)) if finite.any() else int(np.argmax(peak))
    err = float(res.e_q_norm[-1])
    row.update(
        nv=robot.nv,
        locked=sorted(locked),
        lock_reasons=sorted(set(reasons)),
        status=res.status,
        final_time=res.final_time,
        e_q_final=err,
        e_q_initial=float(res.e_q_norm[0]),
        worst_joint=robot.joint_names[worst],
        worst_ratio=float(ratio[worst]),
        limits_known=bool(finite.all()),
        wall_s=time.perf_counter() - t0,
    )
    if res.status != "ok":
        row.update(result="diverged", why=res.message)
    elif err >= TOL:
        row.update(result="not converged", why=f"‖e_q(T)‖ = {err:.2e} ≥ {TOL:g}")
    elif finite.any() and ratio[worst] > 1:
        why = f"{robot.joint_names[worst]}: peak ‖F‖ = {ratio[worst]:.3g} × effort limit"
        row.update(result="limit exceeded", why=why)
    else:
        row.update(result="converged", why="")
    return row


def table(rows: list[dict], duration: float) -> str:
    lines = [
        f"| robot | nv | locked joints | result | ‖e_q(0)‖ | ‖e_q({duration:g} s)‖ "
        "| max peak ‖F‖ / effort limit (joint) | why |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["result"] == "model":
            lines.append(f"| {r['robot']} | - | - | model | - | - | - | {r['why']} |")
            continue
        reasons = ", ".join(r["lock_reasons"])
        locked = f"{len(r['locked'])} ({reasons})" if r["locked"] else (f"- ({reasons})" if reasons else "-")
        ratio = f"{r['worst_ratio']:.3g} ({r['worst_joint']})" if np.isfinite(r["worst_ratio"]) else "no limits"
        if np.isfinite(r["worst_ratio"]) and not r["limits_known"]:
            ratio += ", some joints have none"
        lines.append(
            f"| {r['robot']} | {r['nv']} | {locked} | {r['result']} | {r['e_q_initial']:.3g} | "
            f"{r['e_q_final']:.2e} | {ratio} | {r['why']} |"
        )
    return "\n".join(lines)


def write_readme(path: Path, text: str) -> None:
    readme = path.read_text()
    if START not in readme or END not in readme:
        raise SystemExit(f"{path}: expected the markers {START} and {END}")
    head, rest = readme.split(START, 1)
    _, tail = rest.split(END, 1)
    path.write_text(f"{head}{START}\n{text}\n{END}{tail}")


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time per robot [s]")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", help="comma-separated robot names (default: every fixed-base model)")
    ap.add_argument("--readme", type=Path, help="write the table into this page (docs/arms.md) between the markers")
    ap.add_argument("--guard", help="controller.guard (default: the config's; none is the law as printed)")
    ap.add_argument("--Q", type=float, help="Q = c I (default: the config's)")
    args = ap.parse_args(argv)
    names = args.only.split(",") if args.only else robot_names()
    durations = [args.duration] * len(names)
    guards, qs = [args.guard] * len(names), [args.Q] * len(names)
    if args.jobs <= 1:
        rows = list(map(run_one, names, durations, guards, qs))
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            rows = list(pool.map(run_one, names, durations, guards, qs))
    text = table(rows, args.duration)
    print(text)
    if args.readme:
        write_readme(args.readme, text)
    return rows


if __name__ == "__main__":
    main()
