"""The generalized-momentum disturbance observer (De Luca and Mattone): r tracks the torque the model misses.

Write the plant with the controller's model and everything it misses in one torque tau_d (a mass
error, a payload, friction, a push):

    M(q) u_dot + C(q, u) u + G(q) = tau + tau_d,          tau the commanded joint torque.

The generalized momentum p = M(q) u obeys, with M_dot = C + C^T (Pinocchio's Coriolis matrix),

    p_dot = M u_dot + M_dot u = tau + C^T(q, u) u - G(q) + tau_d,

which holds no acceleration.  The observer's residual

    r(t) = K_O [ p(t) - p(t0) - int_t0^t (tau + C^T u - G + r) ds ]

then obeys r_dot = K_O (p_dot - tau - C^T u + G - r) = K_O (tau_d - r): each component of r is
tau_d through a first-order low pass of bandwidth K_O [1/s], decoupled, whatever the arm's
motion.  The command F = F_controller - r cancels tau_d up to that filter's lag.

What it guarantees.  On the model, with tau_d bounded and |tau_d_dot| <= D, |tau_d - r| is
ultimately bounded by D / K_O (the error of a first-order filter that follows a ramp), and it
converges to 0 for a constant tau_d; the tracking error then follows from the controller's own
error dynamics with that residual torque, about (D / K_O) / (M omega^2).  Where tau_d depends on
the acceleration (a mass error: tau_d = (M - M_true) u_dot + ...), r and u_dot form a loop of
gain (M_true - M) / M_true per unit, stable for any plant heavier than half the model.

In a sampled loop (one tick dt, tau held), the integral is the sum over the ticks of (tau + C^T u
- G + r) dt, forward Euler: r_k = (1 - K_O dt) r_k-1 + K_O dt tau_d.  So the rate bounds the gain:
K_O dt < 2 for a stable r, K_O dt < 1 for an r that does not oscillate (``gid-sim design`` checks
it).  The price: sensor noise of sigma_u on u reaches r as about K_O M sigma_u per tick.

Cost per tick: CRBA, ``computeCoriolisMatrix`` and gravity (three Pinocchio calls) and a few
vector operations.
"""

from __future__ import annotations

import numpy as np

from ... import arguments
from ...dynamics.model import RobotModel
from ..control_step import ControlStep


class MomentumObserver:
    """r = K_O [p - p(t0) - sum (tau + C^T u - G + r) dt], p = M(q) u; the correction is -r."""

    name = "observer"

    def __init__(self, robot: RobotModel, gain: float, filter_bandwidth: float | None = None):
        self.robot = robot
        self.gain = arguments.number("observer_gain", gain, positive=True, unit="[1/s]")
        self.filter = None if filter_bandwidth is None else arguments.number("observer_filter", filter_bandwidth,
                                                                              positive=True, unit="[1/s]")
        self.r = np.zeros(robot.nv)  #: the residual, the estimate of tau_d [N m or N]
        self.r_f = np.zeros(robot.nv)  #: r through the output low pass (what is applied)
        self._p0 = np.zeros(robot.nv)
        self._integral = np.zeros(robot.nv)
        self._beta = np.zeros(robot.nv)
        self._pending: tuple[np.ndarray, float] | None = None  # (tau + beta + r, dt) of the last tick

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        self._p0 = self.robot.mass_matrix(q0) @ u0
        self._integral = np.zeros(self.robot.nv)
        self.r = np.zeros(self.robot.nv)
        self.r_f = np.zeros(self.robot.nv)
        self._pending = None

    def correction(self, t: float, terms, step: ControlStep, dt: float) -> np.ndarray:
        """-r at this tick: the last tick's (tau + C^T u - G + r) dt joins the integral, then r from p = M u."""
        if self._pending is not None:
            rate, h = self._pending
            self._integral += rate * h
        self.r = self.gain * (terms.M @ terms.u - self._p0 - self._integral)
        self._beta = terms.C.T @ terms.u - terms.G  # C^T u - G at this tick, for the next integral step
        self._dt = dt
        if self.filter is None:
            self.r_f = self.r
        else:
            self.r_f = self.r_f + min(1.0, self.filter * dt) * (self.r - self.r_f)
        return -self.r_f

    def sent(self, tau: np.ndarray) -> None:
        """The rigid-body torque commanded this tick, held until the next one."""
        self._pending = (tau + self._beta + self.r, self._dt)

    def current(self) -> np.ndarray:
        return -self.r_f


__all__ = ["MomentumObserver"]
