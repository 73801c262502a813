"""The sampled loop of a task-space controller, and its outputs: trajectory.csv with x and x_r, summary.json.

``simulate_task`` runs any controller with the task step protocol (``reset``, ``step``, ``last`` a
:class:`gid_pin.control.task.controller.TaskStep`: the task-space GID, its peers, or either inside a
:class:`gid_pin.control.compensation.Compensated`) against a plant of :mod:`gid_pin.sim.plants`,
at a control rate with the torque held over each tick, as the joint-space sampled loop does.  A
controller that refuses (the watchdog, non-finite forces) ends the run with ``status`` "diverged"
and its message: reported, not raised.  What it logs per row: the joint coordinates, the frame's x
and x_r, |e_x|, F, phi, the realisation factor, the smallest margin to the URDF's joint limits, the
manipulability sqrt(det J J^T) and every objective's measure.
"""

from __future__ import annotations

import csv
import io
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from .. import arguments
from ..config.config import Run
from ..control.task.objectives.manipulability import manipulability
from ..dynamics.frames import frame_state
from ..errors import GIDError
from .loop import Imperfections, LoopOptions, LoopStats
from .results import atomic_write, write_json


@dataclass
class TaskResult:
    """A task-space run, one row per logged tick.  It reads as a :class:`gid_pin.SimulationResult` where the
    robustness matrix reads one (``e_q_norm`` is |e_x|, ``error_norm_at``, ``loop_stats``)."""

    status: str  #: "ok" or "diverged"
    message: str
    frame: str
    joint_names: list[str]
    t: np.ndarray
    q: np.ndarray  #: joint coordinates (rows x nv)
    x: np.ndarray  #: the frame's position (rows x 3) [m]
    x_r: np.ndarray  #: its reference (rows x 3) [m]
    F: np.ndarray  #: the applied forces (rows x nv)
    phi: np.ndarray
    realisation: np.ndarray
    margin: np.ndarray  #: the smallest margin to the URDF's joint limits [rad or m]
    manipulability: np.ndarray  #: sqrt(det J J^T) of the frame's linear Jacobian
    objectives: dict[str, np.ndarray] = field(default_factory=dict)
    wall_time_s: float = 0.0
    loop_stats: LoopStats | None = None
    steps: int = 0  #: the ticks run
    #: a pose task's |e_o| = |log3(R R_r^T)| per row [rad] (None for a position task)
    orientation_error: np.ndarray | None = None

    @property
    def e_x_norm(self) -> np.ndarray:
        return np.linalg.norm(self.x - self.x_r, axis=1)

    #: the tracking error's norm, under the name the joint-space results give it [m]
    e_q_norm = e_x_norm

    @property
    def final_time(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0

    def error_norm_at(self, t: float) -> float:
        """|e_x| at the logged time nearest to t [m]."""
        return float(self.e_x_norm[int(np.argmin(np.abs(self.t - t)))])

    def tail_max(self, window: float = 10.0) -> float:
        """The largest |e_x| over the last ``window`` seconds of the run [m]."""
        e = self.e_x_norm
        return float(np.max(e[self.t >= self.final_time - window - 1e-9]))


def simulate_task(controller, plant, q0: np.ndarray, u0: np.ndarray, duration: float, control_rate: float = 1000.0,
                  log_interval: float = 0.01, loop: LoopOptions | None = None,
                  progress: Callable[[float], None] | None = None) -> TaskResult:  # fmt: skip
    """Run the controller against the plant for ``duration`` [s], one ``step`` per tick of 1 / ``control_rate``.

    ``loop``: the sampled loop's imperfections, as in :func:`gid_pin.sim.loop.simulate_sampled`: sensor noise
    on the state the controller sees, the torque applied ``delay`` ticks late and clipped to ``saturation``.
    """
    duration = arguments.number("duration", duration, positive=True, unit="[s]")
    loop = LoopOptions() if loop is None else loop
    rate = arguments.number("control_rate", control_rate, positive=True, unit="[Hz]")
    dt = 1.0 / rate
    every = max(1, int(round(arguments.number("log_interval", log_interval, positive=True, unit="[s]") / dt)))
    robot = controller.robot
    task = getattr(controller, "inner", controller)  # a Compensated's controller, or the controller itself
    fid, frame = task.fid, task.frame
    lo, hi = robot.position_bounds()
    channel = Imperfections(robot, loop)
    rows: dict[str, list] = {k: [] for k in ("t", "q", "x", "x_r", "F", "phi", "real", "margin", "w", "eo")}
    objectives: dict[str, list] = {}
    status, message = "ok", ""
    steps = max(1, int(round(duration * rate)))
    times = np.empty(steps)
    k = 0
    report_every = max(1, steps // 200)
    start = time.perf_counter()
    with threadpool_limits(limits=1, user_api="blas"):
        plant.reset(q0, u0)
        controller.reset(0.0, q0, u0)
        q, u = np.array(q0, dtype=float), np.array(u0, dtype=float)
        for k in range(steps):  # noqa: B007 - k after the loop: the ticks run
            t = k * dt
            q_m, u_m = channel.measure(q, u)
            try:
                t0 = time.perf_counter()
                F_cmd = np.array(controller.step(t, q_m, u_m, dt), dtype=float)
                times[k] = time.perf_counter() - t0
            except GIDError as exc:
                status, message = "diverged", f"the controller refused at t = {t:.6g} s: {exc}"
                break
            F = channel.apply(F_cmd)
            if k % every == 0:
                s = controller.last
                x = robot.coordinates(q)
                rows["t"].append(t)
                rows["q"].append(x)
                fs = frame_state(robot, fid, q, u)  # the true state's, not the measured one's
                rows["x"].append(fs.x)
                rows["x_r"].append(s.x_r)
                rows["F"].append(F)
                rows["phi"].append(s.phi)
                rows["real"].append(s.realisation)
                rows["margin"].append(float(np.min(np.minimum(x - lo, hi - x))))
                rows["w"].append(manipulability(fs.J))
                if len(s.e_x) == 6:  # a pose task: its orientation error (of the measured state)
                    rows["eo"].append(float(np.linalg.norm(s.e_x[3:])))
                for name, v in s.objectives.items():
                    objectives.setdefault(name, []).append(v)
            plant.advance(F, dt)
            q, u = plant.q, plant.u
            if not (np.isfinite(q).all() and np.isfinite(u).all()):
                status, message = "diverged", f"the plant's state is not finite at t = {t + dt:.6g} s"
                k += 1
                break
            if progress and (k + 1) % report_every == 0:
                progress((k + 1) / steps)
        else:
            k = steps
    if progress:
        progress(1.0)
    n = robot.nv

    def arr(key, width):
        return np.array(rows[key], dtype=float).reshape(-1, width) if rows[key] else np.zeros((0, width))

    return TaskResult(status, message, frame, robot.joint_names, np.array(rows["t"], dtype=float), arr("q", n),
                      arr("x", 3), arr("x_r", 3), arr("F", n), np.array(rows["phi"]), np.array(rows["real"]),
                      np.array(rows["margin"]), np.array(rows["w"]),
                      {k: np.array(v, dtype=float) for k, v in objectives.items()},
                      time.perf_counter() - start, LoopStats.measured(k, times, channel.chatter_sum, channel.peak), k,
                      np.array(rows["eo"]) if rows["eo"] else None)  # fmt: skip


class TaskRun(Run):
    """A task config's run (:func:`gid_pin.config.task.build`): ``simulate`` is :func:`simulate_task` against the
    config's sampled plant."""

    def simulate(self, progress=None) -> TaskResult:
        o = self.options
        return simulate_task(self.controller, self.make_plant(), self.q0, self.u0, o.duration, o.control_rate,
                             o.log_interval, self.loop, progress)  # fmt: skip


def task_trajectory_header(res: TaskResult) -> list[str]:
    """``t``, q[j] and F[j] per joint, ``x[0..2]``, ``x_r[0..2]``, then phi, e_x_norm (the position's), realisation,
    margin, manipulability, a pose task's orientation_error [rad], and each objective's measure
    (``objective[NAME]``)."""
    cols = ["t"] + [f"q[{j}]" for j in res.joint_names] + [f"F[{j}]" for j in res.joint_names]
    cols += [f"x[{i}]" for i in range(3)] + [f"x_r[{i}]" for i in range(3)]
    cols += ["phi", "e_x_norm", "realisation", "margin", "manipulability"]
    cols += ["orientation_error"] if res.orientation_error is not None else []
    return cols + [f"objective[{k}]" for k in res.objectives]


def write_task_run(res: TaskResult, out_dir: str | os.PathLike, extra: dict[str, Any] | None = None) -> dict:
    """Write trajectory.csv and summary.json (each whole or absent); returns the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pose = [] if res.orientation_error is None else [res.orientation_error]
    data = np.column_stack([res.t, res.q, res.F, res.x, res.x_r, res.phi, res.e_x_norm, res.realisation,
                            res.margin, res.manipulability, *pose, *res.objectives.values()])  # fmt: skip
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(task_trajectory_header(res))
    for row in data:
        w.writerow([repr(float(v)) for v in row])
    atomic_write(out / "trajectory.csv", buf.getvalue())
    e = res.e_x_norm
    window = min(10.0, 0.5 * res.final_time)  # the last 10 s, or the last half of a shorter run
    summ = {"status": res.status, "message": res.message, "frame": res.frame, "final_time": res.final_time,
            "final_task_error_norm": float(e[-1]) if e.size else None,
            "tail_window_s": window, "tail_max_task_error_norm": res.tail_max(window) if e.size else None,
            "min_joint_limit_margin": float(np.min(res.margin)) if e.size else None,
            "min_manipulability": float(np.min(res.manipulability)) if e.size else None,
            "max_abs_force": np.max(np.abs(res.F), axis=0).tolist() if e.size else None,
            "wall_time_s": res.wall_time_s}  # fmt: skip
    if res.orientation_error is not None and e.size:
        tail = res.t >= res.final_time - window - 1e-9
        summ["final_orientation_error"] = float(res.orientation_error[-1])
        summ["tail_max_orientation_error"] = float(np.max(res.orientation_error[tail]))
    if extra:
        summ.update(extra)
    write_json(out / "summary.json", summ)
    return summ


__all__ = ["TaskResult", "TaskRun", "simulate_task", "task_trajectory_header", "write_task_run"]
