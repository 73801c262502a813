"""Reference trajectories q_r(t) with analytic q_r_dot and q_r_ddot.

Each reference returns joint coordinates (size nv, [rad] or [m]); the controller turns
them into a configuration with ``RobotModel.configuration``.  Adding a kind of
reference means adding one subclass of :class:`Reference`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numba import njit

from ..errors import ParameterError
from .expression import Expression


class ReferenceSample(NamedTuple):
    """q_r, q_r_dot, q_r_ddot at one time, each of size nv."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


class Reference:
    """Base class: a twice continuously differentiable q_r(t)."""

    #: number of joint coordinates
    n: int

    def __call__(self, t: float) -> ReferenceSample:
        raise NotImplementedError

    def samples(self, times: np.ndarray) -> np.ndarray:
        """[q_r | q_r_dot | q_r_ddot] at each time: an array (len(times), 3, n), row i = ``self(times[i])``.

        The compiled loops (:mod:`gid_pin.sim.compiled`) take the reference this way, a block of
        times at once; subclasses may compute it faster, with the same numbers as ``__call__``.
        """
        out = np.empty((len(times), 3, self.n))
        for i, t in enumerate(times):
            s = self(float(t))
            out[i, 0], out[i, 1], out[i, 2] = s.q, s.qd, s.qdd
        return out


class PaperRPReference(Reference):
    """The RP arm reference of the paper, (114)-(115).

    q_r1 = pi sin(pi/6 t) [rad],  q_r2 = 2 l (1 - 0.5 cos q_r1) [m].
    """

    n = 2

    def __init__(self, l: float = 1.0):  # noqa: E741 - the paper's symbol
        self.l = float(l)

    def __call__(self, t: float) -> ReferenceSample:
        w = math.pi / 6.0
        th = math.pi * math.sin(w * t)
        thd = math.pi * w * math.cos(w * t)
        thdd = -math.pi * w * w * math.sin(w * t)
        s, c = math.sin(th), math.cos(th)
        d = 2.0 * self.l * (1.0 - 0.5 * c)
        dd = self.l * s * thd
        ddd = self.l * (c * thd * thd + s * thdd)
        return ReferenceSample(np.array([th, d]), np.array([thd, dd]), np.array([thdd, ddd]))


class Sinusoid(Reference):
    """Per joint q_r = offset + amplitude sin(2 pi frequency t + phase).

    offset [rad or m] of size n; amplitude [rad or m], frequency [Hz], phase [rad] each of
    size n or one number for every joint.
    """

    def __init__(
        self,
        offset: Sequence[float],
        amplitude: Sequence[float] | float,
        frequency: Sequence[float] | float,
        phase: Sequence[float] | float = 0.0,
    ):
        self.offset = np.asarray(offset, dtype=float).reshape(-1)
        self.n = self.offset.size

        def per_joint(v, name):
            arr = np.asarray(v, dtype=float)
            if arr.ndim > 1 or arr.size not in (1, self.n):
                raise ParameterError(f"Sinusoid {name}: expected 1 or {self.n} values, got {arr.size}")
            return np.broadcast_to(arr.reshape(-1), (self.n,)).copy()

        self.amplitude = per_joint(amplitude, "amplitude")
        self.omega = 2.0 * math.pi * per_joint(frequency, "frequency")
        self.phase = per_joint(phase, "phase")
        # rows: offset, amplitude, omega, phase, q_r_dot amplitude, q_r_ddot amplitude
        self._table = np.array([self.offset, self.amplitude, self.omega, self.phase, self.amplitude * self.omega,
                                -self.amplitude * self.omega**2])  # fmt: skip

    def __call__(self, t: float) -> ReferenceSample:
        out = np.empty((3, self.n))  # fresh each call: the sample owns it
        _sinusoid(float(t), self._table, out)
        return _new(ReferenceSample, (out[0], out[1], out[2]))

    def samples(self, times: np.ndarray) -> np.ndarray:
        out = np.empty((len(times), 3, self.n))
        _sinusoids(np.ascontiguousarray(times, dtype=float), self._table, out)
        return out


_new = tuple.__new__


@njit(cache=True)
def _sinusoid(t, table, out):
    """q_r, q_r_dot, q_r_ddot of :class:`Sinusoid` into the rows of out (compiled: one call, not eight numpy ops)."""
    for i in range(table.shape[1]):
        arg = table[2, i] * t + table[3, i]
        s = math.sin(arg)
        out[0, i] = table[0, i] + table[1, i] * s
        out[1, i] = table[4, i] * math.cos(arg)
        out[2, i] = table[5, i] * s


@njit(cache=True)
def _sinusoids(times, table, out):
    """:func:`_sinusoid` at each time, into out[i]."""
    for k in range(times.shape[0]):
        _sinusoid(times[k], table, out[k])


class Quintic(Reference):
    """Rest-to-rest quintic move from ``start`` to ``goal`` over ``duration`` [s], starting at ``t0`` [s].

    q_r = start + (goal - start) (10 s^3 - 15 s^4 + 6 s^5), s = (t - t0)/duration clipped to [0, 1]:
    zero velocity and acceleration at both ends.
    """

    def __init__(self, start: Sequence[float], goal: Sequence[float], duration: float, t0: float = 0.0):
        self.start = np.asarray(start, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        self.duration = float(duration)
        self.t0 = float(t0)
        self.n = self.start.size

    def __call__(self, t: float) -> ReferenceSample:
        s = min(max((t - self.t0) / self.duration, 0.0), 1.0)
        delta = self.goal - self.start
        T = self.duration
        p = 10 * s**3 - 15 * s**4 + 6 * s**5
        pd = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
        pdd = (60 * s - 180 * s**2 + 120 * s**3) / T**2
        return ReferenceSample(self.start + delta * p, delta * pd, delta * pdd)


class ExpressionReference(Reference):
    """Per joint an expression in t, e.g. ``pi*sin(pi/6*t)``, with exact derivatives (see :mod:`expression`)."""

    def __init__(self, expressions: Sequence[str]):
        self.expressions = [Expression(text) for text in expressions]
        self.n = len(self.expressions)

    def __call__(self, t: float) -> ReferenceSample:
        ex = self.expressions
        return ReferenceSample(
            np.array([e(t) for e in ex]),
            np.array([e.d1(t) for e in ex]),
            np.array([e.d2(t) for e in ex]),
        )
