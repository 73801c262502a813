"""gid_pin: the asymptotic generalized inverse dynamics (GID) tracking controller on any URDF arm, on Pinocchio."""

__version__ = "0.1.0"

from .config import Config, from_mapping, load_config  # noqa: E402
from .controller import READINGS, ControlStep, GIDController, GIDParameters  # noqa: E402
from .defaults import default_initial, default_reference  # noqa: E402
from .errors import ConfigError, GIDError, JointNotFound, URDFError  # noqa: E402
from .model import RobotModel, load_urdf  # noqa: E402
from .robots import RobotEntry, UnknownRobot, find_robot, robot_names  # noqa: E402
from .simulate import SimulationOptions, SimulationResult, simulate  # noqa: E402
from .trajectories import ExpressionReference, PaperRPReference, Quintic, Reference, Sinusoid  # noqa: E402

__all__ = [
    "Config",
    "ConfigError",
    "ControlStep",
    "ExpressionReference",
    "GIDController",
    "GIDError",
    "GIDParameters",
    "JointNotFound",
    "PaperRPReference",
    "Quintic",
    "READINGS",
    "Reference",
    "RobotEntry",
    "RobotModel",
    "SimulationOptions",
    "SimulationResult",
    "Sinusoid",
    "URDFError",
    "UnknownRobot",
    "default_initial",
    "default_reference",
    "find_robot",
    "from_mapping",
    "load_config",
    "load_urdf",
    "robot_names",
    "simulate",
]
