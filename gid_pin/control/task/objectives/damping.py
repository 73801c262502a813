"""Damping of the self-motion: a_obj = -d u, projected by N, which lowers the kinetic energy of the internal motion.

The task (phi, and J u through the task's damping) leaves the self-motion, u in the range of N = I -
J_# J, to the null-control.  Undamped, a potential's spring would make it oscillate forever, and a
disturbance would leave it drifting.  With a_N = N (-grad V - d u), the self-motion's energy
E = 1/2 u^T M u + V has, along the null space and on the model, dE/dt = -d u^T M N u (N is
M-orthogonal: M N = N^T M N, so u^T M N u = (N u)^T M (N u) >= 0): it decays, and the internal motion
stays bounded.  The controller always runs one (:class:`TaskSpaceGIDController`, ``d`` by default
2 sqrt(k) of the strongest potential, a critically damped spring).  The measure reported is the
kinetic energy 1/2 u^T M u [J].
"""

from __future__ import annotations

import numpy as np

from .... import arguments
from .base import ObjectiveContext


class Damping:
    name = "damping"

    def __init__(self, weight: float = 5.0):
        self.weight = arguments.number("damping.weight", weight, positive=True, unit="[1/s]")

    def value(self, ctx: ObjectiveContext) -> float:
        return 0.5 * float(ctx.u @ ctx.M @ ctx.u)

    def acceleration(self, ctx: ObjectiveContext) -> np.ndarray:
        return -self.weight * ctx.u


__all__ = ["Damping"]
