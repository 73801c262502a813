"""Baseline tracking controllers, with the GID controller's API: computed torque and PD + gravity.

Both track the same :class:`Reference` and are used exactly as :class:`GIDController`
(``reset``/``step`` in a sampled loop, ``__call__`` in the continuous RK4 of
:func:`gid_pin.sim.continuous`), so a comparison runs one config with one key changed
(``controller.type``).  Their default gains match the servo-constraint's bandwidth:
omega = the magnitude of the slowest root of s^2 + a1 s + a2 (10), K_p = omega^2, K_d = 2 omega.

- Computed torque: F = RNEA(q, u, qdd_r - K_d (u - qd_r) - K_p e_q), so that on the exact
  model each joint's error obeys e'' + K_d e' + K_p e = 0.
- PD + gravity: F = G(q) - K_p' e_q - K_d' (u - qd_r), with K_p' = K_p diag M(q0) and
  K_d' = K_d diag M(q0) (joint stiffness [N m/rad] from the bandwidth and each joint's own
  inertia at the initial configuration).  It is not exact: it tracks a moving reference with
  an error of order |qdd_r| / K_p.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .. import arguments
from ..dynamics.model import RobotModel
from ..errors import GIDError, ParameterError
from ..reference.trajectories import Reference
from .control_step import ControlStep
from .guards import servo_bandwidth
from .watchdog import Watchdog

#: controller.type: the controllers a config can select
CONTROLLER_TYPES = ("gid", "computed_torque", "pd_gravity")


#: omega [1/s], the magnitude of the slowest root of s^2 + a1 s + a2 (the servo-constraint (10))
bandwidth = servo_bandwidth


def _gain(value, n: int, what: str) -> np.ndarray:
    arr = (
        np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
        if np.ndim(value) == 0
        else np.asarray(value, dtype=float)
    )
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ParameterError(f"{what}: expected a number >= 0 or {n} of them, got {value!r}")
    return arr


class _Baseline:
    """The stateful part shared by the baselines: reset, step, last, the watchdog."""

    name = "baseline"

    def __init__(self, robot: RobotModel, reference: Reference, kp, kd, watchdog: Watchdog | None):
        if reference.n != robot.nv:
            raise ParameterError(f"reference has {reference.n} joints, the model {robot.nv}")
        self.robot, self.reference = robot, reference
        self.kp, self.kd = _gain(kp, robot.nv, "kp"), _gain(kd, robot.nv, "kd")
        self.watchdog = watchdog
        self._effort = robot.effort_limits()
        self._nan = np.full(robot.nv, np.nan)
        self._nan_nn = np.full((robot.nv, robot.nv), np.nan)
        self._started = False
        self._u_r = np.zeros(robot.nv)
        self.last: ControlStep | None = None

    @property
    def reference_velocity(self) -> np.ndarray:
        """u_r of the last step: q_r_dot (a baseline has no reference velocity state of its own)."""
        return self._u_r.copy()

    def initial_reference_velocity(self, t0: float = 0.0) -> np.ndarray:
        """u_r(t0) = q_r_dot(t0); a baseline's u_r is q_r_dot at every time."""
        return self.reference(t0).qd.copy()

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        arguments.number("t0", t0, unit="[s]")
        self.robot.check_vector(q0, self.robot.nq, "q0", finite=True)
        self.robot.check_vector(u0, self.robot.nv, "u0", finite=True)
        self._started, self.last = True, None
        self._u_r = self.initial_reference_velocity(t0)

    def step(self, t: float, q: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One control tick: the forces F [N or N m] at (t, q, u) (dt is the tick period [s], unused)."""
        if not self._started:
            raise ParameterError("call reset(t0, q0, u0) before step()")
        arguments.tick(t, dt)
        q = self.robot.check_vector(q, self.robot.nq, "q", finite=True)
        u = self.robot.check_vector(u, self.robot.nv, "u", finite=True)
        out = self(t, q, u, None)
        if not np.isfinite(out.F).all():
            raise GIDError(f"{self.name} gave non-finite forces at t = {t:.6g} s; the loop has diverged")
        if self.watchdog is not None:
            self.watchdog.check(t, out.F, out.e_q, self._effort, lambda: self.robot.joint_names,
                               self.watchdog.bound(self._effort))
        self.last, self._u_r = out, out.qd_r
        return out.F

    def elapse(self, h: float) -> None:
        """A late tick (:meth:`GIDController.elapse`): a baseline integrates nothing."""
        arguments.number("h", h, unit="[s]")

    def _step(self, t, q, u, F, acc, ref, e_q) -> ControlStep:
        e_qd = u - ref.qd
        return ControlStep(
            tau=acc, F=F, u_r=ref.qd, u_r_dot=ref.qdd, e_q=e_q, e_u=e_qd, phi=float(e_q @ e_q),
            phi_dot=float(2.0 * e_q @ e_qd), A=2.0 * e_q, A_s=self._nan, B=float("nan"), X=self._nan_nn,
            damped=False, q_r=ref.q, qd_r=ref.qd,
        )  # fmt: skip


class ComputedTorqueController(_Baseline):
    """F = RNEA(q, u, qdd_r - K_d (u - qd_r) - K_p e_q): computed torque on the controller's model."""

    name = "computed torque"

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, u_r_state=None) -> ControlStep:
        ref = self.reference(t)
        e_q = self.robot.difference(self.robot.configuration(ref.q), q)
        acc = ref.qdd - self.kd * (u - ref.qd) - self.kp * e_q
        F = pin.rnea(self.robot.model, self.robot.data, q, u, acc).copy()
        return self._step(t, q, u, F, acc, ref, e_q)


class PDGravityController(_Baseline):
    """F = G(q) - K_p e_q - K_d (u - qd_r) with joint-space gains [N m/rad, N m s/rad]."""

    name = "PD + gravity"

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, u_r_state=None) -> ControlStep:
        ref = self.reference(t)
        e_q = self.robot.difference(self.robot.configuration(ref.q), q)
        F = self.robot.gravity(q) - self.kp * e_q - self.kd * (u - ref.qd)
        return self._step(t, q, u, F, self._nan, ref, e_q)


def default_gains(kind: str, robot: RobotModel, a1: float, a2: float, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K_p, K_d) matched to the servo-constraint's bandwidth; PD + G scales them by diag M(q0)."""
    w = bandwidth(a1, a2)
    kp, kd = np.full(robot.nv, w * w), np.full(robot.nv, 2.0 * w)
    if kind == "pd_gravity":
        m = np.diag(robot.mass_matrix(q0))
        kp, kd = kp * m, kd * m
    return kp, kd


__all__ = ["CONTROLLER_TYPES", "ComputedTorqueController", "PDGravityController", "bandwidth", "default_gains"]
