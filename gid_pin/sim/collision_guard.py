"""Collision detection from the momentum observer's residual (the ``safety.collision`` config section).

The observer of the compensation (:mod:`gid_pin.control.compensation.observer`) estimates the torque the model
does not explain, r ~ tau_d = tau_ext + (the model's error) (De Luca, Haddadin et al., "Robot collisions: a survey
on detection, isolation, and identification", IEEE T-RO 2017: the generalized-momentum residual).  The
compensation cancels r, so a contact is not seen as a tracking error: the arm pushes on (the box of the issue "Safe
in contact" was pushed for 788 ms).  The residual itself is the detector.

The model's error in r is slow (it follows the pose and the speed along the path), a contact is fast (r rises to the
contact's torque within the observer's 1/K_O).  So the detector watches r against its own slow baseline,

    r_b(k+1) = r_b(k) + min(1, w_b dt) (r(k) - r_b(k)),     d = r - r_b,

w_b = ``safety.collision.baseline`` [1/s] (a low pass of time constant 1/w_b), and fires where |d_j| passes joint
j's threshold (``safety.collision.threshold`` [N m or N]).  The thresholds' defaults were chosen by measurement
(docs/safety.md): above what no shipped config reached on its plants.  What it does then is the reaction:
``stop`` (the run ends, status ``stopped``, the message naming the joint and the residual; on a robot the damping
stop follows) or ``none`` (the event recorded, nothing done: the measurement of a threshold).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..errors import ParameterError


@njit(cache=True)
def _departure(r, base, k, th, peak, out):  # pragma: no cover - compiled
    """One tick of the detector in place: d = r - r_b, r_b += k d, the peak; the joint that passed its threshold
    the most (NaN passes), its d in out[0], or -1."""
    fired, worst = -1, 0.0
    for j in range(r.size):
        d = r[j] - base[j]
        base[j] += k * d
        a = abs(d)
        if a > peak[j]:
            peak[j] = a
        if not a <= th[j]:
            ratio = a / th[j] if a == a else np.inf
            if fired < 0 or ratio > worst:
                fired, worst, out[0] = j, ratio, d
    return fired


#: safety.collision.reaction's values
REACTIONS = ("stop", "none")
#: the baseline's bandwidth [1/s]: the model's error drifts slower than this, a contact's torque rises faster
BASELINE = 2.0


@dataclass
class CollisionGuard:
    """Thresholds per joint [N m or N] on the residual's departure from its baseline, the baseline's bandwidth
    [1/s] and the reaction; :meth:`check` once a tick with the observer's residual."""

    threshold: tuple[float, ...]
    baseline: float = BASELINE
    reaction: str = "stop"
    events: list[dict] = field(default_factory=list)  #: every firing: {t, joint, residual, threshold, reaction}
    peak: np.ndarray | None = None  #: the largest |d_j| of the run so far, per joint

    def __post_init__(self) -> None:
        th = np.asarray(self.threshold, dtype=float)
        if th.ndim != 1 or not np.all(np.isfinite(th) & (th > 0)):
            raise ParameterError(f"safety.collision.threshold: expected thresholds > 0 [N m or N], got "
                                 f"{self.threshold!r}")  # fmt: skip
        if not (isinstance(self.baseline, (int, float)) and math.isfinite(self.baseline) and self.baseline > 0):
            raise ParameterError(f"safety.collision.baseline: expected a bandwidth > 0 [1/s], got {self.baseline!r}")
        if self.reaction not in REACTIONS:
            raise ParameterError(f"safety.collision.reaction: expected one of {', '.join(REACTIONS)}, got "
                                 f"{self.reaction!r}")  # fmt: skip
        self._th = th
        self._base: np.ndarray | None = None
        self._d = np.zeros(1)  # the departure of the joint that fired
        self._k: tuple[float, float] = (math.nan, 0.0)  # (dt, min(1, w_b dt)) of the last tick

    def reset(self) -> None:
        self._base, self.peak, self.events = None, np.zeros(self._th.size), []
        z = np.zeros(self._th.size)  # compiled here, not in a robot's first tick
        _departure(z, z.copy(), 0.0, self._th, z.copy(), np.zeros(1))

    def check(self, t: float, r: np.ndarray, dt: float, joints: list[str]) -> str | None:
        """The stop's message where the residual ``r`` left its baseline past a joint's threshold at this tick
        (recorded in :attr:`events`; None for the reaction ``none``), else None."""
        if self._base is None:
            self._base = np.array(r, dtype=float)
            if self.peak is None or self.peak.size != self._base.size:
                self.peak = np.zeros(self._base.size)
        if self._k[0] != dt:
            self._k = (dt, min(1.0, self.baseline * dt))
        j = _departure(np.asarray(r, dtype=float), self._base, self._k[1], self._th, self.peak, self._d)
        if j < 0:
            return None
        d = np.zeros(self._th.size)
        d[j] = self._d[0]
        event = {"t": float(t), "joint": joints[j], "residual": float(d[j]), "threshold": float(self._th[j]),
                 "reaction": self.reaction}  # fmt: skip
        if self.reaction == "none":
            if not self.events or self.events[-1]["joint"] != joints[j] or t - self.events[-1]["t"] > 0.1:
                self.events.append(event)
            return None
        self.events.append(event)
        return (f"a collision at {joints[j]}: the external torque estimate left its baseline by {d[j]:.4g} N m, "
                f"past safety.collision.threshold {self._th[j]:g}, at t = {t:.6g} s: stopped")  # fmt: skip

    def report(self) -> dict:
        """summary.json's ``safety``: the thresholds, the run's peak departure per joint, the events."""
        return {"collision": {"threshold": [float(x) for x in self._th], "baseline": self.baseline,
                              "reaction": self.reaction,
                              "peak": [float(x) for x in (self.peak if self.peak is not None else [])],
                              "events": list(self.events)}}  # fmt: skip


__all__ = ["BASELINE", "REACTIONS", "CollisionGuard"]
