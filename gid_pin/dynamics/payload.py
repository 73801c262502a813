"""A payload or tool the arm carries, in the controller's model (``robot.payload``).

A body of mass m, centre of mass c and rotational inertia I_c (about c, in the axes of the link it is fixed to)
rigidly fixed to a link L: Pinocchio's spatial inertia of the body, expressed in the frame of L's parent joint,

    Y = X_L . (m, c, I_c),      X_L the placement of the link's frame in its joint's frame,

is added to that joint's inertia (the composite body), so M(q), C(q, u) and G(q) of the model, and everything
the laws compute from them, carry it.  On a Franka the same body is given to the robot (libfranka's
``set_load``, c in the flange frame) so that the gravity the robot adds, which the command excludes, holds it too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import ParameterError
from .model import RobotModel


@dataclass(frozen=True)
class BodyPayload:
    """m [kg] at com [m] in the frame of ``link``, with inertia [kg m^2] about its com (3 principal moments along
    the link's axes, or a 3 x 3 matrix)."""

    link: str
    mass: float
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def __post_init__(self) -> None:
        if isinstance(self.mass, bool) or not isinstance(self.mass, (int, float)) or not (
                math.isfinite(self.mass) and self.mass > 0):  # fmt: skip
            raise ParameterError.invalid("payload.mass", "a mass > 0 [kg]", self.mass)
        c = np.asarray(self.com, dtype=float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ParameterError.invalid("payload.com", "3 finite coordinates [m] in the link's frame", self.com)
        I = self.matrix()  # noqa: E741 - the inertia's symbol
        if not (np.all(np.isfinite(I)) and np.allclose(I, I.T) and np.linalg.eigvalsh(I)[0] >= -1e-12):
            raise ParameterError.invalid("payload.inertia", "a symmetric positive semi-definite inertia [kg m^2]",
                                         self.inertia)  # fmt: skip

    def matrix(self) -> np.ndarray:
        I = np.asarray(self.inertia, dtype=float)  # noqa: E741
        if I.shape == (3,):
            return np.diag(I)
        if I.shape != (3, 3):
            raise ParameterError.invalid("payload.inertia", "3 principal moments or a 3 x 3 matrix [kg m^2]",
                                         self.inertia)  # fmt: skip
        return I


def with_payload(robot: RobotModel, payload: BodyPayload) -> RobotModel:
    """A copy of ``robot`` whose link ``payload.link`` carries the payload (the module's Y added to its joint's
    inertia)."""
    model = robot.model.copy()
    if not model.existFrame(payload.link):
        raise ParameterError.invalid("payload.link", f"a link of {robot.source}", payload.link)
    frame = model.frames[model.getFrameId(payload.link)]
    if frame.parentJoint == 0:
        raise ParameterError.invalid("payload.link", "a link a joint moves (not the base)", payload.link)
    body = pin.Inertia(float(payload.mass), np.asarray(payload.com, dtype=float), payload.matrix())
    model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + frame.placement.act(body)
    out = RobotModel(model, robot.source, robot.package_dirs)
    out.model.gravity = robot.model.gravity
    out.identified = getattr(robot, "identified", None)
    out.payload = payload
    return out


__all__ = ["BodyPayload", "with_payload"]
