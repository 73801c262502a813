"""The base parameters of the joint torque model: which combinations of the bodies' inertial parameters, the
armatures and the friction coefficients the torque depends on (Gautier and Khalil 1990; Gautier 1991, the numerical
method), found from the regressor at random states.

The torque is linear in the parameters,

    tau = W(q, u, a) theta,   W = [ Y(q, u, a) | diag(a) | diag(u) | diag(sgn u) ],
    theta = [ body 1's ten, ..., body n's ten | armature | viscous | Coulomb ]

with Y Pinocchio's ``computeJointTorqueRegressor`` (each body's m, m c, I at its joint frame, Pinocchio's order
m, mc_x, mc_y, mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz).  Some columns of W are zero at every state (a body's
moments about axes nothing turns it about) and some are combinations of others (the first joint's armature and its
body's moment about the same axis are one column), so only r combinations theta_b = theta[base] + beta
theta[dependent] can be identified from torques, whatever the data: W theta = W[:, base] theta_b at every state.

The base columns are chosen in a preferred order, each kept where it is independent of those kept before it
(a QR decomposition without pivoting of the column-scaled W stacked over random states; a column whose R_kk falls
below ``rtol`` of the largest is dependent): the armatures, the viscous and the Coulomb friction first (a
controller takes them, ``robot.identified``), the bodies' parameters after, body by body.  beta is the
least-squares fit of the dependent columns by the base columns, exact (to rounding) at every state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .model import RobotModel

#: each body's ten parameters, in Pinocchio's order (``Inertia.toDynamicParameters``), about its joint frame
BODY_PARAMETERS = ("m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")
#: a column of the scaled regressor counts as independent where its R_kk is above this fraction of the largest
RTOL = 1e-8
#: the random states the stacked regressor holds, by default
SAMPLES = 60


def rigid_body_model(robot: RobotModel) -> pin.Model:
    """The URDF's rigid-body model: ``robot``'s, with no armature, damping or friction (W's columns hold them)."""
    model = robot.model.copy()
    model.armature = np.zeros(robot.nv)
    model.damping = np.zeros(robot.nv)
    model.friction = np.zeros(robot.nv)
    return model


def parameter_names(robot: RobotModel) -> list[str]:
    """The names of theta's entries: ``m(link)`` ... ``I_zz(link)`` for each body, then ``armature(joint)``,
    ``viscous(joint)``, ``coulomb(joint)``."""
    model = robot.model
    links = [_child_link(robot, i) or model.names[i] for i in range(1, model.njoints)]
    names = [f"{p}({link})" for link in links for p in BODY_PARAMETERS]
    for kind in ("armature", "viscous", "coulomb"):
        names += [f"{kind}({j})" for j in robot.joint_names]
    return names


def _child_link(robot: RobotModel, joint: int) -> str | None:
    """The name of the first body frame a joint carries, if any."""
    for f in robot.model.frames:
        if f.type == pin.BODY and f.parentJoint == joint:
            return f.name
    return None


def urdf_parameters(robot: RobotModel) -> np.ndarray:
    """theta of the URDF: its bodies' parameters, the model's armature, no friction."""
    model = robot.model
    bodies = np.concatenate([model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)])
    n = robot.nv
    return np.concatenate([bodies, np.asarray(model.armature, dtype=float), np.zeros(2 * n)])


def regressor(robot: RobotModel, model: pin.Model, data: pin.Data, x: np.ndarray, u: np.ndarray,
              a: np.ndarray) -> np.ndarray:  # fmt: skip
    """W(q, u, a) (n x 13 n) at the coordinates x (size nv, as the logs hold them), velocity u and acceleration a."""
    n = robot.nv
    Y = np.asarray(pin.computeJointTorqueRegressor(model, data, robot.configuration(x), u, a)).reshape(n, -1)
    joint = np.zeros((n, 3 * n))
    idx = np.arange(n)
    joint[idx, idx], joint[idx, n + idx], joint[idx, 2 * n + idx] = a, u, np.sign(u)
    return np.hstack([Y, joint])


@dataclass
class BaseParameters:
    """The identifiable combinations of theta: theta_b = theta[base] + beta theta[dependent]."""

    names: list[str]  #: theta's entries (:func:`parameter_names`)
    base: np.ndarray  #: indices of theta kept, in the preferred order
    dependent: np.ndarray  #: the others
    beta: np.ndarray  #: len(base) x len(dependent): W[:, dependent] = W[:, base] beta

    @property
    def rank(self) -> int:
        return int(self.base.size)

    def reduce(self, theta: np.ndarray) -> np.ndarray:
        """theta_b of a full theta."""
        theta = np.asarray(theta, dtype=float)
        return theta[self.base] + self.beta @ theta[self.dependent]

    def expand(self, theta_b: np.ndarray, theta_dependent: np.ndarray) -> np.ndarray:
        """A full theta whose base parameters are theta_b and whose dependent entries are ``theta_dependent``
        (e.g. the URDF's): the same torque as theta_b at every state."""
        theta = np.empty(len(self.names))
        theta[self.dependent] = theta_dependent
        theta[self.base] = np.asarray(theta_b, dtype=float) - self.beta @ theta[self.dependent]
        return theta

    def expressions(self, tol: float = 1e-9) -> list[str]:
        """Each base parameter written out, e.g. ``I_zz(shoulder_link) + armature(shoulder_pan_joint)``."""
        out = []
        for i, k in enumerate(self.base):
            terms = [self.names[k]]
            for j, d in enumerate(self.dependent):
                c = self.beta[i, j]
                if abs(c) > tol:
                    terms.append(f"{'+' if c > 0 else '-'} {abs(c):.6g} {self.names[d]}" if abs(abs(c) - 1) > tol
                                 else f"{'+' if c > 0 else '-'} {self.names[d]}")  # fmt: skip
            out.append(" ".join(terms))
        return out


def preferred_order(n: int) -> np.ndarray:
    """theta's indices, the joints' armature, viscous and Coulomb first, then the bodies' parameters."""
    return np.concatenate([np.arange(10 * n, 13 * n), np.arange(10 * n)])


def base_parameters(robot: RobotModel, samples: int = SAMPLES, seed: int = 0, rtol: float = RTOL) -> BaseParameters:
    """The base parameters of the robot's torque model, from W stacked over ``samples`` random states: q uniform
    inside the joint limits (within +-pi where they are infinite), u and a standard normal."""
    rng = np.random.default_rng(seed)
    model = rigid_body_model(robot)
    data = model.createData()
    n = robot.nv
    lo, hi = robot.position_bounds()
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    W = np.vstack([regressor(robot, model, data, rng.uniform(lo, hi), rng.standard_normal(n), rng.standard_normal(n))
                   for _ in range(samples)])  # fmt: skip
    order = preferred_order(n)
    scale = np.linalg.norm(W, axis=0)
    nonzero = scale > rtol * scale.max()  # a column zero at every state, but for rounding, is a zero column
    scale = np.where(nonzero, scale, 1.0)
    Ws = np.where(nonzero, W, 0.0) / scale
    R = np.linalg.qr(Ws[:, order], mode="r")
    diag = np.abs(np.diag(R))
    keep = diag > rtol * diag.max()
    base, dependent = order[keep], np.sort(order[~keep])
    beta_s = np.linalg.lstsq(Ws[:, base], Ws[:, dependent], rcond=None)[0]  # in the scaled columns
    beta = beta_s * scale[dependent][None, :] / scale[base][:, None]
    beta[np.abs(beta_s) < 1e-9] = 0.0
    return BaseParameters(parameter_names(robot), base, dependent, beta)


__all__ = ["BODY_PARAMETERS", "BaseParameters", "base_parameters", "parameter_names", "preferred_order", "regressor",
           "rigid_body_model", "urdf_parameters"]
