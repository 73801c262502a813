"""Compensation: what the controller's model misses, estimated and cancelled, around any controller of the family.

A compensation wraps a controller (:class:`Compensated`) behind the same ``reset`` / ``step`` /
``__call__`` / ``last`` protocol, so ``gid``, ``computed_torque`` and ``pd_gravity`` get exactly the
same correction and a comparison stays fair.  What it adds to the controller's F:

- :class:`ModelFriction`: the URDF's declared ``<dynamics damping friction>``, which the plants
  apply and the rigid-body model (1) leaves out: F += b u + c tanh(u / v_c).
- :class:`MomentumObserver` (``observer``): the generalized-momentum disturbance observer; its
  residual r tracks the torque the model misses, and F -= r.
- :class:`IntegralAction` (``integral``): integral action on the error dynamics, with anti-windup.
- :class:`ReversalCoulomb` (``coulomb``, after ``observer``): Coulomb friction learnt from the jump of
  the observer's residual at each reversal of the reference velocity, and fed forward on it.
- :class:`AdaptivePayload` (``adaptive``): the observer, and beside it an online estimate of the last
  body's inertial parameters from the observer's residual (Pinocchio's joint torque regressor): an
  unknown payload is learnt, reported, and fed forward.

Each mechanism is one module with its derivation in the docstring; a new one is one file with
``reset``, ``correction`` and ``sent`` (:class:`Mechanism`) and a line in :data:`MECHANISMS`.
"""

from .adaptive import AdaptivePayload
from .base import Compensated, Mechanism, ModelTerms
from .coulomb import ReversalCoulomb
from .friction import ModelFriction
from .integral import IntegralAction
from .observer import MomentumObserver

#: controller.compensation: the mechanisms a config can select, by name (``none``: the controller alone)
MECHANISMS = {"observer": MomentumObserver, "coulomb": ReversalCoulomb, "integral": IntegralAction,
              "adaptive": AdaptivePayload}
COMPENSATIONS = ("none", *MECHANISMS)

__all__ = ["AdaptivePayload", "COMPENSATIONS", "Compensated", "IntegralAction", "MECHANISMS", "Mechanism",
           "ModelFriction", "ModelTerms", "MomentumObserver", "ReversalCoulomb"]  # fmt: skip
