"""Online estimation of one body's inertial parameters (by default the last link's: an unknown payload), beside the
momentum observer.

Pinocchio's joint torque regressor writes the inverse dynamics as linear in the ten inertial
parameters of each body, tau = Y(q, u, u_dot) theta (``computeJointTorqueRegressor``: per body
m, m c, and the rotational inertia at the joint).  The momentum observer's residual
(:mod:`observer`) is, for a model theta0 and a plant theta*, a low pass H = K_O / (s + K_O) of
what the model misses: r = H[Y (theta0 - theta*)] + H[the rest] (friction, a push, ...).  The same
observer run on the regressor itself, with no torque,

    Phi_k = K_O [Y_M(q_k, u_k) - Y_M(q0, u0) - I_k],
    I_k = I_k-1 + (Phi_k-1 - Y_n(q_k-1, u_k-1)) dt + Y_M(q_k, u_bar) - Y_M(q_k-1, u_bar),

with Y_M(q, v) = Y(q, 0, v) - Y(q, 0, 0) the regressor of M(q) v and Y_n(q, u) = Y(q, u, 0) that
of C u + G, gives Phi delta = H[Y delta] for any constant delta, with no acceleration anywhere.  So
the residual splits into the part a change delta of the body's parameters explains and a rest,
r' = r - Phi delta, and delta follows the normalised gradient of |r'|^2:

    delta_dot = gamma Phi^T r' / (1 + |Phi|_F^2).

It converges to theta0 - theta* where the motion excites the body's parameters persistently (the
regressor's columns do not stay in a fixed subspace) and the rest does not correlate with them;
the gravity column of the mass is excited by any motion that turns the body, so the payload's mass
is found first.  The estimate theta* = theta0 - delta is kept physically consistent after every
step: mass >= 1e-6 kg, and the rotational inertia about the centre of mass symmetric positive
semi-definite with its principal moments satisfying the triangle inequality (projected on them).
By default (``adapted_parameters: mass``) the estimate is a point payload added to the body: its
mass and first moment (m_p, m_p c_p) follow the gradient of their four columns, the offset kept
within :data:`MAX_OFFSET`, and its rotational inertia m_p [c_p]x^T [c_p]x follows from them, which
is physical by construction; ``all`` fits the ten parameters, whose rotational part a slow
reference hardly excites (it drifts).

The command gets -Y(q, u, a) delta (a = M^-1 (F - C u - G): the acceleration the controller's
command asks of the model; the feedforward of the model as learnt, with no lag) and
-(r_f - Phi_f delta) (the observer's filtered residual, less what the estimate already explains).
The payload's mass is reported as theta*_m - theta0_m.  Cost per tick: four regressor
evaluations (about 7 us each for the Panda), a solve with M, and the observer, all in Python.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ... import arguments
from ...dynamics.model import RobotModel
from ..control_step import ControlStep
from .observer import MomentumObserver

#: the smallest mass [kg] the estimate keeps
MIN_MASS = 1e-6
#: the farthest a point payload is placed from the body's frame [m] (its first moment projected on it): a payload
#: is held near the flange, and an unbounded offset would turn a first-moment estimate into a huge inertia
MAX_OFFSET = 0.5


def consistent(theta: np.ndarray) -> np.ndarray:
    """The ten parameters projected on a physical rigid body: mass >= MIN_MASS, the inertia about the centre of
    mass positive semi-definite with principal moments satisfying the triangle inequality."""
    m = max(float(theta[0]), MIN_MASS)
    c = theta[1:4] / max(float(theta[0]), MIN_MASS) if theta[0] > MIN_MASS else np.zeros(3)
    Y = pin.Inertia.FromDynamicParameters(np.concatenate([[m], m * c, theta[4:]]))
    Ic = np.array(Y.inertia)
    w, V = np.linalg.eigh(0.5 * (Ic + Ic.T))
    w = np.maximum(w, 0.0)
    if w[2] > w[0] + w[1]:  # the largest moment at most the sum of the other two
        w[2] = w[0] + w[1]
    return pin.Inertia(m, c, V @ np.diag(w) @ V.T).toDynamicParameters()


class AdaptivePayload:
    """The momentum observer, and an estimate of one body's ten inertial parameters from its residual."""

    name = "adaptive"

    def __init__(self, robot: RobotModel, gain: float, filter_bandwidth: float | None, adaptation: float,
                 joint: int | None = None, estimate: str = "mass"):  # fmt: skip
        self.robot = robot
        #: ``mass``: a point mass added to the body, its mass and first moment (m_p, m_p c_p) estimated (4 of the
        #: 10 columns, which gravity excites in any motion that turns the body; its rotational inertia m_p |c_p|^2
        #: follows); ``all``: the body's ten parameters (the rotational inertia is poorly excited by a slow
        #: reference and drifts)
        self.estimate = arguments.choice("adapted_parameters", estimate, ("mass", "all"))
        self._mask = np.r_[np.ones(4), np.zeros(6)] if estimate == "mass" else np.ones(10)
        self._point = np.zeros(4)  #: (m_p, m_p c_p) of the point mass, in the ``mass`` estimate
        self.observer = MomentumObserver(robot, gain, filter_bandwidth)
        self.gamma = arguments.number("adaptation_gain", adaptation, positive=True, unit="[1/s]")
        self.joint = robot.model.njoints - 1 if joint is None else int(joint)  #: the body (its joint's index)
        self.theta0 = np.array(robot.model.inertias[self.joint].toDynamicParameters())
        self._cols = slice(10 * (self.joint - 1), 10 * self.joint)
        self.delta = np.zeros(10)  #: theta0 - theta*, as estimated
        self.reset(0.0, robot.neutral, np.zeros(robot.nv))

    # --- the body's columns of Pinocchio's regressor
    def _Y(self, q, v, a) -> np.ndarray:
        r = self.robot
        return np.array(pin.computeJointTorqueRegressor(r.model, r.data, q, v, a))[:, self._cols]

    def _Y_M(self, q, v) -> np.ndarray:  # M(q) v
        z = np.zeros(self.robot.nv)
        return self._Y(q, z, v) - self._Y(q, z, z)

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        self.observer.reset(t0, q0, u0)
        n = self.robot.nv
        self._P0 = self._Y_M(q0, u0)
        self._I = np.zeros((n, 10))
        self.Phi = np.zeros((n, 10))
        self.Phi_f = np.zeros((n, 10))
        self._prev: tuple | None = None  # (q, u, Y_n) of the last tick
        self.delta = np.zeros(10)
        self._point = np.zeros(4)
        self._last = np.zeros(n)
        self._late = 0.0  # how much longer than its dt the last tick lasted [s] (elapse)

    def _point_delta(self) -> np.ndarray:
        """delta = theta0 - theta* of a point mass m_p at c_p added to the body (physical whatever (m_p, c_p))."""
        m = float(self._point[0])
        if m <= 0.0:
            return np.zeros(10)
        return -np.array(pin.Inertia(m, self._point[1:] / m, np.zeros((3, 3))).toDynamicParameters())

    @property
    def parameters(self) -> np.ndarray:
        """The body's parameters as estimated, theta* = theta0 - delta (Pinocchio's order)."""
        return self.theta0 - self.delta

    @property
    def payload_mass(self) -> float:
        """What the body weighs beyond the model's [kg]."""
        return float(self.parameters[0] - self.theta0[0])

    def correction(self, t: float, terms, step: ControlStep, dt: float) -> np.ndarray:
        q, u = terms.q, terms.u
        obs = self.observer
        obs.correction(t, terms, step, dt)  # r and r_f of the nominal model
        h, self._late = dt + self._late, 0.0  # the interval since the last tick (a late tick's rest: elapse)
        K = obs.gain
        if self._prev is not None:
            q_prev, u_prev, Yn_prev = self._prev
            u_bar = 0.5 * (u + u_prev)
            self._I = self._I + (self.Phi - Yn_prev) * h + self._Y_M(q, u_bar) - self._Y_M(q_prev, u_bar)
        self.Phi = K * (self._Y_M(q, u) - self._P0 - self._I)
        if obs.filter is None:
            self.Phi_f = self.Phi
        else:
            self.Phi_f = self.Phi_f + min(1.0, obs.filter * h) * (self.Phi - self.Phi_f)
        self._prev = (q, u, self._Y(q, u, np.zeros(self.robot.nv)))
        rest = obs.r - self.Phi @ self.delta
        Phi = self.Phi * self._mask  # the columns estimated
        step_delta = self.gamma * dt * (Phi.T @ rest) / (1.0 + float(np.sum(Phi * Phi)))
        if self.estimate == "mass":  # theta* = theta0 + a point mass: delta = -(m_p, m_p c_p, m_p [c_p]x^T [c_p]x)
            self._point = self._point - step_delta[:4]
            self._point[0] = max(self._point[0], 0.0)
            moment = float(np.linalg.norm(self._point[1:]))
            if moment > MAX_OFFSET * self._point[0]:  # |c_p| <= MAX_OFFSET
                self._point[1:] *= MAX_OFFSET * self._point[0] / moment
            self.delta = self._point_delta()
        else:
            self.delta = self.theta0 - consistent(self.theta0 - (self.delta + step_delta))
        # the acceleration the controller's command asks of the model: a = M^-1 (F - C u - G), whatever its type
        a = np.linalg.solve(terms.M, np.asarray(step.F, dtype=float) - terms.nle)
        feedforward = self._Y(q, u, a) @ self.delta
        self._last = -feedforward - (obs.r_f - self.Phi_f @ self.delta)
        return self._last

    def sent(self, tau: np.ndarray) -> None:
        self.observer.sent(tau)

    def elapse(self, h: float) -> None:
        """A late tick: the observer's and the regressor's integrals take the held tick over dt + h [s]."""
        self.observer.elapse(h)
        if self._prev is not None and h > 0.0:
            self._late += h

    def current(self) -> np.ndarray:
        return self._last

    def report(self) -> dict:
        """What the run's summary records of the estimate."""
        return {"joint": self.robot.model.names[self.joint], "payload_mass_kg": self.payload_mass,
                "parameters": self.parameters.tolist(), "model_parameters": self.theta0.tolist()}  # fmt: skip


__all__ = ["AdaptivePayload", "consistent"]
