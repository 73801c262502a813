"""gid_pin: the asymptotic generalized inverse dynamics (GID) tracking controller on any URDF arm, on Pinocchio."""

__version__ = "0.1.0"

from .config.config import Config, from_mapping, load_config  # noqa: E402
from .config.defaults import default_initial, default_reference  # noqa: E402
from .control.baselines import ComputedTorqueController, PDGravityController  # noqa: E402
from .control.compensation import (  # noqa: E402
    Compensated,
    IntegralAction,
    ModelFriction,
    MomentumObserver,
    ReversalCoulomb,
)
from .control.controller import READINGS, ControlStep, GIDController, GIDParameters  # noqa: E402
from .control.guards import GUARDS  # noqa: E402
from .control.task.controller import TaskParameters, TaskSpaceGIDController  # noqa: E402
from .control.watchdog import Watchdog, WatchdogError  # noqa: E402
from .dynamics.model import RobotModel, load_urdf  # noqa: E402
from .dynamics.robots import RobotEntry, UnknownRobot, find_robot, robot_names  # noqa: E402
from .errors import (  # noqa: E402
    ConfigError,
    ConfigWarning,
    GIDError,
    JointNotFound,
    ParameterError,
    URDFError,
    URDFWarning,  # noqa: E402
)
from .reference.task import Circle, Hold, TaskReference, Waypoints  # noqa: E402
from .reference.trajectories import ExpressionReference, PaperRPReference, Quintic, Reference, Sinusoid  # noqa: E402
from .shipped import config_names, examples_dir  # noqa: E402
from .sim.continuous import simulate  # noqa: E402
from .sim.imperfections import LoopOptions  # noqa: E402
from .sim.loop import simulate_sampled  # noqa: E402
from .sim.options import SimulationOptions  # noqa: E402
from .sim.plants import MuJoCoPlant, Payload, PinocchioPlant, PlantSpec, Push  # noqa: E402
from .sim.result import SimulationResult  # noqa: E402
from .sim.run import Run  # noqa: E402

__all__ = [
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
