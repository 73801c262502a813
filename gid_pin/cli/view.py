"""``gid-sim view RUN_DIR``: play a finished run directory, live in meshcat or into an HTML file."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..config.config import load_config, load_model
from ..config.task import is_task
from ..errors import ConfigError, GIDError
from ..limits import echo
from .common import Parser, add_package_dirs, mesh_args
from .playback import check_meshes, check_playback_args, playback, playback_args


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="gid-sim view", description="Play a finished run directory: live in meshcat, or into an HTML file."
    )
    p.add_argument("run_dir", help="a directory written by gid-sim (trajectory.csv, summary.json)")
    playback_args(p)
    mesh_args(p)
    return p


def run(args: argparse.Namespace) -> int:
    """Play a run directory; its summary.json and trajectory.csv are untrusted input (results.read_run)."""
    from ..sim.output import read_run

    args.serve = not args.html
    run_dir = Path(args.run_dir)
    summ, header, data = read_run(run_dir)
    overrides = summ.get("overrides", [])
    if not (isinstance(overrides, list) and all(isinstance(o, str) for o in overrides)):
        raise GIDError(f"{run_dir / 'summary.json'}: expected 'overrides' to be a list of section.key=value texts")
    try:
        cfg = load_config(summ["config"], overrides)
    except ConfigError as exc:
        raise GIDError(f"{run_dir / 'summary.json'}: its config: {exc}") from None
    add_package_dirs(cfg, args.package_dir)
    robot = load_model(summ["urdf"], cfg)
    cols = {name: i for i, name in enumerate(header)}
    task_run = is_task(cfg)  # a task run: no joint reference; its path x_r and trace x are drawn instead
    try:
        q = data[:, [cols[f"q[{j}]"] for j in robot.joint_names]]
        if task_run:
            q_r = None
            task = tuple(data[:, [cols[f"{k}[{i}]"] for i in range(3)]] for k in ("x_r", "x"))
        else:
            q_r, task = data[:, [cols[f"q_r[{j}]"] for j in robot.joint_names]], None
        t = data[:, cols["t"]]
    except KeyError as exc:
        raise GIDError(f"{run_dir / 'trajectory.csv'}: expected a column {echo(exc.args[0])} for "
                       f"{Path(summ['urdf']).name}") from None  # fmt: skip
    arrays = [q] + ([q_r] if q_r is not None else list(task))
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0) and all(np.all(np.isfinite(a)) for a in arrays)):
        raise GIDError(f"{run_dir / 'trajectory.csv'}: expected finite q, " + ("x, x_r" if task_run else "q_r")
                       + " and increasing times t")  # fmt: skip
    check_playback_args(args, run_dir, float(t[-1]))
    check_meshes(args, robot)
    lines: list[str] = []
    playback(args, robot, t, q, q_r, lines, task=task)
    for line in lines:
        print(line)
    return 0


__all__ = ["parser", "run"]
