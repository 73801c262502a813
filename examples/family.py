"""Every fixed-base model of example-robot-data through the generic default config, on each plant.

    python examples/family.py [--duration 10] [--jobs 2] [--readme docs/arms.md] [--json rows.json] [--only ur5,panda]
                              [--engines pinocchio,mujoco] [--mode continuous]
                              [--guard none --Q 60]    (the law as printed, with its former gains)

For each model: load it (locking, and saying so, the joints that keep it from loading:
mimic joints with the joint they mimic, joints that move no mass), and run configs/default.yaml
as ``gid-sim --robot NAME --config default`` does: its own mode (the sampled loop at 1 kHz, the
URDF's friction and the observer in the controller) against each ``--engines`` plant, for the
given duration.  ``--mode continuous`` runs the continuous-time law on the arm's own model
instead (one column: no plant, no compensation).  Each run is classified as gid-sim's verdict
says (``simulation.tolerance``, 1e-2 rad on the tail's largest |e_q|, the tail being the last 10 s or the
last half of a shorter run); each cell gives that largest |e_q| and |e_q(T)|:

- on track: the tail within the tolerance, every peak |F| within the URDF's effort limit;
- effort exceeded: on track, but some joint's peak |F| (commanded) is above its effort limit;
- off-track: the run finished with its tail past the tolerance (its worst joint named);
- diverged: the run stopped (the loop's message);
- plant: the engine cannot simulate the model (its reason); model: the model cannot be used.

It prints a Markdown table and, with --readme, writes it between the page's
``<!-- family-table -->`` markers.
"""

from __future__ import annotations

import argparse
import copy
import json
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

import gid_pin as gp
from gid_pin.dynamics.robots import find_robot, load_with_locks, robot_names
from gid_pin.sim.result import summary

ROOT = Path(__file__).resolve().parents[1]
ENGINES = ("pinocchio", "mujoco")
START, END = "<!-- family-table -->", "<!-- /family-table -->"


def _load(name: str) -> tuple:
    """(robot, locked joints, the reasons) or the loader's reason as a string."""
    try:
        with warnings.catch_warnings(record=True) as caught:  # a hand's non-physical inertias: accepted, and said
            warnings.simplefilter("always", gp.URDFWarning)
            robot, locked, reasons = load_with_locks(find_robot(name).urdf, nonphysical_inertia="warn")
    except gp.GIDError as exc:
        return str(exc).split(": ", 1)[-1]
    if any("nonphysical_inertia" in str(w.message) for w in caught):
        reasons = [*reasons, "non-physical inertia accepted"]
    return robot, locked, reasons


def _cell(robot, res, tolerance) -> dict:
    """One run's classification (gid-sim's summary: its verdict and effort_exceeded)."""
    effort = robot.effort_limits()
    summ = summary(res, effort, tolerance)
    v = summ["verdict"]
    cell = {"status": summ["status"], "tail_max": v["tail_max"], "worst": v["worst"], "e_q_final":
            summ["final_error_norm"], "wall_s": res.wall_time_s}  # fmt: skip
    peak = np.max(np.abs(res.F), axis=0) if len(res.t) else np.zeros(robot.nv)
    if res.loop_stats is not None:
        peak = np.maximum(peak, res.loop_stats.peak_command)
    finite = np.isfinite(effort)
    ratio = np.where(finite, peak / np.where(finite, effort, 1.0), np.nan)
    worst = int(np.nanargmax(ratio)) if finite.any() else int(np.argmax(peak))
    cell.update(worst_joint=robot.joint_names[worst], worst_ratio=float(ratio[worst]), limits_known=bool(finite.all()))
    if res.status != "ok":
        cell.update(result="diverged", why=res.message)
    elif summ["status"] == "off-track":
        cell.update(result="off-track", why="")  # the cell names the tail and its worst joint
    elif summ["effort_exceeded"]:
        j, r = max(summ["effort_exceeded"].items(), key=lambda kv: kv[1])
        cell.update(result="effort exceeded", why=f"{j}: peak ‖F‖ = {r:.3g} × effort limit")
    else:
        cell.update(result="on track", why="")
    return cell


def run_one(name: str, duration: float, engines: tuple[str, ...] = ENGINES, mode: str | None = None,
            guard: str | None = None, Q: float | None = None) -> dict:  # fmt: skip
    """One model on each engine (or the continuous mode): the row of the table."""
    row: dict = {"robot": name, "cells": {}}
    t0 = time.perf_counter()
    loaded = _load(name)
    if isinstance(loaded, str):
        row.update(result="model", why=loaded)
        return row
    robot, locked, reasons = loaded
    data = copy.deepcopy(yaml.safe_load((ROOT / "configs" / "default.yaml").read_text()))
    sim = data.setdefault("simulation", {})
    sim["duration"] = duration
    if mode is not None:
        sim["mode"] = mode
    if guard is not None:
        data["controller"]["guard"] = guard
    if Q is not None:
        data["controller"]["Q"] = Q
    data["robot"] = {"locked_joints": locked, "nonphysical_inertia": "warn"}
    row.update(nv=robot.nv, locked=sorted(locked), lock_reasons=sorted(set(reasons)), result="ran")
    columns = ("continuous",) if sim.get("mode", "sampled") == "continuous" else engines
    for engine in columns:
        d = copy.deepcopy(data)
        if engine != "continuous":
            d.setdefault("plant", {})["engine"] = engine
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the config's notes (said once by gid-sim) are not the table's
                run = gp.from_mapping(d, name).build(robot)
                res = run.simulate()
        except gp.GIDError as exc:
            why = str(exc).split("\n")[0].replace(str(find_robot(name).urdf), find_robot(name).urdf.name)
            row["cells"][engine] = {"result": "plant", "why": why}  # the URDF by its file name: the table's width
            continue
        row["cells"][engine] = _cell(robot, res, run.options.tolerance)
        row["e_q_initial"] = float(res.e_q_norm[0]) if len(res.t) else float("nan")
    row["wall_s"] = time.perf_counter() - t0
    return row


def _result(c: dict) -> str:
    if c["result"] in ("plant", "diverged"):
        return c["result"]
    tail = f"{c['tail_max']:.2e}" if c.get("tail_max") is not None else "-"
    end = f"{c['e_q_final']:.2e}" if c.get("e_q_final") is not None else "-"
    return f"{c['result']}, {tail} / {end}" + (f" ({c['worst']})" if c["result"] == "off-track" else "")


def table(rows: list[dict], columns: tuple[str, ...]) -> str:
    head = " | ".join(f"{c}: result, tail max ‖e_q‖ / ‖e_q(T)‖" for c in columns)
    lines = [f"| robot | nv | locked joints | ‖e_q(0)‖ | {head} | max peak ‖F‖ / effort limit (joint) | why |",
             "|---|---|---|---|" + "---|" * len(columns) + "---|---|"]  # fmt: skip
    for r in rows:
        if r["result"] == "model":
            lines.append(f"| {r['robot']} | - | - | - | " + "model | " * len(columns) + f"- | {r['why']} |")
            continue
        reasons = ", ".join(r["lock_reasons"])
        locked = f"{len(r['locked'])} ({reasons})" if r["locked"] else (f"- ({reasons})" if reasons else "-")
        cells = [r["cells"].get(c, {"result": "-", "why": ""}) for c in columns]
        ran = [c for c in cells if "worst_ratio" in c]
        if ran:
            c0 = max(ran, key=lambda c: c["worst_ratio"] if np.isfinite(c["worst_ratio"]) else -1.0)
            ratio = f"{c0['worst_ratio']:.3g} ({c0['worst_joint']})" if np.isfinite(c0["worst_ratio"]) else "no limits"
            if np.isfinite(c0["worst_ratio"]) and not c0["limits_known"]:
                ratio += ", some joints have none"
        else:
            ratio = "-"
        said = [(name, c["why"]) for name, c in zip(columns, cells, strict=True) if c.get("why")]
        if len(said) > 1 and len({w for _, w in said}) == 1:
            whys = said[0][1]  # the same on every plant: said once
        else:
            whys = "; ".join(f"{name}: {w}" for name, w in said)
        e0 = f"{r['e_q_initial']:.3g}" if "e_q_initial" in r else "-"
        lines.append(f"| {r['robot']} | {r['nv']} | {locked} | {e0} | "
                     + " | ".join(_result(c) for c in cells) + f" | {ratio} | {whys} |")  # fmt: skip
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
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time per robot and plant [s]")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", help="comma-separated robot names (default: every fixed-base model)")
    ap.add_argument("--engines", default=",".join(ENGINES), help="the sampled loop's plants, comma-separated")
    ap.add_argument("--mode", choices=("sampled", "continuous"), help="simulation.mode (default: the config's)")
    ap.add_argument("--readme", type=Path, help="write the table into this page (docs/arms.md) between the markers")
    ap.add_argument("--json", type=Path, help="write the rows (every number of the table) to this file")
    ap.add_argument("--guard", help="controller.guard (default: the config's; none is the law as printed)")
    ap.add_argument("--Q", type=float, help="Q = c I (default: the config's)")
    args = ap.parse_args(argv)
    engines = tuple(e for e in args.engines.split(",") if e)
    if not engines or set(engines) - set(ENGINES):
        ap.error(f"--engines: expected some of {', '.join(ENGINES)}, got {args.engines!r}")
    names = args.only.split(",") if args.only else robot_names()
    n = len(names)
    jobs = (names, [args.duration] * n, [engines] * n, [args.mode] * n, [args.guard] * n, [args.Q] * n)
    if args.jobs <= 1:
        rows = list(map(run_one, *jobs))
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            rows = list(pool.map(run_one, *jobs))
    columns = ("continuous",) if args.mode == "continuous" else engines
    text = table(rows, columns)
    print(text)
    if args.readme:
        write_readme(args.readme, text)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1, default=float))
    return rows


if __name__ == "__main__":
    main()
