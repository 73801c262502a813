"""Manipulability: raise w(q) = sqrt(det(J J^T)) (Yoshikawa) of the task frame's linear Jacobian, a_obj = +k grad w.

With A = J J^T, d det A = det A tr(A^-1 dA) and dA = dJ J^T + J dJ^T, so

    dw/dq_i = w tr(A^-1 J (dJ/dq_i)^T),

with dJ/dq_i the time variation of J along the unit velocity e_i (Pinocchio's
``computeJointJacobiansTimeVariation`` with v = e_i: dJ/dt = sum_i dJ/dq_i u_i).  Cost: one
time variation per joint.  The measure reported is w [m^3 for a position task of a revolute arm].
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .... import arguments
from .base import ObjectiveContext

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def manipulability(J: np.ndarray) -> float:
    """w = sqrt(det(J J^T))."""
    return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))


def jacobian_derivatives(robot, fid: int, q: np.ndarray) -> list[np.ndarray]:
    """dJ/dq_i for each joint i, J the frame's linear Jacobian in the world's axes (3 x nv each)."""
    model, data = robot.model, robot.data
    out = []
    for i in range(model.nv):
        e = np.zeros(model.nv)
        e[i] = 1.0
        pin.computeJointJacobiansTimeVariation(model, data, q, e)
        pin.updateFramePlacements(model, data)
        out.append(np.array(pin.getFrameJacobianTimeVariation(model, data, fid, _WORLD))[:3])
    return out


class Manipulability:
    name = "manipulability"

    def __init__(self, weight: float = 30.0):
        self.weight = arguments.number("manipulability.weight", weight, positive=True)

    def value(self, ctx: ObjectiveContext) -> float:
        return manipulability(ctx.J)

    def gradient(self, ctx: ObjectiveContext) -> np.ndarray:
        J = ctx.J
        A_inv = np.linalg.inv(J @ J.T)
        w = manipulability(J)
        dJ = jacobian_derivatives(ctx.robot, ctx.fid, ctx.q)
        return np.array([w * float(np.trace(A_inv @ J @ d.T)) for d in dJ])

    def acceleration(self, ctx: ObjectiveContext) -> np.ndarray:
        return self.weight * self.gradient(ctx)


__all__ = ["Manipulability", "jacobian_derivatives", "manipulability"]
