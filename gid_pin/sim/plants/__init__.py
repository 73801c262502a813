"""Plants for a sampled loop: the simulated robot that a controller's held torque drives.

A plant integrates (3)-(4), M(q) u_dot + C(q, u) u + G(q) = F + F_friction, with its own
step ``plant_dt``, over one control period during which F is held (zero-order hold).

- :class:`PinocchioPlant`: ABA of Pinocchio, RK4 with step ``plant_dt``.
- :class:`MuJoCoPlant`: MuJoCo (the optional extra ``gid_pin[mujoco]``) built from the same
  URDF, visuals and collisions stripped, contacts and joint limits off, RK4 with step
  ``plant_dt``.  At load it checks M(q) and C(q, u) u + G(q) against Pinocchio.

Both take the same :class:`PlantSpec` of perturbations: masses and inertias scaled, a point
payload at a named link, and joint friction (viscous and Coulomb) on top of the URDF's own
``<dynamics damping friction>``.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from ...dynamics.model import RobotModel
from .mujoco import MuJoCoPlant, mujoco_urdf
from .pinocchio import PinocchioPlant
from .spec import (
    COM_SHIFT_DIRECTION,
    ENGINES,
    HARDWARE,
    MODEL_FILES,
    MUJOCO_FRICTION,
    MUJOCO_TOLERANCE,
    PAYLOAD_INERTIA,
    PLANTS,
    REALTIME,
    Payload,
    PlantDiverged,
    PlantError,
    PlantSpec,
    Push,
    last_link,
    link_names,
    perturbed_model,
)


def plant_class(spec: PlantSpec):
    """The plant class of ``spec``: its engine's (:data:`PLANTS`), or a model file's (:data:`MODEL_FILES`)."""
    entry = MODEL_FILES["mjcf"] if spec.mjcf is not None else PLANTS[spec.engine]
    module, _, name = entry.partition(":")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)


def make_plant(robot: RobotModel, urdf: str | Path, locked_joints: dict[str, float] | None, spec: PlantSpec):
    """The plant of ``spec`` for the controller's model ``robot`` (loaded from ``urdf``)."""
    return plant_class(spec).from_spec(robot, urdf, locked_joints, spec)


__all__ = ["COM_SHIFT_DIRECTION", "ENGINES", "HARDWARE", "MODEL_FILES", "MUJOCO_FRICTION", "MUJOCO_TOLERANCE",
           "PlantDiverged",
           "MuJoCoPlant", "PAYLOAD_INERTIA", "PLANTS", "Payload", "PinocchioPlant", "PlantError", "PlantSpec", "Push",
           "REALTIME", "last_link", "link_names", "make_plant", "mujoco_urdf", "perturbed_model",
           "plant_class"]  # fmt: skip
