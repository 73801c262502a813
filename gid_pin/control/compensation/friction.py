"""The joint friction the URDF declares, in the controller's model: f(u) = b u + c tanh(u / v_c).

URDF's ``<dynamics damping="b" friction="c"/>`` is viscous [N m s/rad] and Coulomb [N m] friction
at a joint.  The plants apply it (``gid_pin.sim.plants``), the rigid-body model (1) of every
controller leaves it out, so a declared damping alone leaves a tracking error of about
b |q_dot_r| / (M omega^2): 0.49 rad on pybullet's KUKA iiwa with damping 0.5 and the default gains.
With the friction in the model, (1) reads M u_dot + C u + G + f(u) = F, and each controller's
command gets f(u) added: exactly the inverse dynamics of that model for computed torque and for
GID under the feedforward guards (F = M (q_ddot_r + tau') + C + G + f), and a friction
feedforward for PD + gravity and the guards that keep w in the servo-constraint.

The Coulomb term is smoothed, c tanh(v / v_c), as the Pinocchio plant's is: a sign would switch at
every zero crossing of a noisy velocity.  Its velocity v is ``on``:

- ``reference`` (the default): v = q_r_dot, the friction the joint meets where it follows the
  reference, fed forward.  Where it lags (a light link, stuck at a reversal) the feedforward still
  pushes it in the reference's direction, the full c.
- ``measured``: v = u.  Where the joint sticks (|u| << v_c) the term is about 0: the law's own
  feedback has to break the friction, M (a2 e + a1 e_dot), which is below c on a light link for any
  error the tolerance allows (the Unitree z1's gripper, M = 3e-4 kg m^2 and c = 1 N m, needs
  e > c / (M a2) = 67 rad).  With it the default ended 0.056 rad off on the z1, with ``reference``
  4.9e-4 (docs/arms.md).

The viscous term is b u in both: fed forward as b q_r_dot, the rest b (u - q_r_dot) is a damping of
the error that the law's M a1 cannot outweigh on a light link (the z1: b = 1 N m s against M a1 =
4.5e-3), and the error decays at M a2 / b = 0.015 1/s.
"""

from __future__ import annotations

import numpy as np

from ...dynamics.model import RobotModel

#: where the Coulomb term takes its velocity: q_r_dot or u
COULOMB_ON = ("reference", "measured")


class ModelFriction:
    """f = b u + c tanh(v / v_c), v = q_r_dot (``on="reference"``) or u, from the URDF's ``<dynamics>`` (b =
    damping, c = friction)."""

    def __init__(self, viscous: np.ndarray, coulomb: np.ndarray, coulomb_velocity: float = 1e-2,
                 on: str = "reference"):  # fmt: skip
        if on not in COULOMB_ON:
            raise ValueError(f"ModelFriction: on is one of {', '.join(COULOMB_ON)}, got {on!r}")
        self.viscous = np.asarray(viscous, dtype=float)
        self.coulomb = np.asarray(coulomb, dtype=float)
        self.coulomb_velocity = float(coulomb_velocity)
        self.on = on

    @classmethod
    def of(cls, robot: RobotModel, coulomb_velocity: float = 1e-2, on: str = "reference") -> ModelFriction | None:
        """The friction the URDF declares for ``robot``, or None where it declares none."""
        b = np.array(robot.model.damping, dtype=float)
        c = np.array(robot.model.friction, dtype=float)
        if not (b.any() or c.any()):
            return None
        return cls(b, c, coulomb_velocity, on)

    def __call__(self, u: np.ndarray, qd_r: np.ndarray | None = None) -> np.ndarray:
        """The friction torque the command adds at velocity u and reference velocity qd_r [N m or N] (qd_r None: the
        Coulomb term at u whatever ``on`` says)."""
        v = qd_r if self.on == "reference" and qd_r is not None else u
        return self.viscous * u + self.coulomb * np.tanh(v / self.coulomb_velocity)


__all__ = ["COULOMB_ON", "ModelFriction"]
