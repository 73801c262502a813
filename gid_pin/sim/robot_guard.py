"""What stops a robot beside the controller: the stall rule and the robot-sized tracking-error bound.

The sampled loop asks a robot plant (``plant.hardware``) for its :class:`RobotGuard` and, every tick, hands it
the time that passed on the robot's clock since the last state and the step record the controller returned.
When a rule fires the loop ends the run with status ``stopped`` and the message the rule wrote; the plant then
brings the arm to rest as at any of its limits (:meth:`gid_pin.sim.plants.franka.FrankaPlant.close`: a damping
stop, its torque rate limited).  Nothing here is inside the law: the guard sees the state and the record, and
never changes a command.

- **The stall rule.** A robot's clock moves on while the command is late (lost periods, the last torque held by
  the robot: franky-sim's lockstep; a real Franka holds it for a few periods and then stops with its own
  reflex).  The controller is told the real gap (:meth:`GIDController.elapse`) and rides through a short one;
  a gap longer than ``max_stall`` [s] means the arm ran open loop for that long: the run stops.
- **The error bound.** A tracking error past ``max_error`` (joint space: ‖e_q‖ [rad]; task space: the frame's
  position error ‖e_x‖ [m]) means the law is not tracking, whatever its cause (gains the arm cannot realise, a
  collision, a model far off): the run stops before the arm goes further.  The controller's own watchdog
  (``controller.watchdog_error_bound``) is a divergence check of the law, 10 rad by default; this one is the
  robot's, well inside the workspace.
- **The acceleration limit.** Where the config gives the arm's (``robot.limits.acceleration``, the maker's
  published limits: the URDF has none), a joint whose measured acceleration, (u_k+1 - u_k) over the time that
  passed on the robot's clock, passes it stops the run: a collision, a gain the arm cannot take, a torque step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import ParameterError

#: the longest gap [s] between two states of the robot a run rides through (the robot's clock, lost periods
#: included), by default: 50 periods at 1 kHz. Measured (docs/franka.md, "Stalls and load"): with both cores busy
#: a 30 s franky-sim run lost no tick; a frozen gid-sim (100 ms) is past it, and with the rule at 0.5 s the default
#: rode through 28 such freezes in 20 s.
MAX_STALL = 0.05
#: the default robot-sized bound of the tracking error: joint space [rad] (‖e_q‖), task space [m] (‖e_x‖ of the
#: frame's position): far above what the shipped FR3 configs reach through franky-sim from their smooth start
#: (docs/franka.md, "Stalls and load"), far below the 0.45 rad per joint that gains 10 x too high reached.
MAX_ERROR = {"joint": 0.1, "task": 0.03}
#: the largest bound a config may set (the issue's "robot-sized": at most 0.2 rad, 0.05 m)
MAX_ERROR_CAP = {"joint": 0.2, "task": 0.05}


@njit(cache=True)
def _norm(v, n):  # pragma: no cover - compiled
    """|v[:n]| (a NaN propagates)."""
    s = 0.0
    for j in range(n):
        s += v[j] * v[j]
    return math.sqrt(s)


@njit(cache=True)
def _within(u, u_before, limit, gap):  # pragma: no cover - compiled
    """Every joint's |u - u_before| <= limit gap (a NaN is not)."""
    for j in range(u.size):
        if not abs(u[j] - u_before[j]) <= limit[j] * gap:
            return False
    return True


@dataclass(frozen=True)
class RobotGuard:
    """The stall rule and the error bound of a robot run (``plant.max_stall`` [s], ``plant.max_error``: joint
    [rad] and task [m]; :data:`MAX_STALL`, :data:`MAX_ERROR` by default)."""

    max_stall: float = MAX_STALL
    max_error_joint: float = MAX_ERROR["joint"]
    max_error_task: float = MAX_ERROR["task"]
    #: the joints' acceleration limits [rad/s^2 or m/s^2] (robot.limits.acceleration), or None: not watched
    max_acceleration: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.max_stall, (int, float)) and math.isfinite(self.max_stall) and self.max_stall > 0):
            raise ParameterError(f"plant.max_stall: expected a time > 0 [s], got {self.max_stall!r}")
        for kind, unit in (("joint", "[rad]"), ("task", "[m]")):
            v = getattr(self, f"max_error_{kind}")
            cap = MAX_ERROR_CAP[kind]
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 < v <= cap):
                raise ParameterError(f"plant.max_error.{kind}: expected a bound in (0, {cap:g}] {unit}, got {v!r}")
        a = self.max_acceleration
        if a is not None and not (isinstance(a, tuple) and all(isinstance(x, (int, float)) and x > 0 for x in a)):
            raise ParameterError(f"robot.limits.acceleration: expected limits > 0 [rad/s^2], got {a!r}")
        object.__setattr__(self, "_limit", None if a is None else np.asarray(a, dtype=float))
        if a is not None:  # compiled here, not in a robot's first tick
            _within(np.zeros(len(a)), np.zeros(len(a)), self._limit, 1e-3)
        _norm(np.zeros(3), 3)

    def motion(self, t: float, u_before: np.ndarray, u: np.ndarray, gap: float, joints: list[str]) -> str | None:
        """The acceleration limit's message where a joint's velocity changed faster than its limit over ``gap`` [s]
        of the robot's clock, else None."""
        if self._limit is None or not gap > 0:
            return None
        if _within(u, u_before, self._limit, gap):  # the tick's cost at 1 kHz: one compiled call
            return None
        a = np.abs(u - u_before) / gap
        ratio = a / self._limit
        j = int(np.argmax(np.where(np.isnan(ratio), np.inf, ratio)))
        if not ratio[j] <= 1.0:
            return (f"{joints[j]} accelerated at {a[j]:.4g} rad/s^2, past robot.limits.acceleration "
                    f"{self.max_acceleration[j]:g} at t = {t:.6g} s: stopped")  # fmt: skip
        return None

    def stall(self, t: float, gap: float) -> str | None:
        """The stall rule's message where the robot's clock moved ``gap`` [s] between two states, else None."""
        if gap > self.max_stall:
            return (f"the robot's clock jumped {1e3 * gap:.1f} ms between two states at t = {t:.6g} s (the command "
                    f"held that long, past plant.max_stall {1e3 * self.max_stall:g} ms): stopped")  # fmt: skip
        return None

    def error(self, t: float, step) -> str | None:
        """The error bound's message where the step record's tracking error is past it, else None."""
        if step is None:
            return None
        e_x = getattr(step, "e_x", None)
        if e_x is not None:
            e = _norm(np.asarray(e_x, dtype=float), 3)
            if not e <= self.max_error_task:
                return (f"the frame's position error {e:.4g} m passed plant.max_error.task {self.max_error_task:g} m "
                        f"at t = {t:.6g} s: stopped")  # fmt: skip
            return None
        e = _norm(np.asarray(step.e_q, dtype=float), len(step.e_q))
        if not e <= self.max_error_joint:
            return (f"the tracking error |e_q| = {e:.4g} rad passed plant.max_error.joint {self.max_error_joint:g} rad "
                    f"at t = {t:.6g} s: stopped")  # fmt: skip
        return None


__all__ = ["MAX_ERROR", "MAX_ERROR_CAP", "MAX_STALL", "RobotGuard"]
