"""Task-space references x_r(t) for a frame's position, twice continuously differentiable: a circle, minimum-jerk
waypoints (a line is two of them), a hold, and expressions in t; an orientation held beside any of them makes a
pose reference (:class:`OrientationHold`).

Each is called at a time t [s] and returns (x_r, x_r_dot, x_r_ddot), three 3-vectors [m, m/s, m/s^2]
in the world's axes, as the joint references of :mod:`gid_pin.reference.trajectories` return q_r and
its derivatives.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .. import arguments
from ..errors import ParameterError


class TaskSample(NamedTuple):
    """x_r, x_r_dot, x_r_ddot at one time [m, m/s, m/s^2]."""

    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray


def _point(name: str, value) -> np.ndarray:
    try:
        x = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError.invalid(name, "3 numbers [m]", value) from None
    if x.size != 3 or not np.isfinite(x).all():
        raise ParameterError.invalid(name, "3 finite numbers [m]", value)
    return x


class TaskReference:
    """Base class: x_r(t) of a frame's origin."""

    def __call__(self, t: float) -> TaskSample:
        raise NotImplementedError


class Circle(TaskReference):
    """x_r = c + r (cos(2 pi f t + phase) e1 + sin(2 pi f t + phase) e2), e1 and e2 orthonormal, spanning the plane
    normal to ``normal`` (n, normalised):

        e1 = n x z / |n x z|  (z = (0, 0, 1); (1, 0, 0) instead where |n_z| >= 0.9),   e2 = n x e1,

    so the path starts (t = 0, phase 0) at c + r e1 and turns about n by the right-hand rule.  With the default
    normal (1, 0, 0): e1 = (0, -1, 0), e2 = (0, 0, -1), a circle in the y-z plane starting at c - r y and going
    down first."""

    def __init__(self, center: Sequence[float], radius: float, frequency: float, normal: Sequence[float] = (1, 0, 0),
                 phase: float = 0.0):  # fmt: skip
        self.center = _point("center", center)
        self.radius = arguments.number("radius", radius, positive=True, unit="[m]")
        self.frequency = arguments.number("frequency", frequency, nonneg=True, unit="[Hz]")
        self.phase = arguments.number("phase", phase, unit="[rad]")
        n = _point("normal", normal)
        if np.linalg.norm(n) < 1e-12:
            raise ParameterError.invalid("normal", "a non-zero vector", normal)
        n = n / np.linalg.norm(n)
        helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        self.e1 = np.cross(n, helper)
        self.e1 /= np.linalg.norm(self.e1)
        self.e2 = np.cross(n, self.e1)

    def __call__(self, t: float) -> TaskSample:
        w = 2.0 * math.pi * self.frequency
        a = w * t + self.phase
        c, s = math.cos(a), math.sin(a)
        r = self.radius
        x = self.center + r * (c * self.e1 + s * self.e2)
        xd = r * w * (-s * self.e1 + c * self.e2)
        xdd = -r * w * w * (c * self.e1 + s * self.e2)
        return TaskSample(x, xd, xdd)


def minimum_jerk(s: float) -> tuple[float, float, float]:
    """sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] and its first two derivatives in s (zero velocity and
    acceleration at both ends)."""
    s = min(max(s, 0.0), 1.0)
    value = s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
    return value, 30.0 * s * s * (1.0 - s) ** 2, 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)


class Waypoints(TaskReference):
    """Straight segments between waypoints, each timed by minimum jerk over its duration; held at the last one.

    A line is two waypoints.  ``durations[i]`` [s] is the time from waypoint i to i + 1; the motion
    starts at ``t0``.
    """

    def __init__(self, points: Sequence[Sequence[float]], durations: Sequence[float] | float, t0: float = 0.0):
        if not isinstance(points, (list, tuple)) or len(points) < 2:
            raise ParameterError.invalid("waypoints", "a list of at least two points [m]", points)
        self.points = [_point(f"waypoints[{i}]", p) for i, p in enumerate(points)]
        n = len(self.points) - 1
        d = [durations] * n if np.isscalar(durations) else list(durations)
        if len(d) != n:
            raise ParameterError.invalid("durations", f"{n} durations [s], one per segment", durations)
        self.durations = [arguments.number(f"durations[{i}]", v, positive=True, unit="[s]") for i, v in enumerate(d)]
        self.t0 = arguments.number("t0", t0, unit="[s]")
        self._starts = np.concatenate([[self.t0], self.t0 + np.cumsum(self.durations)])

    def __call__(self, t: float) -> TaskSample:
        zero = np.zeros(3)
        if t <= self._starts[0]:
            return TaskSample(self.points[0].copy(), zero, zero.copy())
        i = int(np.searchsorted(self._starts, t, side="right")) - 1
        if i >= len(self.durations):
            return TaskSample(self.points[-1].copy(), zero, zero.copy())
        T = self.durations[i]
        s, ds, dds = minimum_jerk((t - self._starts[i]) / T)
        a, b = self.points[i], self.points[i + 1]
        return TaskSample(a + s * (b - a), (ds / T) * (b - a), (dds / (T * T)) * (b - a))


class TaskExpression(TaskReference):
    """x_r(t) = (e_0(t), e_1(t), e_2(t)): three expressions in t, as the joint references' ``expression`` type, with
    their derivatives taken symbolically (:class:`gid_pin.reference.expression.Expression`)."""

    def __init__(self, expressions: Sequence[str]):
        from .expression import Expression

        if not isinstance(expressions, (list, tuple)) or len(expressions) != 3:
            raise ParameterError.invalid("expressions", "3 expressions in t [m], one per axis", expressions)
        self.expressions = [Expression(str(e)) for e in expressions]

    def __call__(self, t: float) -> TaskSample:
        ex = self.expressions
        return TaskSample(np.array([e(t) for e in ex]), np.array([e.d1(t) for e in ex]),
                          np.array([e.d2(t) for e in ex]))  # fmt: skip


class Offset(TaskReference):
    """Another reference moved by a constant vector: the config's ``origin: start`` (points relative to the frame's
    start)."""

    def __init__(self, inner: TaskReference, offset: Sequence[float]):
        self.inner, self.offset = inner, _point("offset", offset)

    def __call__(self, t: float) -> TaskSample:
        s = self.inner(t)
        return TaskSample(s.x + self.offset, s.xd, s.xdd)


class OrientationHold(TaskReference):
    """A pose reference: a position path (any :class:`TaskReference`) and an orientation held still, R_r (3 x 3).

    Called at t it returns the position's sample; ``rotation`` is R_r.  A frame given this reference runs the pose
    task (6-D error, :mod:`gid_pin.control.task.law`'s orientation_error)."""

    def __init__(self, position: TaskReference, rotation):
        R = np.asarray(rotation, dtype=float)
        if R.shape != (3, 3) or not np.isfinite(R).all() or np.abs(R.T @ R - np.eye(3)).max() > 1e-9 \
                or np.linalg.det(R) < 0:  # fmt: skip
            raise ParameterError.invalid("rotation", "a rotation matrix (3 x 3, orthonormal, det +1)", rotation)
        self.position, self.rotation = position, R

    def __call__(self, t: float) -> TaskSample:
        return self.position(t)


class Hold(TaskReference):
    """x_r = x0: a point held still."""

    def __init__(self, point: Sequence[float]):
        self.point = _point("point", point)

    def __call__(self, t: float) -> TaskSample:
        return TaskSample(self.point.copy(), np.zeros(3), np.zeros(3))


__all__ = ["Circle", "Hold", "Offset", "OrientationHold", "TaskExpression", "TaskReference", "TaskSample",
           "Waypoints", "minimum_jerk"]
