"""A smooth start: any reference, joint or task space, begun at rest.

A shipped path such as a sinusoid of phase 0 starts moving (configs/fr3.yaml: q_r_dot(0) = 0.377 rad/s on every
joint) while a robot starts at rest: the error then jumps at the first tick (0.10 rad peak on the FR3, the
joints overshooting by 26 %). With the quintic smoothstep

    s(x) = 10 x^3 - 15 x^4 + 6 x^5,  x = t / T in [0, 1]  (s = 1 past T),

s(0) = s'(0) = s''(0) = 0 and s(1) = 1, s'(1) = s''(1) = 0, the reference's motion away from its start is ramped
in over the first T seconds:

    r_s(t) = r(0) + s(t/T) (r(t) - r(0)),
    r_s'   = s' (r - r(0)) / T + s r',
    r_s''  = s'' (r - r(0)) / T^2 + 2 s' r' / T + s r''.

So r_s(0) = r(0), r_s'(0) = 0 and r_s''(0) = 0 (a start at rest, C^2), and r_s = r from T on: the run's tail tracks
the same path. (The excitation of :mod:`.excitation` ramps its amplitude the same way.)
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from .task import TaskReference, TaskSample
from .trajectories import Reference, ReferenceSample


def smoothstep(x: float) -> tuple[float, float, float]:
    """(s, ds/dx, d^2s/dx^2) of the quintic smoothstep at x, clamped to [0, 1]."""
    if x <= 0.0:
        return 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    x2 = x * x
    return x2 * x * (10.0 - 15.0 * x + 6.0 * x2), 30.0 * x2 * (1.0 - x) ** 2, 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)


def _ramp(value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise ParameterError.invalid("ramp", "a duration > 0 [s]", value)
    return float(value)


def _blend(T: float, t: float, p0, p, v, a):
    s, ds, dds = smoothstep(t / T)
    d = p - p0
    return p0 + s * d, ds * d / T + s * v, dds * d / (T * T) + 2.0 * ds * v / T + s * a


class SmoothStart(Reference):
    """A joint reference begun at rest: its motion ramped in over the first ``ramp`` [s] (the module's r_s)."""

    def __init__(self, inner: Reference, ramp: float):
        self.inner, self.ramp, self.n = inner, _ramp(ramp), inner.n
        self._q0 = np.array(inner(0.0).q, dtype=float)

    def __call__(self, t: float) -> ReferenceSample:
        r = self.inner(t)
        if t >= self.ramp:
            return r
        return ReferenceSample(*_blend(self.ramp, t, self._q0, r.q, r.qd, r.qdd))


class TaskSmoothStart(TaskReference):
    """A task reference's position begun at rest, the same way (a pose reference wraps it as its position)."""

    def __init__(self, inner: TaskReference, ramp: float):
        self.inner, self.ramp = inner, _ramp(ramp)
        self._x0 = np.array(inner(0.0).x, dtype=float)

    def __call__(self, t: float) -> TaskSample:
        r = self.inner(t)
        if t >= self.ramp:
            return r
        return TaskSample(*_blend(self.ramp, t, self._x0, r.x, r.xd, r.xdd))


__all__ = ["SmoothStart", "TaskSmoothStart", "smoothstep"]
