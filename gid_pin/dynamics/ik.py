"""Inverse kinematics of one frame's position: the start of a task-space run from its reference's start.

Damped least squares (Levenberg-Marquardt), in joint coordinates x with q = configuration(x):

    x_{k+1} = clip(x_k + J^T (J J^T + lambda^2 I)^-1 (x_t - p(x_k)) + (I - J^+ J) gamma (x_seed - x_k))

J the frame's linear Jacobian, clipped to the URDF's limits.  The second term pulls the free joints
(the self-motion) back toward the seed, so that of the many solutions of a redundant arm the one
near the seed is found.  Stops when |x_t - p(x)| <= tol; otherwise an error names the frame, the
target and how far it stayed (the target out of reach, or a limit in the way).
"""

from __future__ import annotations

import numpy as np

from ..errors import GIDError
from .frames import frame_position, frame_state
from .model import RobotModel


def inverse_kinematics(robot: RobotModel, fid: int, target: np.ndarray, seed: np.ndarray, damping: float = 1e-2,
                       tol: float = 1e-9, max_iter: int = 500, pull: float = 0.1) -> np.ndarray:  # fmt: skip
    """The configuration q (size nq) whose frame ``fid`` is at ``target`` [m], found from the joint coordinates
    ``seed`` (size nv); a GIDError if it stays farther than ``tol`` [m]."""
    target = np.asarray(target, dtype=float)
    lo, hi = robot.position_bounds()
    x = np.clip(np.asarray(seed, dtype=float), lo, hi)
    seed_x = x.copy()
    err = np.inf
    for _ in range(max_iter):
        q = robot.configuration(x)
        e = target - frame_position(robot, fid, q)
        err = float(np.linalg.norm(e))
        if err <= tol:
            return q
        J = frame_state(robot, fid, q, np.zeros(robot.nv)).J
        step = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(3), e)
        N = np.eye(robot.nv) - np.linalg.pinv(J) @ J
        x = np.clip(x + step + pull * N @ (seed_x - x), lo, hi)
    name = robot.model.frames[fid].name
    raise GIDError(f"inverse kinematics: frame {name!r} stays {err:.3g} m from {np.round(target, 6).tolist()} [m] "
                   f"after {max_iter} iterations (out of reach, or a joint limit in the way); give initial.q")


__all__ = ["inverse_kinematics"]
