"""The task-space controllers users pick instead, with the same ``reset``/``step``/``last`` as the task-space GID.

- :class:`OperationalSpaceController` (``operational_space``): Khatib's operational space control,
  F = J^T Lambda (x_r_ddot - K_d e_x_dot - K_p e_x - J_dot u) + C u + G + N^T F_0, with Lambda =
  (J M^-1 J^T)^-1, J_# = M^-1 J^T Lambda and N^T = I - J^T J_#^T the dynamically consistent
  nullspace, F_0 = M (K_n (q_n - q) - D_n u) a posture in it.  On the model the task error obeys
  e_x_ddot + K_d e_x_dot + K_p e_x = 0.
- :class:`CartesianImpedanceController` (``cartesian_impedance``): the law of franka_ros's
  ``cartesian_impedance_example_controller``, F = J^T (-K e_x - D J u) + N^T (K_n (q_n - q) - 2 sqrt(K_n) u)
  + C u + G (libfranka adds G itself; here it is in the law).  A spring and a damper on the frame:
  it regulates, it has no feedforward of x_r_ddot, so a moving reference is followed with a lag.
  (The example projects the posture with Jᵀ pseudo-inverse; here with the dynamically consistent N^T.)

The same bandwidth as the GID's: K_p = omega^2, K_d = 2 omega (critically damped), omega of
:func:`gid_pin.control.guards.servo_bandwidth` of the GID's a1, a2.
"""

from __future__ import annotations

import math

import numpy as np

from ... import arguments
from ...dynamics.frames import frame_state
from ...dynamics.model import RobotModel
from ...reference.task import TaskReference
from ..watchdog import DEFAULT_WATCHDOG, Watchdog
from . import law
from .controller import TaskController, TaskStep


class _TaskPeer(TaskController):
    """What the peers share beyond every task controller's: the gains, the nullspace posture, the terms of a tick."""

    name = what = "task peer"

    def __init__(self, robot: RobotModel, frame: str, reference: TaskReference, stiffness: float, damping: float,
                 nominal=None, null_stiffness: float = 10.0, watchdog: Watchdog | None = DEFAULT_WATCHDOG):  # fmt: skip
        super().__init__(robot, frame, reference, watchdog)
        self.K = arguments.number("stiffness", stiffness, positive=True)
        self.D = arguments.number("damping", damping, positive=True)
        self.K_n = arguments.number("null_stiffness", null_stiffness, nonneg=True)
        self.nominal = None if nominal is None else robot.check_vector(nominal, robot.nv, "nominal")

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        super().reset(t0, q0, u0)
        if self.nominal is None:  # the posture: the start
            self.nominal = self.robot.coordinates(np.asarray(q0, dtype=float))

    def _terms(self, t, q, u):
        robot = self.robot
        q = robot.check_vector(q, robot.nq, "q", finite=True)
        u = robot.check_vector(u, robot.nv, "u", finite=True)
        M = robot.mass_matrix(q)
        Minv = np.linalg.inv(M)
        nle = robot.coriolis(q, u) + robot.gravity(q)
        fs = frame_state(robot, self.fid, q, u)
        ref = self.reference(t)
        J_sharp = law.dynamically_consistent_inverse(fs.J, Minv)
        posture = self.K_n * (self.nominal - robot.coordinates(q)) - 2.0 * math.sqrt(self.K_n) * u
        return q, u, M, nle, fs, ref, J_sharp, posture

    def _step(self, F, tau, fs, ref, J_sharp) -> TaskStep:
        e_x, e_xd = fs.x - ref.x, fs.x_dot - ref.xd
        zero = np.zeros(self.robot.nv)
        return TaskStep(tau, F, fs.x, ref.x, ref.xd, e_x, e_xd, float(e_x @ e_x), float(2.0 * e_x @ e_xd), zero, zero,
                        0.0, zero, {}, J_sharp @ ref.xd)  # fmt: skip


class OperationalSpaceController(_TaskPeer):
    """Khatib's operational space control with a dynamically consistent nullspace posture."""

    name = what = "operational_space"

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, _state=None) -> TaskStep:
        q, u, M, nle, fs, ref, J_sharp, posture = self._terms(t, q, u)
        e_x, e_xd = fs.x - ref.x, fs.x_dot - ref.xd
        a_task = ref.xdd - self.D * e_xd - self.K * e_x - fs.drift
        Lam = np.linalg.inv(fs.J @ np.linalg.solve(M, fs.J.T) + law.DEFAULT_DAMPING * np.eye(3))
        N_T = np.eye(self.robot.nv) - fs.J.T @ J_sharp.T
        F = fs.J.T @ (Lam @ a_task) + nle + N_T @ (M @ posture)
        return self._step(F, np.linalg.solve(M, F - nle), fs, ref, J_sharp)


class CartesianImpedanceController(_TaskPeer):
    """franka_ros's Cartesian impedance example: a spring and damper on the frame, a nullspace posture spring."""

    name = what = "cartesian_impedance"

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, _state=None) -> TaskStep:
        q, u, M, nle, fs, ref, J_sharp, posture = self._terms(t, q, u)
        e_x = fs.x - ref.x
        N_T = np.eye(self.robot.nv) - fs.J.T @ J_sharp.T
        F = fs.J.T @ (-self.K * e_x - self.D * fs.x_dot) + N_T @ posture + nle
        return self._step(F, np.linalg.solve(M, F - nle), fs, ref, J_sharp)


__all__ = ["CartesianImpedanceController", "OperationalSpaceController"]
