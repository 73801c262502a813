"""gid_pin: the asymptotic generalized inverse dynamics (GID) tracking controller on any URDF arm, on Pinocchio.

The names of ``__all__`` are imported when first used (PEP 562), so that ``import gid_pin`` and the
``gid-sim`` command start without loading Pinocchio, numba and matplotlib before they need them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__version__ = "0.1.0"

#: each public name -> the module that defines it
_EXPORTS = {
    "Config": ".config.config",
    "controller": ".config.config",
    "SplineReference": ".reference.spline",
    "read_csv_reference": ".reference.spline",
    "Offset": ".reference.task",
    "ReferenceSample": ".reference.trajectories",
    "OrientationHold": ".reference.task",
    "from_mapping": ".config.config",
    "load_config": ".config.config",
    "default_initial": ".config.defaults",
    "default_reference": ".config.defaults",
    "ComputedTorqueController": ".control.baselines",
    "PDGravityController": ".control.baselines",
    "Compensated": ".control.compensation",
    "IntegralAction": ".control.compensation",
    "ModelFriction": ".control.compensation",
    "MomentumObserver": ".control.compensation",
    "ReversalCoulomb": ".control.compensation",
    "READINGS": ".control.controller",
    "ControlStep": ".control.controller",
    "GIDController": ".control.controller",
    "GIDParameters": ".control.controller",
    "GUARDS": ".control.guards",
    "TaskParameters": ".control.task.controller",
    "TaskSpaceGIDController": ".control.task.controller",
    "Watchdog": ".control.watchdog",
    "WatchdogError": ".control.watchdog",
    "RobotModel": ".dynamics.model",
    "load_urdf": ".dynamics.model",
    "RobotEntry": ".dynamics.robots",
    "UnknownRobot": ".dynamics.robots",
    "find_robot": ".dynamics.robots",
    "robot_names": ".dynamics.robots",
    "ConfigError": ".errors",
    "ConfigWarning": ".errors",
    "GIDError": ".errors",
    "JointNotFound": ".errors",
    "ParameterError": ".errors",
    "URDFError": ".errors",
    "URDFWarning": ".errors",
    "Circle": ".reference.task",
    "Hold": ".reference.task",
    "TaskReference": ".reference.task",
    "Waypoints": ".reference.task",
    "ExpressionReference": ".reference.trajectories",
    "PaperRPReference": ".reference.trajectories",
    "Quintic": ".reference.trajectories",
    "Reference": ".reference.trajectories",
    "Sinusoid": ".reference.trajectories",
    "config_names": ".shipped",
    "examples_dir": ".shipped",
    "simulate": ".sim.continuous",
    "LoopOptions": ".sim.imperfections",
    "simulate_sampled": ".sim.loop",
    "SimulationOptions": ".sim.options",
    "MuJoCoPlant": ".sim.plants",
    "FrankaPlant": ".sim.plants.franka",
    "Payload": ".sim.plants",
    "PinocchioPlant": ".sim.plants",
    "PlantSpec": ".sim.plants",
    "Push": ".sim.plants",
    "SimulationResult": ".sim.result",
    "Run": ".sim.run",
}


#: gid_pin's modules and packages reachable as attributes (``gp.shipped``), imported when first used
_SUBMODULES = ("arguments", "cli", "config", "control", "dynamics", "errors", "limits", "reference", "shipped",
               "signals", "sim", "studies", "viz")


def __getattr__(name: str):
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


if TYPE_CHECKING:  # for type checkers and documentation tools, which do not run __getattr__
    from .control.baselines import ComputedTorqueController, PDGravityController
    from .control.compensation import (
        Compensated,
        IntegralAction,
        ModelFriction,
        MomentumObserver,
        ReversalCoulomb,
    )
    from .control.controller import READINGS, ControlStep, GIDController, GIDParameters
    from .control.guards import GUARDS
    from .control.task.controller import TaskParameters, TaskSpaceGIDController
    from .control.watchdog import Watchdog, WatchdogError
    from .dynamics.model import RobotModel, load_urdf
    from .dynamics.robots import RobotEntry, UnknownRobot, find_robot, robot_names
    from .errors import (
        ConfigError,
        ConfigWarning,
        GIDError,
        JointNotFound,
        ParameterError,
        URDFError,
        URDFWarning,
    )
    from .reference.task import Circle, Hold, TaskReference, Waypoints
    from .reference.trajectories import ExpressionReference, PaperRPReference, Quintic, Reference, Sinusoid
    from .shipped import config_names, examples_dir
    from .sim.continuous import simulate
    from .sim.imperfections import LoopOptions
    from .sim.loop import simulate_sampled
    from .sim.options import SimulationOptions
    from .sim.plants import MuJoCoPlant, Payload, PinocchioPlant, PlantSpec, Push
    from .sim.plants.franka import FrankaPlant
    from .sim.result import SimulationResult
    from .sim.run import Run

__all__ = [
    "controller",
    "FrankaPlant",
    "Offset",
    "OrientationHold",
    "ReferenceSample",
    "SplineReference",
    "read_csv_reference",
    "Circle",
    "Compensated",
    "ComputedTorqueController",
    "ConfigWarning",
    "IntegralAction",
    "ModelFriction",
    "MomentumObserver",
    "Push",
    "Config",
    "ConfigError",
    "ControlStep",
    "ExpressionReference",
    "GIDController",
    "GUARDS",
    "GIDError",
    "GIDParameters",
    "Hold",
    "JointNotFound",
    "LoopOptions",
    "MuJoCoPlant",
    "PDGravityController",
    "PaperRPReference",
    "Payload",
    "PinocchioPlant",
    "PlantSpec",
    "Quintic",
    "READINGS",
    "Reference",
    "ReversalCoulomb",
    "RobotEntry",
    "RobotModel",
    "Run",
    "SimulationOptions",
    "SimulationResult",
    "Sinusoid",
    "TaskParameters",
    "TaskReference",
    "TaskSpaceGIDController",
    "URDFError",
    "URDFWarning",
    "ParameterError",
    "UnknownRobot",
    "Watchdog",
    "WatchdogError",
    "Waypoints",
    "default_initial",
    "default_reference",
    "config_names",
    "examples_dir",
    "find_robot",
    "from_mapping",
    "load_config",
    "load_urdf",
    "robot_names",
    "simulate",
    "simulate_sampled",
]
