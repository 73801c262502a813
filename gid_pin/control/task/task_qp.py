"""``task_qp``: TSID's formulation of task-space inverse dynamics, one QP per tick on proxsuite (the optional ``qp``
extra: ``pip install -e '.[qp]'``).

PyPI's ``tsid`` 1.10 aborts with ``pin`` 4.1 ("malloc(): invalid size" at its RobotWrapper), so the
same formulation is written here on ProxQP (Pinocchio's group's solver, which TSID itself uses).
Variables z = (u_dot, tau), 2 nv of them:

    min  w_x |J u_dot + J_dot u - a_x|^2 + w_q |u_dot - a_q|^2 + eps |tau|^2
    s.t. M u_dot - tau = -(C u + G)                                   (the dynamics, an equality)
         -effort <= tau <= effort                                     (torque bounds)
         u_dot bounded so that q + u h + u_dot h^2 / 2 stays within the URDF's limits and
         u + u_dot h within its velocity limits, h = ``horizon``        (TSID's joint bounds)

with the task's desired acceleration a_x = x_r_ddot - K_d e_x_dot - K_p e_x and the posture's
a_q = K_n (q_n - q) - 2 sqrt(K_n) u, weighted costs as TSID's tasks are.  The command is tau.
Cost per tick: the dense QP of 2 nv variables, nv equalities and 2 nv bounds (timed in
benchmarks/bench_step.py's task rows).
"""

from __future__ import annotations

import numpy as np

from ... import arguments
from ...errors import ParameterError
from ..watchdog import DEFAULT_WATCHDOG
from .peers import _TaskPeer


def proxqp():
    """proxsuite's dense ProxQP module, or a ParameterError that says how to install it."""
    try:
        from proxsuite import proxqp as module
    except ImportError:
        raise ParameterError("task_qp needs proxsuite: pip install -e '.[qp]'") from None
    return module


class TaskQPController(_TaskPeer):
    """TSID's task-space inverse dynamics as one ProxQP per tick: a position task and a posture task as weighted costs,
    the dynamics as an equality, torque, joint-limit and velocity bounds."""

    name = what = "task_qp"

    def __init__(self, robot, frame, reference, stiffness: float, damping: float, nominal=None,
                 null_stiffness: float = 10.0, task_weight: float = 1.0, posture_weight: float = 1e-3,
                 torque_weight: float = 1e-8, horizon: float = 0.05, watchdog=DEFAULT_WATCHDOG):  # fmt: skip
        super().__init__(robot, frame, reference, stiffness, damping, nominal, null_stiffness, watchdog)
        self._qp = proxqp()
        self.w_x = arguments.number("task_weight", task_weight, positive=True)
        self.w_q = arguments.number("posture_weight", posture_weight, nonneg=True)
        self.eps = arguments.number("torque_weight", torque_weight, positive=True)
        self.horizon = arguments.number("horizon", horizon, positive=True, unit="[s]")
        n = robot.nv
        self._lo, self._hi = robot.position_bounds()
        self._vmax = robot.velocity_limits()
        self._effort = robot.effort_limits()
        self._C = np.eye(2 * n)
        self.iterations = 0  #: ProxQP's iterations at the last tick

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, _state=None):
        robot, n = self.robot, self.robot.nv
        q, u, M, nle, fs, ref, J_sharp, posture = self._terms(t, q, u)
        e_x, e_xd = fs.x - ref.x, fs.x_dot - ref.xd
        a_x = ref.xdd - self.D * e_xd - self.K * e_x
        J = fs.J
        H = np.zeros((2 * n, 2 * n))
        H[:n, :n] = 2.0 * (self.w_x * J.T @ J + self.w_q * np.eye(n))
        H[n:, n:] = 2.0 * self.eps * np.eye(n)
        g = np.zeros(2 * n)
        g[:n] = -2.0 * (self.w_x * J.T @ (a_x - fs.drift) + self.w_q * posture)
        A = np.hstack([M, -np.eye(n)])
        b = -nle
        x = robot.coordinates(q)
        h = self.horizon
        big = 1e6
        a_lo = np.full(n, -big)
        a_hi = np.full(n, big)
        lim = np.isfinite(self._lo) & np.isfinite(self._hi)
        a_lo[lim] = np.maximum(a_lo[lim], 2.0 * (self._lo[lim] - x[lim] - u[lim] * h) / (h * h))
        a_hi[lim] = np.minimum(a_hi[lim], 2.0 * (self._hi[lim] - x[lim] - u[lim] * h) / (h * h))
        vel = np.isfinite(self._vmax)
        a_lo[vel] = np.maximum(a_lo[vel], (-self._vmax[vel] - u[vel]) / h)
        a_hi[vel] = np.minimum(a_hi[vel], (self._vmax[vel] - u[vel]) / h)
        a_hi = np.maximum(a_hi, a_lo)  # an infeasible bound (a joint already past its limit) becomes a point
        effort = np.where(np.isfinite(self._effort), self._effort, big)
        lower = np.concatenate([a_lo, -effort])
        upper = np.concatenate([a_hi, effort])
        res = self._qp.dense.solve(H, g, A, b, self._C, lower, upper)
        self.iterations = int(res.info.iter)
        z = np.asarray(res.x, dtype=float)
        tau = z[n:]
        return self._step(tau, z[:n], fs, ref, J_sharp)


__all__ = ["TaskQPController", "proxqp"]
