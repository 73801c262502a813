"""What a run gives back: :class:`SimulationResult`, one row per logged time, and the log that fills it.

Every run logs t, q, u, the applied F, phi and the realisation factor A A_s^+ (96).  The rest comes from
the controller's step record (STYLE.md, "One loop"): a joint-space record (:class:`ControlStep`: the GID,
computed torque, PD + gravity) adds the reference u_r, q_r, q_r_dot, the error e_q and |e_u|; a task-space
record (:class:`gid_pin.control.task.controller.TaskStep`) adds the frame's x (of the true state) and x_r,
the smallest joint-limit margin, the manipulability, each objective's measure and, for a pose task, the
orientation error.  The parts a run does not have are None.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..control.task.objectives.manipulability import manipulability
from ..dynamics.frames import frame_id, frame_state
from ..dynamics.model import RobotModel
from ..errors import GIDError

#: what a law or a controller that refuses raises: each ends a run as "diverged", with its message
REFUSALS = (GIDError, np.linalg.LinAlgError, ValueError, OverflowError, ZeroDivisionError)
#: the joint-space part's per-row fields (a :class:`ControlStep`'s run)
JOINT_PART = ("u_r", "q_r", "qd_r", "e_q", "e_u_norm")
#: the window at the end of a run over which the tail's largest error is taken [s] (half a shorter run)
TAIL_WINDOW = 10.0
#: the task-space part's per-row fields (a TaskStep's run; ``objectives`` and ``orientation_error`` beside them)
TASK_PART = ("x", "x_r", "margin", "manipulability")


@dataclass
class LoopStats:
    """Per-tick numbers of a sampled run that a log row does not hold."""

    ticks: int
    chatter: float  #: tick-to-tick RMS of |F_k+1 - F_k| of the applied F [N m or N]
    step_time_mean_s: float  #: mean wall time of one ``step()`` [s], the first tick (compilation) left out
    step_time_p99_s: float  #: 99th percentile of it [s]
    peak_command: np.ndarray  #: the largest |F| per joint that the controller commanded (before saturation)

    @classmethod
    def measured(cls, ticks: int, step_times: np.ndarray, chatter_sum: float, peak: np.ndarray) -> LoopStats:
        """The stats of ``ticks`` ticks: step_times[k] the wall time of tick k's step [s], chatter_sum the sum of
        |F_k+1 - F_k|^2 of the applied F.  The first tick (it includes one-time compilation) is left out of the
        times."""
        done = step_times[1:ticks] if ticks > 1 else step_times[:ticks]
        return cls(
            ticks=ticks,
            chatter=math.sqrt(chatter_sum / max(1, ticks - 1)),
            step_time_mean_s=float(np.mean(done)) if done.size else float("nan"),
            step_time_p99_s=float(np.percentile(done, 99)) if done.size else float("nan"),
            peak_command=np.array(peak),
        )


@dataclass
class SimulationResult:
    """A logged closed-loop run; arrays have one row per log time.  The joint-space part (u_r .. e_u_norm) is None
    in a task run, the task-space part (frame .. orientation_error) None in a joint-space run."""

    status: str  #: "ok", "diverged", or "stopped" (a robot's run ended by a limit or a signal)
    message: str
    joint_names: list[str]
    t: np.ndarray
    q: np.ndarray  #: joint coordinates [rad or m]
    u: np.ndarray
    u_r: np.ndarray | None
    q_r: np.ndarray | None
    qd_r: np.ndarray | None
    F: np.ndarray  #: the applied control forces (4) [N or N m]
    e_q: np.ndarray | None  #: tangent-space error q - q_r (5)
    phi: np.ndarray
    e_u_norm: np.ndarray | None
    realisation: np.ndarray  #: DSGI realisation factor A A_s^+ (96) [-]
    steps: int
    wall_time_s: float
    loop_stats: LoopStats | None = None  #: a sampled run's (None when continuous)
    frame: str | None = None  #: the task's frame (a link of the URDF)
    x: np.ndarray | None = None  #: the frame's position, of the true state (rows x 3) [m]
    x_r: np.ndarray | None = None  #: its reference (rows x 3) [m]
    margin: np.ndarray | None = None  #: the smallest margin to the URDF's joint limits [rad or m]
    manipulability: np.ndarray | None = None  #: sqrt(det J J^T) of the frame's linear Jacobian
    objectives: dict[str, np.ndarray] = field(default_factory=dict)  #: each objective's measure per row
    orientation_error: np.ndarray | None = None  #: a pose task's |e_o| = |log3(R R_r^T)| [rad]
    #: what a robot plant reports of the run (its compute times, rate limiter, lost ticks), or None
    plant: dict | None = None
    #: the signal that stopped a run on a robot (``SIGINT``, ``SIGTERM``), or None
    interrupted: str | None = None
    #: the collision detector's report (:meth:`gid_pin.sim.collision_guard.CollisionGuard.report`), or None
    safety: dict | None = None

    @property
    def task(self) -> bool:
        """Is this a task-space run (the frame's x and x_r logged)?"""
        return self.x is not None

    @property
    def error_name(self) -> str:
        """What the run's tracking error is: ``e_q`` (joint space) or ``e_x`` (the frame's position)."""
        return "e_x" if self.task else "e_q"

    @property
    def final_time(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0

    @property
    def e_q_norm(self) -> np.ndarray | None:
        """|e_q| per row (None in a task run)."""
        return None if self.e_q is None else np.linalg.norm(self.e_q, axis=1)

    @property
    def e_x_norm(self) -> np.ndarray | None:
        """|x - x_r| per row [m] (None in a joint-space run)."""
        return None if self.x is None else np.linalg.norm(self.x - self.x_r, axis=1)

    @property
    def error_norm(self) -> np.ndarray:
        """The run's tracking error per row: |e_x| [m] of a task run, |e_q| [rad or m] of a joint-space one."""
        return self.e_x_norm if self.task else self.e_q_norm

    def error_norm_at(self, t: float) -> float:
        """The tracking error's norm at the logged time nearest to t."""
        return float(self.error_norm[int(np.argmin(np.abs(self.t - t)))])

    def tail_max(self, window: float = 10.0) -> float:
        """The largest tracking error's norm over the last ``window`` seconds of the run."""
        e = self.error_norm
        return float(np.max(e[self.t >= self.final_time - window - 1e-9]))

    def summary(self, tolerance: float | None = None) -> dict:
        """The run's summary, as written to summary.json (see :func:`summary`)."""
        return summary(self, tolerance=tolerance)

    def verdict(self, tolerance: float | None = None) -> Verdict:
        """Is the run on track (:func:`judge`)?"""
        return judge(self, tolerance)


#: the tolerance of a run's verdict when the config gives none (simulation.tolerance): the tail's largest |e_q| [rad
#: or m] of a joint-space run, |e_x| [m] of a task run
DEFAULT_TOLERANCE = {"e_q": 1e-2, "e_x": 1e-3}


@dataclass(frozen=True)
class Verdict:
    """Is the run on track: its tail's largest error within the tolerance?"""

    within: bool
    tolerance: float  #: [rad or m]
    tail_max: float | None  #: the largest error's norm over the tail [rad or m]
    window: float  #: the tail [s]
    worst: str | None  #: the joint (or the task's axis x, y, z, or orientation) whose error is the largest there

    def to_dict(self) -> dict[str, Any]:
        return {"within": self.within, "tolerance": self.tolerance, "tail_max": self.tail_max,
                "tail_window_s": self.window, "worst": self.worst}  # fmt: skip

    def describe(self, unit: str) -> str:
        return (f"the last {self.window:g} s reach |{unit}| = {self.tail_max:.3g}, past the tolerance "
                f"{self.tolerance:g} (simulation.tolerance; worst: {self.worst})")


def judge(res: SimulationResult, tolerance: float | None = None) -> Verdict:
    """The run's verdict: its tail (:func:`tail_window`) against ``tolerance`` (default :data:`DEFAULT_TOLERANCE` of
    its kind).  A run that did not finish (status other than ok) is never within."""
    tol = DEFAULT_TOLERANCE[res.error_name] if tolerance is None else float(tolerance)
    window = tail_window(res)
    if not len(res.t):
        return Verdict(False, tol, None, window, None)
    tail = res.t >= res.final_time - window - 1e-9
    if res.task:
        e = np.abs(res.x - res.x_r)[tail]
        names = ["x", "y", "z"]
    else:
        e = np.abs(res.e_q)[tail]
        names = list(res.joint_names)
    worst = names[int(np.argmax(np.max(e, axis=0)))] if e.size else None
    peak = res.tail_max(window)
    return Verdict(res.status == "ok" and peak <= tol, tol, peak, window, worst)


def effort_exceeded(res: SimulationResult, effort: np.ndarray) -> dict[str, float]:
    """The joints whose largest |F| (applied, or commanded before a saturation) exceeded the URDF's effort limit:
    joint -> that |F| over the limit."""
    peak = np.max(np.abs(res.F), axis=0) if len(res.t) else np.zeros(len(res.joint_names))
    if res.loop_stats is not None:
        peak = np.maximum(peak, res.loop_stats.peak_command)
    return {j: float(peak[i] / effort[i]) for i, j in enumerate(res.joint_names)
            if np.isfinite(effort[i]) and peak[i] > effort[i]}  # fmt: skip


def tail_window(res: SimulationResult) -> float:
    """The tail the summary judges [s]: the last :data:`TAIL_WINDOW` seconds, or the last half of a shorter run."""
    return min(TAIL_WINDOW, 0.5 * res.final_time)


def summary(res: SimulationResult, effort: np.ndarray | None = None, tolerance: float | None = None) -> dict[str, Any]:
    """The run's summary (the keys of summary.json).

    Every run: status, message, final_time, steps, wall_time_s, max_abs_force per joint, the tail's window
    ``tail_window_s`` (:func:`tail_window`), and a sampled run's ``loop``.  A joint-space run: final_error_norm =
    |e_q(T)|, final_velocity_error_norm = |u(T) - q_r_dot(T)| (tracking velocity error), final_e_u_norm,
    rms_error = sqrt(mean over logged rows of |e_q|^2), tail_max_error_norm.  A task run: frame,
    final_task_error_norm = |e_x(T)|, tail_max_task_error_norm, min_joint_limit_margin, min_manipulability, and a
    pose task's final and tail orientation errors.  With the URDF's ``effort`` limits: effort_limit per joint, and
    effort_exceeded, the joints whose largest |F| passed it (that |F| over the limit; {} when none did).  ``verdict``:
    the tail against the tolerance (:func:`judge`); a run that finished outside it has the status ``off-track``.
    """
    rows = len(res.t) > 0
    window = tail_window(res)
    out: dict[str, Any] = {"status": res.status, "message": res.message}
    if res.task:
        e = res.e_x_norm
        out.update({"frame": res.frame, "final_time": res.final_time,
                    "final_task_error_norm": float(e[-1]) if rows else None, "tail_window_s": window,
                    "tail_max_task_error_norm": res.tail_max(window) if rows else None,
                    "min_joint_limit_margin": float(np.min(res.margin)) if rows else None,
                    "min_manipulability": float(np.min(res.manipulability)) if rows else None})  # fmt: skip
        if res.orientation_error is not None and rows:
            tail = res.t >= res.final_time - window - 1e-9
            out["final_orientation_error"] = float(res.orientation_error[-1])
            out["tail_max_orientation_error"] = float(np.max(res.orientation_error[tail]))
    else:
        e_q = res.e_q_norm
        out.update({"final_time": res.final_time, "final_error_norm": float(e_q[-1]) if rows else None,
                    "final_velocity_error_norm": float(np.linalg.norm(res.u[-1] - res.qd_r[-1])) if rows else None,
                    "final_e_u_norm": float(res.e_u_norm[-1]) if rows else None,
                    "rms_error": float(np.sqrt(np.mean(e_q**2))) if rows else None,
                    "tail_window_s": window,
                    "tail_max_error_norm": res.tail_max(window) if rows else None})  # fmt: skip
    out["max_abs_force"] = {j: float(np.max(np.abs(res.F[:, i]))) if rows else None
                            for i, j in enumerate(res.joint_names)}  # fmt: skip
    out["steps"] = int(res.steps)
    out["wall_time_s"] = float(res.wall_time_s)
    st = res.loop_stats
    if st is not None:  # a sampled run: what happened between the logged rows
        out["loop"] = {
            "ticks": int(st.ticks),
            "chatter": float(st.chatter),
            "step_time_mean_s": float(st.step_time_mean_s),
            "step_time_p99_s": float(st.step_time_p99_s),
            "peak_command": {j: float(st.peak_command[i]) for i, j in enumerate(res.joint_names)},
        }
    verdict = judge(res, tolerance)
    out["verdict"] = verdict.to_dict()
    if res.status == "ok" and not verdict.within:
        out["status"] = "off-track"
        out["message"] = verdict.describe(res.error_name)
    if res.plant is not None:
        out["plant"] = res.plant
    if getattr(res, "safety", None) is not None:
        out["safety"] = res.safety
    if effort is not None:
        out["effort_limit"] = {j: (float(e) if np.isfinite(e) else None) for j, e in zip(res.joint_names, effort,
                                                                                         strict=True)}  # fmt: skip
        out["effort_exceeded"] = effort_exceeded(res, effort)
    return out


def state_problem(y_parts: tuple[np.ndarray, np.ndarray, np.ndarray | None], threshold: float) -> str | None:
    """Why the loop cannot go on from (q, u, u_r) (u_r None: a controller without one), or None: a non-finite part,
    or |u| or |u_r| above ``threshold``."""
    q, u, ur = y_parts
    # the common case in three reductions (a NaN fails every comparison and falls through)
    if (float(np.abs(u).max()) <= threshold and (ur is None or float(np.abs(ur).max()) <= threshold)
            and math.isfinite(float(q @ q))):  # fmt: skip
        return None
    for name, v in zip(("q", "u", "u_r"), y_parts, strict=True):
        if v is None:
            continue
        if not np.all(np.isfinite(v)):
            return f"non-finite {name}"
        if name != "q" and np.max(np.abs(v)) > threshold:
            return f"runaway {name} (|{name}| > {threshold:g})"
    return None


class Log:
    """The rows of a run.  ``add(t, q, u, step, F)`` logs the true state (q, u), the applied F and what the step
    record holds; the record's type decides the parts (a :class:`ControlStep`'s joint part, a TaskStep's task part,
    for which ``frame`` names the frame)."""

    def __init__(self, robot: RobotModel, frame: str | None = None):
        self.robot, self.frame = robot, frame
        self.rows: dict[str, list] = {k: [] for k in ("t", "q", "u", "F", "phi", "realisation")}
        self.objectives: dict[str, list] = {}
        self.kind: str | None = None  #: ``joint`` or ``task``, from the first record
        self._fid = None
        self._bounds = None

    def _start(self, step) -> None:
        if hasattr(step, "x_r"):
            if self.frame is None:
                raise ValueError("a task step record needs the log's frame")
            self.kind = "task"
            self._fid = frame_id(self.robot, self.frame)
            self._bounds = self.robot.position_bounds()
            self.rows.update({k: [] for k in (*TASK_PART, "orientation_error")})
        else:
            self.kind = "joint"
            self.rows.update({k: [] for k in JOINT_PART})

    def add(self, t: float, q: np.ndarray, u: np.ndarray, step, F: np.ndarray | None = None) -> None:
        """One row: the state (q, u) at t, the step record of the law there, and the F applied (default the step's)."""
        if self.kind is None:
            self._start(step)
        r = self.rows
        x = self.robot.coordinates(q)
        r["t"].append(t)
        r["q"].append(x)
        r["u"].append(np.array(u, dtype=float))
        r["F"].append(step.F if F is None else F)
        r["phi"].append(step.phi)
        r["realisation"].append(step.realisation)
        if self.kind == "joint":
            r["u_r"].append(np.array(step.u_r, dtype=float))
            r["q_r"].append(step.q_r)
            r["qd_r"].append(step.qd_r)
            r["e_q"].append(step.e_q)
            r["e_u_norm"].append(float(np.linalg.norm(step.e_u)))
            return
        lo, hi = self._bounds
        fs = frame_state(self.robot, self._fid, q, u)  # the true state's, not the measured one's
        r["x"].append(fs.x)
        r["x_r"].append(step.x_r)
        r["margin"].append(float(np.min(np.minimum(x - lo, hi - x))))
        r["manipulability"].append(manipulability(fs.J))
        if len(step.e_x) == 6:  # a pose task: its orientation error (of the measured state)
            r["orientation_error"].append(float(np.linalg.norm(step.e_x[3:])))
        for name, v in step.objectives.items():
            self.objectives.setdefault(name, []).append(v)

    @property
    def last_time(self) -> float | None:
        return self.rows["t"][-1] if self.rows["t"] else None

    def result(self, status: str, message: str, steps: int, wall: float, stats: LoopStats | None = None
               ) -> SimulationResult:  # fmt: skip
        n = self.robot.nv
        r = self.rows

        def arr(key: str, width: int | None = n) -> np.ndarray:  # a run that stopped before its first record has none
            rows = r.get(key, [])
            if width is None:
                return np.array(rows, dtype=float).reshape(-1)
            return np.array(rows, dtype=float).reshape(-1, width) if rows else np.zeros((0, width))

        joint = self.kind != "task"
        part = (lambda k, w=n: arr(k, w)) if joint else (lambda k, w=n: None)  # noqa: E731
        res = SimulationResult(status, message, self.robot.joint_names, arr("t", None), arr("q"), arr("u"),
                               part("u_r"), part("q_r"), part("qd_r"), arr("F"), part("e_q"), arr("phi", None),
                               part("e_u_norm", None), arr("realisation", None), steps, wall, stats)  # fmt: skip
        if not joint:
            res.frame, res.x, res.x_r = self.frame, arr("x", 3), arr("x_r", 3)
            res.margin, res.manipulability = arr("margin", None), arr("manipulability", None)
            res.objectives = {k: np.array(v, dtype=float) for k, v in self.objectives.items()}
            res.orientation_error = arr("orientation_error", None) if r["orientation_error"] else None
        return res


__all__ = ["DEFAULT_TOLERANCE", "JOINT_PART", "REFUSALS", "Verdict", "judge", "TAIL_WINDOW", "TASK_PART", "Log",
           "LoopStats", "SimulationResult", "effort_exceeded", "state_problem", "summary", "tail_window"]  # fmt: skip
