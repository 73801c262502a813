"""Joint goals as a reference: q_r(t) through waypoints, each reached at rest and held, the motions between them
timed by Ruckig (PyPI ``ruckig``, the jerk-limited online trajectory generator of franky and MoveIt 2) within the
arm's velocity, acceleration and jerk limits.

Between two goals p_i and p_i+1 Ruckig computes the time-optimal motion from rest to rest whose every joint keeps
|q_r_dot| <= v_max, |q_r_ddot| <= a_max and |q_r_dddot| <= j_max, all joints synchronised to end together.  Its
position is piecewise a cubic in t (seven phases of constant jerk), so q_r is C^2: the GID's q_r_ddot of (10) is
continuous, and a run that starts at rest at p_0 starts on its reference.  Each goal is then held for ``hold``
seconds; after the last, q_r stays there.  (Ruckig's community version computes point-to-point motions offline;
blending through a waypoint without stopping is its Pro version's, not used here.)

:class:`MoveThenRun` prefixes a run's own reference with one such motion: the arm where it is to the run's start
state (its position, velocity and acceleration at t = 0, Ruckig's target state), then the run, its clock shifted
by the move's duration: ``plant.move_to_start`` on a robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import ParameterError
from .trajectories import Reference, ReferenceSample


def _limits(name: str, v, n: int) -> np.ndarray:
    a = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(a) & (a > 0)):
        raise ParameterError.invalid(name, f"{n} limits > 0, finite", v)
    return a


def ruckig_motion(start: ReferenceSample, target: ReferenceSample, v_max, a_max, j_max):
    """Ruckig's time-optimal motion from the state ``start`` to ``target`` (positions, velocities, accelerations)
    within the limits, as ``(duration, at)``: ``at(t)`` is (q, q_dot, q_ddot) at t in [0, duration]."""
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    n = len(start.q)
    inp = InputParameter(n)
    inp.current_position, inp.current_velocity, inp.current_acceleration = (list(map(float, x)) for x in start)
    inp.target_position, inp.target_velocity, inp.target_acceleration = (list(map(float, x)) for x in target)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = (list(map(float, x)) for x in (v_max, a_max, j_max))
    traj = Trajectory(n)
    result = Ruckig(n).calculate(inp, traj)
    if result not in (Result.Working, Result.Finished):
        raise ParameterError(f"waypoints: Ruckig found no motion within the limits ({result.name}); is a target "
                             "velocity or acceleration beyond them?")  # fmt: skip
    duration = float(traj.duration)

    def at(t: float):
        p, v, a = traj.at_time(min(max(t, 0.0), duration))
        return np.asarray(p), np.asarray(v), np.asarray(a)

    return duration, at


class JointWaypoints(Reference):
    """q_r from ``start`` through the joint goals ``points`` (each a vector of n), at rest at each and held there
    ``hold`` [s], the motions timed by Ruckig within ``v_max``, ``a_max``, ``j_max`` (per joint, already scaled by
    the user's speed fraction).  ``goal_times``: when each goal is reached; ``duration``: the last goal's reach plus
    its hold."""

    def __init__(self, start: Sequence[float], points: Sequence[Sequence[float]], v_max, a_max, j_max,
                 hold: float = 0.0):  # fmt: skip
        start = np.asarray(start, dtype=float)
        self.n = n = start.size
        pts = [np.asarray(p, dtype=float) for p in points]
        if not pts or any(p.shape != (n,) or not np.all(np.isfinite(p)) for p in pts):
            raise ParameterError.invalid("points", f"one or more joint goals of {n} finite coordinates", points)
        if not (isinstance(hold, (int, float)) and math.isfinite(hold) and hold >= 0):
            raise ParameterError.invalid("hold", "a duration >= 0 [s]", hold)
        self.v_max, self.a_max, self.j_max = (_limits(k, v, n) for k, v in (("max_velocity", v_max),
                                              ("max_acceleration", a_max), ("max_jerk", j_max)))  # fmt: skip
        self.start, self.points, self.hold = start, pts, float(hold)
        zero = np.zeros(n)
        self._segments = []  # (t_begin, duration, at, goal)
        t, here = 0.0, start
        self.goal_times = []
        for p in pts:
            d, at = ruckig_motion(ReferenceSample(here, zero, zero), ReferenceSample(p, zero, zero),
                                  self.v_max, self.a_max, self.j_max)  # fmt: skip
            self._segments.append((t, d, at, p))
            t += d
            self.goal_times.append(t)
            t += self.hold
            here = p
        self.duration = t
        self._begins = np.array([s[0] for s in self._segments])

    def __call__(self, t: float) -> ReferenceSample:
        i = int(np.searchsorted(self._begins, t, side="right")) - 1
        if i < 0:
            zero = np.zeros(self.n)
            return ReferenceSample(self.start.copy(), zero, zero.copy())
        t0, d, at, goal = self._segments[i]
        if t - t0 >= d:  # holding at the goal
            zero = np.zeros(self.n)
            return ReferenceSample(goal.copy(), zero, zero.copy())
        return ReferenceSample(*at(t - t0))


class MoveThenRun(Reference):
    """A motion from the state ``here`` (the arm's: position, velocity) to ``run``'s start state, timed by Ruckig
    within the limits, then ``run`` with its clock shifted by the motion's duration :attr:`move_time`."""

    def __init__(self, here: Sequence[float], run: Reference, v_max, a_max, j_max, u_here=None):
        here = np.asarray(here, dtype=float)
        self.n = n = here.size
        self.inner = run
        zero = np.zeros(n)
        u_here = zero if u_here is None else np.asarray(u_here, dtype=float)
        v_max, a_max, j_max = (_limits(k, v, n) for k, v in (("max_velocity", v_max), ("max_acceleration", a_max),
                                                            ("max_jerk", j_max)))  # fmt: skip
        self.move_time, self._at = ruckig_motion(ReferenceSample(here, u_here, zero), run(0.0), v_max, a_max, j_max)
        self.phases = [{"name": "move to start", "t0": 0.0, "t1": self.move_time},
                       {"name": "run", "t0": self.move_time}]  # fmt: skip

    def __call__(self, t: float) -> ReferenceSample:
        if t < self.move_time:
            return ReferenceSample(*self._at(t))
        return self.inner(t - self.move_time)


__all__ = ["JointWaypoints", "MoveThenRun", "ruckig_motion"]
