"""The watchdog of a controller's ``step()``: no arm is ever sent a runaway torque.

Before ``step()`` returns F, it checks |F_j| <= force_factor * effort_limit_j for every joint
with a finite effort limit, and |e_q| <= error_bound.  Either failing raises
:class:`WatchdogError` with the time, |e_q| and the joint, and nothing is returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import GIDError, ParameterError


class WatchdogError(GIDError):
    """A controller refused to return forces (above the force bound, or with |e_q| above the error bound)."""

    def __init__(self, message: str, t: float, e_q_norm: float, joint: str | None):
        self.t, self.e_q_norm, self.joint = t, e_q_norm, joint
        super().__init__(message)


@dataclass(frozen=True)
class Watchdog:
    """force_factor: multiple of the URDF effort limits that F may not exceed (inf: no check);
    error_bound: largest |e_q| accepted [rad or m, mixed] (inf: no check)."""

    force_factor: float = 10.0
    error_bound: float = 10.0

    def __post_init__(self) -> None:
        for name in ("force_factor", "error_bound"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not math.isnan(v) and v > 0):
                raise ParameterError(f"watchdog {name}: expected a number > 0 (or inf), got {v!r}")

    def bound(self, effort: np.ndarray) -> np.ndarray:
        """force_factor * effort, kept for the last ``effort`` array (a controller passes the same one each tick)."""
        cached = self.__dict__.get("_bound")
        if cached is None or cached[0] is not effort:
            cached = (effort, self.force_factor * effort)
            object.__setattr__(self, "_bound", cached)
        return cached[1]

    def check(self, t: float, F: np.ndarray, e_q: np.ndarray, effort: np.ndarray, joints,
              bound: np.ndarray | None = None) -> None:  # fmt: skip
        """Raise :class:`WatchdogError` when F or e_q is out of bounds (``joints``: names, or a callable giving them,
        read only when something is out of bounds; ``bound``: force_factor * effort, when the caller keeps it)."""
        e = math.sqrt(float(e_q @ e_q))
        if bound is None:
            bound = self.force_factor * effort
        if not (np.abs(F) <= bound).all():  # a NaN fails the comparison too
            joints = joints() if callable(joints) else joints
            j = int(np.argmax(np.where(np.isfinite(F), np.abs(F) / bound, np.inf)))
            raise WatchdogError(
                f"watchdog at t = {t:.6g} s: |F| = {abs(F[j]):.3g} at joint {joints[j]!r} exceeds "
                f"{self.force_factor:g} x its effort limit {effort[j]:g} (|e_q| = {e:.3g}); no force returned",
                t, e, joints[j],
            )  # fmt: skip
        if not e <= self.error_bound:
            joints = joints() if callable(joints) else joints
            j = int(np.argmax(np.abs(e_q)))
            raise WatchdogError(
                f"watchdog at t = {t:.6g} s: |e_q| = {e:.3g} exceeds its bound {self.error_bound:g} "
                f"(largest at joint {joints[j]!r}); no force returned",
                t, e, joints[j],
            )  # fmt: skip


#: the watchdog a controller gets by default: 10 x the effort limits, |e_q| <= 10
DEFAULT_WATCHDOG = Watchdog()

__all__ = ["DEFAULT_WATCHDOG", "Watchdog", "WatchdogError"]
