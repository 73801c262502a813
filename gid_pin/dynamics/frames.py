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


class PoseState(NamedTuple):
    """One frame's pose kinematics at (q, u), in the world's axes."""

    R: np.ndarray  #: the frame's orientation (3 x 3)
    x: np.ndarray  #: the origin's position [m] (3)
    J: np.ndarray  #: the Jacobian, 6 x nv: linear rows 0-2 [m/rad or 1], angular rows 3-5 [1 or rad/m]
    drift: np.ndarray  #: J_dot u (6): the origin's classical acceleration and the angular acceleration at u_dot = 0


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


def frame_pose_state(robot: RobotModel, fid: int, q: np.ndarray, u: np.ndarray) -> PoseState:
    """R, x, the 6 x nv Jacobian and J_dot u (6) of the frame at (q, u), as :func:`frame_state` with the angular
    rows (the classical acceleration's angular part is the spatial one: omega x omega = 0)."""
    model, data = robot.model, robot.data
    pin.forwardKinematics(model, data, q, u, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    placement = data.oMf[fid]
    acc = pin.getFrameClassicalAcceleration(model, data, fid, _WORLD)
    pin.computeJointJacobians(model, data, q)
    J = np.array(pin.getFrameJacobian(model, data, fid, _WORLD))
    return PoseState(np.array(placement.rotation), np.array(placement.translation), J,
                     np.concatenate([acc.linear, acc.angular]))  # fmt: skip


__all__ = ["FrameState", "PoseState", "frame_id", "frame_pose_state", "frame_position", "frame_state"]
