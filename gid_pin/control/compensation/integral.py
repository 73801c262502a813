"""Integral action on the error dynamics, with anti-windup: the steady torque the model misses, integrated away.

Every controller of the family makes the error obey a second-order law on its model: computed torque
e'' + K_d e' + K_p e = 0, GID under the feedforward guard e'' = tau' with tau' from the servo-
constraint (10).  A constant unmodelled torque tau_d leaves a constant error, about
M^-1 tau_d / omega^2.  Integral action adds

    F_I = -M(q) K_I z,     z = int e_q dt,

an acceleration -K_I z on the error dynamics, e'' + K_d e' + K_p e + K_I z = M^-1 tau_d: at rest
z settles where M K_I z = tau_d and e -> 0.  Linearised, with K_p = omega^2 and K_d = 2 omega, the
characteristic polynomial s^3 + 2 omega s^2 + omega^2 s + K_I is Hurwitz for 0 < K_I < 2 omega^3
(Routh); the default K_I = omega^3 / 4 keeps a margin.

Anti-windup: while a joint's total command is at or beyond its effort limit, its z stops
integrating (conditional integration), so a saturated joint does not store error that it would
release as an overshoot.  What it guarantees: zero steady error for a constant tau_d, and an error
that follows a slowly varying tau_d with a lag (it does not estimate tau_d itself, unlike the
observer).  Cost per tick: CRBA and a matrix-vector product.
"""

from __future__ import annotations

import numpy as np

from ... import arguments
from ...dynamics.model import RobotModel
from ..control_step import ControlStep


class IntegralAction:
    """F_I = -M(q) K_I z with z = int e_q dt, frozen per joint while that joint's command is saturated."""

    name = "integral"

    def __init__(self, robot: RobotModel, gain: float):
        self.robot = robot
        self.gain = arguments.number("integral_gain", gain, positive=True, unit="[1/s^3]")
        self.z = np.zeros(robot.nv)  #: int e_q dt [rad s or m s]
        self._effort = robot.effort_limits()
        self._last = np.zeros(robot.nv)
        self._before = np.zeros(robot.nv)
        self._e_q = None  # e_q of the last tick, for elapse

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        self.z = np.zeros(self.robot.nv)
        self._last = np.zeros(self.robot.nv)
        self._before = np.zeros(self.robot.nv)
        self._e_q = None

    def correction(self, t: float, terms, step: ControlStep, dt: float) -> np.ndarray:
        self._before = self.z
        self._e_q = step.e_q
        self.z = self.z + step.e_q * dt
        self._last = -(terms.M @ (self.gain * self.z))
        return self._last

    def elapse(self, h: float) -> None:
        """A late tick: z goes on over h [s] at the last tick's e_q (the explicit Euler step of int e_q dt)."""
        if self._e_q is not None and h > 0.0:
            self.z = self.z + self._e_q * h

    def sent(self, tau: np.ndarray) -> None:
        """Anti-windup: a joint whose command is at its effort limit keeps its integral as it was before this tick."""
        saturated = np.abs(tau) >= self._effort
        if saturated.any():
            self.z = np.where(saturated, self._before, self.z)

    def current(self) -> np.ndarray:
        return self._last


__all__ = ["IntegralAction"]
