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

In a sampled loop (one tick dt, tau held) the integral is a sum over the ticks.  C^T u - G is not
formed itself: with M_dot = C + C^T it is M_dot u - n, n = C u + G the nonlinear effects (RNEA at
zero acceleration), and over a tick int M_dot u dt = (M_k - M_k-1) (u_k + u_k-1) / 2 to second
order.  So

    I_k = I_k-1 + (tau_k-1 - n_k-1 + r_k-1) dt + (M_k - M_k-1) (u_k + u_k-1) / 2,
    r_k = K_O (M_k u_k - p_0 - I_k),

two Pinocchio calls a tick (CRBA and ``nonLinearEffects``, half the cost of forming the Coriolis
matrix).  tau_k-1 is exact (held over the tick); the rest is forward Euler in r:
r_k = (1 - K_O dt) r_k-1 + K_O dt tau_d.  So the rate bounds the gain: K_O dt < 2 for a stable r,
K_O dt < 1 for an r that does not oscillate (``gid-sim design`` checks it).  The price: sensor
noise of sigma_u on u reaches r as about K_O M sigma_u per tick, which the optional low pass on r
(``observer_filter``, bandwidth K_f) cuts to K_f dt of that, for a lag of 1/K_f more.

Cost per tick: CRBA and ``nonLinearEffects`` and a few vector operations (in C++, with the URDF's
friction, in one call where the compiled core is in use: ``gid_pin._native.Observer``).
"""

from __future__ import annotations

import numpy as np

from ... import arguments
from ...dynamics.model import RobotModel
from ..control_step import ControlStep


class MomentumObserver:
    """r = K_O [M u - p(t0) - I], I the sum over the ticks of (tau - n + r) dt + (M_k - M_k-1) u_bar; the correction
    is -r, or -r_f, r through a first-order low pass of bandwidth ``filter_bandwidth`` [1/s]."""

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
        self._M_prev = self._u_prev = self._n = None
        self._pending: tuple[np.ndarray, float] | None = None  # (tau - n + r, dt) of the last tick

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        M0 = self.robot.mass_matrix(q0)
        self._p0 = M0 @ u0
        self._integral = np.zeros(self.robot.nv)
        self.r = np.zeros(self.robot.nv)
        self.r_f = np.zeros(self.robot.nv)
        self._M_prev, self._u_prev = M0, np.array(u0, dtype=float)
        self._pending = None

    def correction(self, t: float, terms, step: ControlStep, dt: float) -> np.ndarray:
        """-r_f at this tick: the last tick's (tau - n + r) dt and (M_k - M_k-1) u_bar join the integral, then r."""
        M, u = terms.M, terms.u
        h = dt  # the interval since the last tick: its dt (and a late tick's rest, elapse)
        if self._pending is not None:
            rate, h = self._pending
            self._integral = self._integral + rate * h + (M - self._M_prev) @ (0.5 * (u + self._u_prev))
        self.r = self.gain * (M @ u - self._p0 - self._integral)
        self._n = terms.nle  # C u + G at this tick, for the next integral step
        self._M_prev, self._u_prev = M, u
        self._dt = dt
        if self.filter is None:
            self.r_f = self.r
        else:
            self.r_f = self.r_f + min(1.0, self.filter * h) * (self.r - self.r_f)
        return -self.r_f

    def sent(self, tau: np.ndarray) -> None:
        """The rigid-body torque commanded this tick, held until the next one."""
        self._pending = (tau - self._n + self.r, self._dt)

    def current(self) -> np.ndarray:
        return -self.r_f

    def elapse(self, h: float) -> None:
        """A late tick: the torque of the last tick was held h [s] longer than its dt; the next tick's integral
        step takes it over dt + h (the momentum p(t) it compares against moved on that long)."""
        if self._pending is not None and h > 0.0:
            rate, dt = self._pending
            self._pending = (rate, dt + h)


__all__ = ["MomentumObserver"]
