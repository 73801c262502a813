"""Posture: V = 1/2 |x - q_n|^2 toward a nominal posture q_n (joint coordinates), a_obj = -k grad V.

With the self-motion damping D_N (``damping``), the null-space motion is that of a spring k and a
damper on q - q_n, restricted to the self-motion: V decreases along it wherever the task leaves the
posture free.  The measure reported is |x - q_n| [rad or m].
"""

from __future__ import annotations

import numpy as np

from .... import arguments
from ....errors import ParameterError
from .base import ObjectiveContext


class Posture:
    name = "posture"

    def __init__(self, nominal, weight: float = 10.0):
        self.nominal = arguments.vector("posture.nominal", nominal, None, "[rad or m]")
        self.weight = arguments.number("posture.weight", weight, positive=True, unit="[1/s^2]")

    def check(self, robot) -> None:
        """The nominal posture has one finite coordinate per joint of ``robot``."""
        if self.nominal.shape != (robot.nv,):
            names = ", ".join(robot.joint_names)
            raise ParameterError.invalid("posture.nominal", f"{robot.nv} joint coordinates ({names})",
                                         f"{self.nominal.size} values")  # fmt: skip

    def potential(self, x: np.ndarray) -> float:
        d = x - self.nominal
        return 0.5 * float(d @ d)

    def gradient(self, ctx: ObjectiveContext) -> np.ndarray:
        return ctx.x - self.nominal

    def value(self, ctx: ObjectiveContext) -> float:
        return float(np.linalg.norm(ctx.x - self.nominal))

    def acceleration(self, ctx: ObjectiveContext) -> np.ndarray:
        return -self.weight * self.gradient(ctx)


__all__ = ["Posture"]
