"""A run: a controller, a start, the options and the plant it runs against; ``simulate()`` runs it.

What a config builds (:meth:`gid_pin.config.config.Config.build`) for one robot, joint or task space
alike; the library builds one the same way from its parts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..control.control_step import Controller
from ..dynamics.model import RobotModel
from .collision_guard import CollisionGuard
from .continuous import simulate
from .imperfections import LoopOptions
from .loop import simulate_sampled
from .options import SimulationOptions
from .plants import PlantSpec, make_plant
from .result import SimulationResult


@dataclass
class Run:
    """What a config builds for one robot: the controller, the initial state, the options, the plant.

    ``plant`` is the plant's Pinocchio model (robot.plant_urdf, or the controller's model, with
    ``plant.mass_scale`` and ``plant.payload`` applied) for the continuous mode; the sampled
    mode builds its engine from ``plant_spec`` (see :meth:`simulate`).
    """

    controller: Controller  #: any controller of the family (joint or task space, compensated or not)
    q0: np.ndarray
    u0: np.ndarray
    options: SimulationOptions
    plant: RobotModel | None = None
    plant_spec: PlantSpec = field(default_factory=PlantSpec)
    loop: LoopOptions = field(default_factory=LoopOptions)
    locked_joints: dict[str, float] = field(default_factory=dict)
    plant_base: RobotModel | None = None  #: the unperturbed plant model (robot.plant_urdf), if not the controller's
    #: the collision detector on the observer's residual (safety.collision), or None
    safety: CollisionGuard | None = None

    def make_plant(self):
        """The sampled mode's plant: MuJoCo or Pinocchio, with the spec's perturbations."""
        base = self.plant_base if self.plant_base is not None else self.controller.robot
        return make_plant(base, base.source, self.locked_joints, self.plant_spec)  # MuJoCo reads base's URDF

    def model_summary(self) -> dict:
        """summary.json's ``model``: what the controller's model holds of each joint beyond the URDF's links (its
        ``armature`` [kg m^2 or kg], ``viscous`` [N m s/rad or N s/m] and ``coulomb`` [N m or N] friction:
        robot.armature, the URDF's <dynamics>, or robot.identified, whose file is ``identified``), and the rotor
        inertia the plant adds (``plant_armature``, plant.armature) where it adds any."""
        robot = self.controller.robot
        names = robot.joint_names
        model = robot.model
        out: dict = {
            "joints": {n: {"armature": float(model.armature[i]), "viscous": float(model.damping[i]),
                           "coulomb": float(model.friction[i])} for i, n in enumerate(names)},  # fmt: skip
            "identified": getattr(robot, "identified", None),
        }
        if self.plant_spec.armature is not None and any(self.plant_spec.armature):
            out["plant_armature"] = dict(zip(names, map(float, self.plant_spec.armature), strict=True))
        return out

    def simulate(self, progress=None) -> SimulationResult:
        """Run the closed loop in the run's mode: the sampled loop against :meth:`make_plant`, or the continuous one."""
        if self.options.mode == "sampled":
            return simulate_sampled(self.controller, self.make_plant(), self.q0, self.u0, self.options, self.loop,
                                    progress, safety=self.safety)  # fmt: skip
        return simulate(self.controller, self.q0, self.u0, self.options, plant=self.plant, progress=progress)


__all__ = ["Run"]
