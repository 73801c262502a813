"""An excitation trajectory for identification: a band-limited Fourier series per joint (Swevers, Ganseman, Tukel,
De Schutter, Van Brussel 1997), started and ended at rest.

    D_i(t) = sum_{l=1..L} a_il / (w_f l) sin(w_f l t) - b_il / (w_f l) cos(w_f l t),    w_f = 2 pi f_0,

is periodic with period 1 / f_0 and holds only the harmonics up to L f_0 (band-limited: the drives follow it, and
its frequencies are known).  The run's trajectory is q_r(t) = q_s + w(t) (D(t) - D(0)), q_s the start, with w the
quintic smoothstep 0 -> 1 over the first ``ramp`` seconds and 1 -> 0 over the last: q_r starts and ends at q_s, at
rest.  Its coefficients are drawn from a seed and scaled per joint to keep q_r inside the joint limits (with a
margin) and |q_r_dot| below a fraction of the velocity limit.  Among a few seeds the one whose per-joint regressors
[q_r_ddot, q_r_dot, sign(q_r_dot)] are best conditioned is kept (Swevers optimise the condition number too).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from .trajectories import Reference, ReferenceSample


def smoothstep(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The quintic 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] (0 before, 1 after) and its first two derivatives in s."""
    s = np.clip(s, 0.0, 1.0)
    return (s**3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2, 60 * s * (1 - s) * (1 - 2 * s))


class FourierExcitation(Reference):
    """q_r(t) = start + w(t) (D(t) - D(0)) of size n: ``a``, ``b`` the (n, L) coefficients [rad/s or m/s],
    ``base_frequency`` f_0 [Hz], ``duration`` [s] (the ramp down ends there) and ``ramp`` [s]."""

    def __init__(self, start, a, b, base_frequency: float, duration: float, ramp: float = 1.0):
        try:
            self.start = np.asarray(start, dtype=float).reshape(-1)
            self.a, self.b = np.atleast_2d(np.asarray(a, dtype=float)), np.atleast_2d(np.asarray(b, dtype=float))
        except (TypeError, ValueError):
            raise ParameterError("excitation: expected numbers: start, and a and b (joints x harmonics)") from None
        self.n = self.start.size
        if self.a.shape != self.b.shape or self.a.ndim != 2 or self.a.shape[0] != self.n:
            raise ParameterError(f"excitation: expected a and b of shape ({self.n}, harmonics)")
        if not all(np.all(np.isfinite(x)) for x in (self.start, self.a, self.b)):
            raise ParameterError("excitation: expected finite start, a and b")
        if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in (base_frequency, duration, ramp)):
            raise ParameterError("excitation: expected finite base_frequency, duration and ramp [Hz, s]")
        if not (base_frequency > 0 and duration > 2 * ramp >= 0):
            raise ParameterError("excitation: expected base_frequency > 0 and duration > 2 ramp >= 0 [Hz, s]")
        self.omega = 2 * math.pi * float(base_frequency)
        self.duration, self.ramp = float(duration), float(ramp)
        self._l = np.arange(1, self.a.shape[1] + 1) * self.omega  # w_f l
        self._d0 = -(self.b / self._l).sum(axis=1)  # D(0)

    def _series(self, t: float):
        wl = self._l
        s, c = np.sin(wl * t), np.cos(wl * t)
        D = (self.a / wl * s - self.b / wl * c).sum(axis=1) - self._d0
        Dd = (self.a * c + self.b * s).sum(axis=1)
        Ddd = (-self.a * wl * s + self.b * wl * c).sum(axis=1)
        return D, Dd, Ddd

    def _window(self, t: float) -> tuple[float, float, float]:
        """(w, w_dot, w_ddot) at one time (:meth:`_windows`)."""
        w, wd, wdd = self._windows(np.array([float(t)]))[0]
        return float(w), float(wd), float(wdd)

    def samples(self, times: np.ndarray) -> np.ndarray:
        """[q_r | q_r_dot | q_r_ddot] at each time (len(times), 3, n), vectorised: the same numbers as ``__call__``."""
        t = np.asarray(times, dtype=float)[:, None, None]
        wl = self._l[None, None, :]
        s, c = np.sin(wl * t)[:, 0], np.cos(wl * t)[:, 0]  # (T, L)
        D = s @ (self.a / self._l).T - c @ (self.b / self._l).T - self._d0
        Dd = c @ self.a.T + s @ self.b.T
        Ddd = -s @ (self.a * self._l).T + c @ (self.b * self._l).T
        w = self._windows(t[:, 0, 0])
        out = np.empty((len(t), 3, self.n))
        out[:, 0] = self.start + w[:, :1] * D
        out[:, 1] = w[:, 1:2] * D + w[:, :1] * Dd
        out[:, 2] = w[:, 2:3] * D + 2 * w[:, 1:2] * Dd + w[:, :1] * Ddd
        return out

    def _windows(self, t: np.ndarray) -> np.ndarray:
        """(w, w_dot, w_ddot) at each time (len(t), 3): :meth:`_window` over an array."""
        if self.ramp == 0:
            return np.column_stack([np.ones_like(t), np.zeros_like(t), np.zeros_like(t)])
        r = self.ramp
        up, dup, ddup = smoothstep(t / r)
        down, ddown, dddown = smoothstep((self.duration - t) / r)
        # w = up * down, the second factor's derivative in t carrying the sign of -1/r
        return np.column_stack([up * down, dup / r * down - up * ddown / r,
                                ddup / r**2 * down - 2 * dup / r * ddown / r + up * dddown / r**2])  # fmt: skip

    def __call__(self, t: float) -> ReferenceSample:
        D, Dd, Ddd = self._series(float(t))
        w, wd, wdd = self._window(float(t))
        return ReferenceSample(self.start + w * D, wd * D + w * Dd, wdd * D + 2 * wd * Dd + w * Ddd)


def limits_room(start: np.ndarray, lower: np.ndarray, upper: np.ndarray, velocity: np.ndarray, margin: float,
                speed_fraction: float) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """How far each joint may swing from ``start`` inside [lower + margin, upper - margin] (1 where it has no
    range) and how fast (``speed_fraction`` of the velocity limit; inf where none)."""
    room = np.minimum(start - (np.asarray(lower) + margin), (np.asarray(upper) - margin) - start)
    room = np.where(np.isfinite(room), room, 1.0)
    if np.any(room <= 0):
        j = int(np.argmin(room))
        raise ParameterError(f"excitation: joint {j} starts within {margin:g} of its limits: no room to excite it")
    return room, np.where(np.isfinite(velocity), speed_fraction * np.asarray(velocity), np.inf)


def fitted(start: np.ndarray, a: np.ndarray, b: np.ndarray, room: np.ndarray, vmax: np.ndarray,
           base_frequency: float, duration: float, ramp: float, grid: np.ndarray) -> FourierExcitation:  # fmt: skip
    """The excitation of the coefficients ``a``, ``b`` scaled per joint to 95 % of its ``room`` and speed ``vmax``
    on ``grid`` (any coefficients give one inside the limits)."""
    S = FourierExcitation(start, a, b, base_frequency, duration, ramp).samples(grid)
    scale = np.minimum(room / np.maximum(np.max(np.abs(S[:, 0] - start), axis=0), 1e-12),
                       vmax / np.maximum(np.max(np.abs(S[:, 1]), axis=0), 1e-12))  # fmt: skip
    scale = 0.95 * np.minimum(scale, 1e6)
    return FourierExcitation(start, a * scale[:, None], b * scale[:, None], base_frequency, duration, ramp)


def grid_of(duration: float) -> np.ndarray:
    """The times the limits are checked at (200 a second)."""
    return np.linspace(0.0, duration, int(duration * 200) + 1)


def excitation(start: np.ndarray, lower: np.ndarray, upper: np.ndarray, velocity: np.ndarray, duration: float,
               seed: int = 0, harmonics: int = 5, base_frequency: float = 0.1, ramp: float = 1.0,
               margin: float = 0.1, speed_fraction: float = 0.4, tries: int = 8,
               collides=None) -> FourierExcitation:  # fmt: skip
    """The excitation about ``start`` [rad or m] of the best conditioned of ``tries`` draws from ``seed``, inside
    [lower + margin, upper - margin] and below ``speed_fraction`` of the velocity limits (inf: none; a joint
    without a range swings 1 rad or m at most).  ``collides``: a function of times (200 a second) and the joint
    coordinates at them (rows) that says where the arm would touch itself (a description, or None); a draw that
    touches is passed over for the next best, and where all do, :class:`ParameterError` says the first one's."""
    start = np.asarray(start, dtype=float)
    n = start.size
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or not 1 <= harmonics <= 100:
        raise ParameterError.invalid("harmonics", "a whole number from 1 to 100", harmonics)
    for name, v in (("duration", duration), ("base_frequency", base_frequency), ("ramp", ramp)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
            raise ParameterError.invalid(name, "a finite number > 0", v)
    room, vmax = limits_room(start, lower, upper, velocity, margin, speed_fraction)
    grid = grid_of(duration)
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(tries):
        a, b = rng.uniform(-1, 1, (n, harmonics)), rng.uniform(-1, 1, (n, harmonics))
        ref = fitted(start, a, b, room, vmax, base_frequency, duration, ramp, grid)
        S = ref.samples(grid)
        cond = 0.0
        for j in range(n):
            X = np.column_stack([S[:, 2, j], S[:, 1, j], np.sign(S[:, 1, j])])
            X = X / np.maximum(np.linalg.norm(X, axis=0), 1e-300)
            cond = max(cond, float(np.linalg.cond(X)))
        draws.append((cond, len(draws), ref))
    first = None
    for cond, _, ref in sorted(draws, key=lambda d: d[:2]):  # the best conditioned first
        hit = collides(grid, ref.samples(grid)[:, 0]) if collides is not None else None
        if hit is None:
            ref.condition = cond  # the worst joint's condition number of its normalised regressor
            ref.limits = (room, vmax)
            return ref
        first = first or hit
    raise ParameterError(f"excitation: each of the {tries} draws of seed {seed} makes the arm touch itself (the best "
                         f"conditioned: {first}): another seed, or less room (margin, speed_fraction)")  # fmt: skip


__all__ = ["FourierExcitation", "excitation", "fitted", "grid_of", "limits_room", "smoothstep"]
