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


def moving_links(robot: RobotModel) -> list[str]:
    """The URDF's links that a joint of the model moves (the frames a task may track), in model order."""
    return [f.name for f in robot.model.frames if f.type == pin.FrameType.BODY and f.parentJoint > 0]


def frame_id(robot: RobotModel, name: str, where: str = "task.frame") -> int:
    """The Pinocchio index of the link called ``name``: a link of the URDF that the joints move (not ``universe``,
    not the base or a link welded to it, not a joint's name)."""
    model = robot.model
    links = moving_links(robot)
    if not isinstance(name, str) or name not in links:
        why = ""
        if isinstance(name, str) and model.existFrame(name):
            f = model.frames[model.getFrameId(name)]
            why = ("; that is a joint's name, not a link's" if f.type == pin.FrameType.JOINT else
                   "; no joint moves that one" if f.type == pin.FrameType.BODY or name == "universe" else
                   f"; that is a {f.type.name.lower()} frame, not a link")  # fmt: skip
        raise ParameterError.invalid(where, f"a link of {robot.source} ({', '.join(links)}: the links the joints "
                                     f"move{why})", name)  # fmt: skip
    return model.getFrameId(name, pin.FrameType.BODY)


def check_moves_in_3d(robot: RobotModel, fid: int, q: np.ndarray, where: str = "task.frame") -> None:
    """The joints move the frame's origin in every direction at q (its linear Jacobian has rank 3), or a
    :class:`ParameterError` says the rank."""
    rank = linear_rank(robot, fid, q)
    if rank < 3:
        raise ParameterError.invalid(where, "a link whose origin the joints move in 3-D at the start (the linear "
                                     f"Jacobian of rank 3; here rank {rank}: a task of 3 coordinates needs 3 joints "
                                     "that move it)", robot.model.frames[fid].name)  # fmt: skip


def linear_rank(robot: RobotModel, fid: int, q: np.ndarray) -> int:
    """The rank of the frame's linear Jacobian at q: in how many directions the joints move its origin there."""
    J = frame_state(robot, fid, q, np.zeros(robot.nv)).J
    return int(np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, float(np.abs(J).max()))))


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


__all__ = ["check_moves_in_3d", "moving_links", "FrameState", "PoseState", "frame_id", "frame_pose_state",
           "frame_position", "frame_state", "linear_rank"]  # fmt: skip
