"""A smaller holding torque: V = 1/2 |G(q)|^2, the gravity torque the arm spends at rest, a_obj = -k grad V.

grad V = (dG/dq)^T G, dG/dq from Pinocchio's ``computeGeneralizedGravityDerivatives``.  In the null
space this moves the self-motion toward postures that hold the task frame with less torque.  The
measure reported is |G(q)| [N m].
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .... import arguments
from .base import ObjectiveContext


class GravityTorque:
    name = "gravity_torque"

    def __init__(self, weight: float = 1e-3):
        self.weight = arguments.number("gravity_torque.weight", weight, positive=True)

    def value(self, ctx: ObjectiveContext) -> float:
        return float(np.linalg.norm(ctx.robot.gravity(ctx.q)))

    def gradient(self, ctx: ObjectiveContext) -> np.ndarray:
        r = ctx.robot
        G = r.gravity(ctx.q)
        dG = np.array(pin.computeGeneralizedGravityDerivatives(r.model, r.data, ctx.q))
        return dG.T @ G

    def acceleration(self, ctx: ObjectiveContext) -> np.ndarray:
        return -self.weight * self.gradient(ctx)


__all__ = ["GravityTorque"]
