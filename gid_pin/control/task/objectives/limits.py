"""Joint-limit avoidance: a barrier on the margin to every URDF limit, a_obj = -k grad V.

For each joint with limits lo < hi and each side, the margin is d = x - lo or hi - x, and

    V = sum over the sides with d < d0 of  1/2 (1/d - 1/d0)^2,

zero (with its gradient) at d >= d0, C^1 at d0, and infinite as d -> 0: dV/dd = -(1/d - 1/d0) / d^2.
A margin at or below ``floor`` is evaluated at the floor (the push is then the largest the barrier
gives).  The measure reported is the smallest margin over every limited joint [rad or m].
"""

from __future__ import annotations

import numpy as np

from .... import arguments
from ....errors import ParameterError
from .base import ObjectiveContext


class JointLimits:
    name = "joint_limits"

    def __init__(self, lower, upper, weight: float = 0.1, activation: float = 0.3, floor: float = 1e-3):
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.weight = arguments.number("joint_limits.weight", weight, positive=True)
        self.activation = arguments.number("joint_limits.activation", activation, positive=True, unit="[rad or m]")
        self.floor = arguments.number("joint_limits.floor", floor, positive=True, unit="[rad or m]")
        if self.lower.shape != self.upper.shape or self.lower.ndim != 1:
            raise ParameterError.invalid("joint_limits", "lower and upper of one size each",
                                         f"shapes {self.lower.shape} and {self.upper.shape}")  # fmt: skip
        if np.isnan(self.lower).any() or np.isnan(self.upper).any() or np.any(self.lower > self.upper):
            raise ParameterError.invalid("joint_limits", "lower <= upper, no NaN (inf: no limit)", "other values")
        self._limited = np.isfinite(self.lower) & np.isfinite(self.upper)

    def check(self, robot) -> None:
        """One pair of bounds per joint of ``robot``."""
        if self.lower.shape != (robot.nv,):
            raise ParameterError.invalid("joint_limits.lower", f"{robot.nv} bounds ({', '.join(robot.joint_names)})",
                                         f"{self.lower.size} values")  # fmt: skip

    def margins(self, x: np.ndarray) -> np.ndarray:
        """The margin of every limited joint to its nearer limit [rad or m] (inf where a joint has none)."""
        m = np.minimum(x - self.lower, self.upper - x)
        return np.where(self._limited, m, np.inf)

    def _sides(self, x: np.ndarray):
        d0 = self.activation
        for d, sign in ((x - self.lower, 1.0), (self.upper - x, -1.0)):
            active = self._limited & (d < d0)
            yield np.where(active, np.maximum(d, self.floor), d0), sign, active

    def potential(self, x: np.ndarray) -> float:
        d0 = self.activation
        total = 0.0
        for d, _, active in self._sides(x):
            total += float(np.sum(np.where(active, 0.5 * (1.0 / d - 1.0 / d0) ** 2, 0.0)))
        return total

    def gradient(self, ctx: ObjectiveContext) -> np.ndarray:
        d0 = self.activation
        g = np.zeros(ctx.x.size)
        for d, sign, active in self._sides(ctx.x):
            g += np.where(active, sign * (-(1.0 / d - 1.0 / d0) / (d * d)), 0.0)
        return g

    def value(self, ctx: ObjectiveContext) -> float:
        return float(np.min(self.margins(ctx.x)))

    def acceleration(self, ctx: ObjectiveContext) -> np.ndarray:
        return -self.weight * self.gradient(ctx)


__all__ = ["JointLimits"]
