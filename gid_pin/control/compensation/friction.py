"""The joint friction the URDF declares, in the controller's model: f(u) = b u + c tanh(u / v_c).

URDF's ``<dynamics damping="b" friction="c"/>`` is viscous [N m s/rad] and Coulomb [N m] friction
at a joint.  The plants apply it (``gid_pin.sim.plants``), the rigid-body model (1) of every
controller leaves it out, so a declared damping alone leaves a tracking error of about
b |q_dot_r| / (M omega^2): 0.49 rad on pybullet's KUKA iiwa with damping 0.5 and the default gains.
With the friction in the model, (1) reads M u_dot + C u + G + f(u) = F, and each controller's
command gets f(u) added: exactly the inverse dynamics of that model for computed torque and for
GID under the feedforward guards (F = M (q_ddot_r + tau') + C + G + f), and a friction
feedforward for PD + gravity and the guards that keep w in the servo-constraint.

The Coulomb term is smoothed, c tanh(u / v_c), as the Pinocchio plant's is: a sign(u) would switch
at every zero crossing of a noisy velocity.
"""

from __future__ import annotations

import numpy as np

from ...dynamics.model import RobotModel


class ModelFriction:
    """f(u) = b u + c tanh(u / v_c), from the URDF's ``<dynamics>`` (b = damping, c = friction)."""

    def __init__(self, viscous: np.ndarray, coulomb: np.ndarray, coulomb_velocity: float = 1e-2):
        self.viscous = np.asarray(viscous, dtype=float)
        self.coulomb = np.asarray(coulomb, dtype=float)
        self.coulomb_velocity = float(coulomb_velocity)

    @classmethod
    def of(cls, robot: RobotModel, coulomb_velocity: float = 1e-2) -> ModelFriction | None:
        """The friction the URDF declares for ``robot``, or None where it declares none."""
        b = np.array(robot.model.damping, dtype=float)
        c = np.array(robot.model.friction, dtype=float)
        if not (b.any() or c.any()):
            return None
        return cls(b, c, coulomb_velocity)

    def __call__(self, u: np.ndarray) -> np.ndarray:
        """The friction torque the joints resist with at velocity u, which the command adds [N m or N]."""
        return self.viscous * u + self.coulomb * np.tanh(u / self.coulomb_velocity)


__all__ = ["ModelFriction"]
