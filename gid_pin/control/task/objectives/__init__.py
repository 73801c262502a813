"""Secondary objectives of the task-space law, one file each (see :mod:`.base` for the protocol)."""

from .base import Objective, ObjectiveContext
from .damping import Damping
from .gravity_torque import GravityTorque
from .limits import JointLimits
from .manipulability import Manipulability
from .posture import Posture

#: the objectives a config can name (task.objectives)
OBJECTIVES = {"posture": Posture, "joint_limits": JointLimits, "manipulability": Manipulability,
              "gravity_torque": GravityTorque, "damping": Damping}  # fmt: skip

__all__ = ["Damping", "GravityTorque", "JointLimits", "Manipulability", "OBJECTIVES", "Objective", "ObjectiveContext",
           "Posture"]  # fmt: skip
