"""Kinematics of one frame of the URDF: its position x(q), Jacobian J(q) and the drift J_dot(q, u) u, through Pinocchio.

The task-space law (:mod:`gid_pin.control.task`) needs, for a frame of the model,

    x = x(q),    x_dot = J(q) u,    x_ddot = J(q) u_dot + J_dot(q, u) u,

with x the frame's origin in the world [m] and J its linear Jacobian in the world's axes
(Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian, rows 0-2).  J_dot u is the frame origin's
classical acceleration at zero joint acceleration (``getFrameClassicalAcceleration`` after
``forwardKinematics(q, u, 0)``): the spatial acceleration's linear part plus omega x v, which is
the second derivative of the origin's position, not the spatial (Plücker) one.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ..errors import ParameterError
from .model import RobotModel

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class FrameState(NamedTuple):
    """One frame's kinematics at (q, u)."""

    x: np.ndarray  #: the origin's position in the world [m] (3)
    x_dot: np.ndarray  #: J u [m/s] (3)
    J: np.ndarray  #: the linear Jacobian in the world's axes, 3 x nv [m/rad or 1]
    drift: np.ndarray  #: J_dot u, the origin's acceleration at u_dot = 0 [m/s^2] (3)


def frame_id(robot: RobotModel, name: str, where: str = "task.frame") -> int:
    """The Pinocchio index of the frame called ``name`` (a link or a joint of the URDF)."""
    model = robot.model
    if not isinstance(name, str) or not model.existFrame(name):
        names = sorted({f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT)})
        raise ParameterError.invalid(where, f"a link of {robot.source} ({', '.join(names)})", name)
    return model.getFrameId(name)


def frame_position(robot: RobotModel, fid: int, q: np.ndarray) -> np.ndarray:
    """x(q): the frame's origin in the world [m]."""
    pin.forwardKinematics(robot.model, robot.data, q)
    return np.array(pin.updateFramePlacement(robot.model, robot.data, fid).translation)


def frame_state(robot: RobotModel, fid: int, q: np.ndarray, u: np.ndarray) -> FrameState:
    """x, J u, J and J_dot u of the frame at (q, u): one forward kinematics at zero acceleration, one Jacobian."""
    model, data = robot.model, robot.data
    pin.forwardKinematics(model, data, q, u, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    x = np.array(data.oMf[fid].translation)
    drift = np.array(pin.getFrameClassicalAcceleration(model, data, fid, _WORLD).linear)
    pin.computeJointJacobians(model, data, q)
    J = np.array(pin.getFrameJacobian(model, data, fid, _WORLD))[:3]
    return FrameState(x, J @ u, J, drift)


__all__ = ["FrameState", "frame_id", "frame_position", "frame_state"]
