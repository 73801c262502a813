"""A run's files: ``trajectory.csv`` and ``summary.json``, written whole or not at all, and read back.

One writer for every run: the columns and the summary's keys are those of the parts the result holds
(:class:`gid_pin.sim.result.SimulationResult`): a joint-space run's reference and errors, a task run's
frame, x and x_r, margins, manipulability and objectives.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..limits import echo
from ..signals import signals_blocked
from .result import SimulationResult, summary

#: the largest summary.json a run directory may hold to be read back [bytes]
MAX_SUMMARY_BYTES = 10_000_000
#: per-joint columns of a joint-space run's trajectory.csv, in order
JOINT_COLUMNS = ("q", "u", "u_r", "q_r", "qd_r", "F")


def trajectory_header(joint_names: list[str]) -> list[str]:
    """A joint-space run's columns: ``t``, then q[j], u[j], u_r[j], q_r[j], qd_r[j], F[j] for each joint j, then
    ``phi``, ``e_u_norm``, ``realisation``."""
    cols = ["t"]
    for j in joint_names:
        cols += [f"{c}[{j}]" for c in JOINT_COLUMNS]
    return cols + ["phi", "e_u_norm", "realisation"]


def task_trajectory_header(res: SimulationResult) -> list[str]:
    """A task run's columns: ``t``, q[j] and F[j] per joint, ``x[0..2]``, ``x_r[0..2]``, then phi, e_x_norm (the
    position's), realisation, margin, manipulability, a pose task's orientation_error [rad], and each objective's
    measure (``objective[NAME]``)."""
    cols = ["t"] + [f"q[{j}]" for j in res.joint_names] + [f"F[{j}]" for j in res.joint_names]
    cols += [f"x[{i}]" for i in range(3)] + [f"x_r[{i}]" for i in range(3)]
    cols += ["phi", "e_x_norm", "realisation", "margin", "manipulability"]
    cols += ["orientation_error"] if res.orientation_error is not None else []
    return cols + [f"objective[{k}]" for k in res.objectives]


def header(res: SimulationResult) -> list[str]:
    """The columns of the run's trajectory.csv."""
    return task_trajectory_header(res) if res.task else trajectory_header(res.joint_names)


def trajectory_rows(res: SimulationResult) -> np.ndarray:
    """The rows of trajectory.csv, in the order of :func:`header`."""
    if res.task:
        pose = [] if res.orientation_error is None else [res.orientation_error]
        return np.column_stack([res.t, res.q, res.F, res.x, res.x_r, res.phi, res.e_x_norm, res.realisation,
                                res.margin, res.manipulability, *pose, *res.objectives.values()])  # fmt: skip
    n = len(res.joint_names)
    blocks = [getattr(res, c) for c in JOINT_COLUMNS]
    per_joint = np.stack(blocks, axis=2).reshape(len(res.t), n * len(JOINT_COLUMNS))
    return np.column_stack([res.t, per_joint, res.phi, res.e_u_norm, res.realisation])


def atomic_write(path: Path, text: str) -> None:
    """Write text to a temporary name beside path, then rename: the file is whole or absent."""
    tmp = path.with_name(f".{path.name}.tmp")
    with signals_blocked():  # a signal inside open() or write() would leave the file to the garbage collector
        try:
            tmp.write_text(text)
            os.replace(tmp, path)
        except BaseException:  # a full disk, a file-size limit: no temporary file is left behind
            tmp.unlink(missing_ok=True)
            raise


def write_run(res: SimulationResult, out_dir: str | os.PathLike, extra: dict[str, Any] | None = None,
              effort: np.ndarray | None = None, tolerance: float | None = None) -> dict[str, Any]:  # fmt: skip
    """Write trajectory.csv and summary.json into out_dir; returns the summary (``effort``: see :func:`summary`).

    Each file is written to a temporary name and renamed, so a file is either whole or absent.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header(res))
    for row in trajectory_rows(res):
        w.writerow([repr(float(x)) for x in row])
    atomic_write(out / "trajectory.csv", buf.getvalue())
    summ = summary(res, effort, tolerance)
    if extra:
        summ.update(extra)
    write_json(out / "summary.json", summ)
    return summ


def read_trajectory(path: str | os.PathLike) -> tuple[list[str], np.ndarray]:
    """Header and data of a trajectory.csv."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def read_run(run_dir: str | os.PathLike) -> tuple[dict[str, Any], list[str], np.ndarray]:
    """summary.json, and the header and data of trajectory.csv, of a directory written by ``gid-sim``."""
    from ..errors import GIDError

    run_dir = Path(run_dir)
    for name in ("summary.json", "trajectory.csv"):
        if not (run_dir / name).is_file():
            raise GIDError(f"{run_dir}: expected a run directory written by gid-sim (no {name})")
    path = run_dir / "summary.json"
    if path.stat().st_size > MAX_SUMMARY_BYTES:
        raise GIDError(f"{path}: expected a summary.json of at most {MAX_SUMMARY_BYTES} bytes")
    try:
        summ = json.loads(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError:
        raise GIDError(f"{path}: expected UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise GIDError(f"{path}: not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise GIDError(f"{path}: expected JSON nested less deeply") from None
    if not isinstance(summ, dict):
        raise GIDError(f"{path}: expected a JSON object with the keys urdf and config")
    for key in ("urdf", "config"):
        v = summ.get(key)
        if not isinstance(v, str):
            raise GIDError(f"{path}: expected the key {key!r} (the run's {key} path)")
        if not v.isprintable() or len(v) > 4096:  # a path that would speak to the terminal is described, not echoed
            raise GIDError(f"{path}: expected a printable path for {key!r}, got {echo(v, path=True)}")
    try:
        header, data = read_trajectory(run_dir / "trajectory.csv")
    except (ValueError, IndexError):
        raise GIDError(f"{run_dir / 'trajectory.csv'}: expected a CSV of numbers under one header row") from None
    if data.ndim != 2 or len(data) == 0:
        raise GIDError(f"{run_dir / 'trajectory.csv'}: no rows")
    return summ, header, data


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write data as indented JSON, atomically."""
    atomic_write(Path(path), json.dumps(data, indent=2) + "\n")


__all__ = ["JOINT_COLUMNS", "atomic_write", "header", "read_run", "read_trajectory", "summary",
           "task_trajectory_header", "trajectory_header", "trajectory_rows", "write_json", "write_run"]
