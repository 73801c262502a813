"""What a plant is: its engine and step (:class:`PlantSpec`), and how it differs from the URDF (masses and inertias
scaled, a point payload, friction, centres of mass moved, a push); the perturbed Pinocchio model of a spec."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ...dynamics.model import RobotModel
from ...errors import GIDError, ParameterError
from ...limits import MIN_DT
from ..robot_guard import MAX_ERROR, MAX_STALL, RobotGuard

#: plant.engine -> the class that is that plant, as "module:Class" of this package (imported when a plant is made):
#: a new plant is one new file here and one line in this table; each class has ``from_spec(robot, urdf, locked, spec)``
PLANTS = {
    "pinocchio": "pinocchio:PinocchioPlant",
    "mujoco": "mujoco:MuJoCoPlant",
    "franka": "franka:FrankaPlant",
}
#: a plant from a model file of the engine mujoco (plant.mjcf), as PLANTS' entries
MODEL_FILES = {"mjcf": "mjcf:MJCFPlant"}
#: the engines that are a robot, not a simulation: their start and their clock are the robot's
HARDWARE = ("franka",)
#: plant.realtime of a robot (:mod:`gid_pin.sim.plants.realtime`): ``ignore`` (libfranka's kIgnore: franky-sim),
#: ``fifo`` (the loop's thread SCHED_FIFO, the memory locked, kIgnore), ``enforce`` (the same, and kEnforce: a real
#: arm's PREEMPT_RT kernel)
REALTIME = ("ignore", "fifo", "enforce")
ENGINES = tuple(PLANTS)
#: plant.mujoco_friction: the declared Coulomb friction, or MuJoCo's default soft frictionloss
MUJOCO_FRICTION = ("coulomb", "soft")


#: the relative agreement with Pinocchio that the MuJoCo plant must show at load
MUJOCO_TOLERANCE = 1e-8


class PlantError(GIDError):
    """A plant cannot be built as asked (a missing engine, a link that does not exist, a model that disagrees)."""


class PlantDiverged(GIDError):
    """A simulated plant's state ran away inside a step (MuJoCo reset it after a bad acceleration): the run ends
    ``diverged`` with this message."""


@dataclass(frozen=True)
class Payload:
    """A point mass [kg] at ``offset`` [m] in the frame of the URDF link ``link``, from the start or picked up at
    time ``at`` [s]."""

    link: str
    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    at: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise ParameterError(f"payload mass: expected a number > 0 [kg], got {self.mass!r}")
        if len(self.offset) != 3 or not all(math.isfinite(x) for x in self.offset):
            raise ParameterError(f"payload offset: expected 3 finite numbers [m], got {self.offset!r}")
        if self.at is not None and not (math.isfinite(self.at) and self.at >= 0):
            raise ParameterError(f"payload at: expected a time >= 0 [s], got {self.at!r}")


@dataclass(frozen=True)
class Push:
    """A force ``force`` [N] (world frame) on the URDF link ``link``, at the centre of mass of the body that carries
    it, from ``start`` for ``duration`` [s]: an external push."""

    link: str
    force: tuple[float, float, float]
    start: float
    duration: float

    def __post_init__(self) -> None:
        if len(self.force) != 3 or not all(math.isfinite(x) for x in self.force):
            raise ParameterError(f"push force: expected 3 finite numbers [N], got {self.force!r}")
        for name in ("start", "duration"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"push {name}: expected a time >= 0 [s], got {v!r}")

    def active(self, t: float) -> bool:
        """Is the push on at time t (over [start, start + duration))?"""
        return self.start <= t < self.start + self.duration


#: the direction, in each moving body's joint frame, along which ``com_shift`` moves its centre of mass
COM_SHIFT_DIRECTION = np.ones(3) / math.sqrt(3.0)


#: the tiny rotational inertia [kg m^2] a point payload carries, so every engine accepts it
PAYLOAD_INERTIA = 1e-9


@dataclass(frozen=True)
class PlantSpec:
    """What the plant is: its engine, its integration step, and its deviations from the URDF.

    Attributes:
        engine: ``pinocchio``, ``mujoco`` or ``franka`` (a robot: :mod:`gid_pin.sim.plants.franka`).
        plant_dt: the plant's integration step [s].
        mass_scale: every link's mass and rotational inertia times this (the plant's model error).
        payload: a point mass at a link, or None.
        viscous: viscous friction per joint [N m s/rad or N s/m], added to the URDF's damping.
        coulomb: Coulomb friction per joint [N m or N], added to the URDF's friction.  Pinocchio
            applies -c tanh(u / coulomb_velocity); MuJoCo its own frictionloss constraint.
        coulomb_velocity: the velocity [rad/s or m/s] of the tanh smoothing of the Pinocchio plant.
        joint_limits: MuJoCo only: keep the URDF's joint limits as MuJoCo limit constraints
            (off by default: the controller's model has none).
        mjcf: a MuJoCo model file to run as the plant (engine ``mujoco``; :mod:`gid_pin.sim.plants.mjcf`), instead
            of the URDF.
        host: a robot's address (``franka``: the arm's, or franky-sim's on loopback).
        realtime: ``franka``: ``ignore``, ``fifo`` (the loop's thread real-time scheduled, the memory locked) or
            ``enforce`` (the same, and libfranka's kEnforce); :mod:`gid_pin.sim.plants.realtime`.
        max_stall: a robot's stall rule: the longest gap between two of its states a run rides through [s]
            (:mod:`gid_pin.sim.robot_guard`).
        max_error: a robot's tracking-error bound, (joint [rad], task [m]) (:mod:`gid_pin.sim.robot_guard`).
        recover: ``franka``: libfranka's automatic error recovery before the control starts (a reflex of an
            earlier run cleared).
        max_acceleration: a robot's joint acceleration limits [rad/s^2 or m/s^2] (robot.limits.acceleration), or
            None (:mod:`gid_pin.sim.robot_guard`).
        com_shift: every moving body's centre of mass (with all that is welded to it, a payload
            included) moved by this distance [m] along :data:`COM_SHIFT_DIRECTION` of its joint frame,
            its rotational inertia about it kept.
        push: an external force on a link over a time window, or None.
        mujoco_friction: MuJoCo only: how stiff its frictionloss constraint is, ``coulomb`` (solreffriction
            (2 plant_dt, 1), solimpfriction 0.99: the declared Coulomb friction) or ``soft`` (MuJoCo's defaults,
            0.02 s, under which a light joint slides below its friction; :mod:`gid_pin.sim.plants.mujoco`).
        armature: rotor inertia per joint [kg m^2 or kg] added to the model's (``model.armature``) in the plant:
            what the controller's model lacks of the drives.
    """

    engine: str = "pinocchio"
    plant_dt: float = 1e-4
    mass_scale: float = 1.0
    payload: Payload | None = None
    viscous: tuple[float, ...] | None = None
    coulomb: tuple[float, ...] | None = None
    coulomb_velocity: float = 1e-2
    joint_limits: bool = False
    com_shift: float = 0.0
    push: Push | None = None
    armature: tuple[float, ...] | None = None
    mjcf: str | None = None
    host: str | None = None
    realtime: str = "ignore"
    mujoco_friction: str = "coulomb"
    max_stall: float = MAX_STALL
    max_error: tuple[float, float] = (MAX_ERROR["joint"], MAX_ERROR["task"])
    max_acceleration: tuple[float, ...] | None = None
    recover: bool = False

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise ParameterError(f"plant.engine: expected one of {', '.join(ENGINES)}, got {self.engine!r}")
        if not (isinstance(self.plant_dt, (int, float)) and math.isfinite(self.plant_dt) and self.plant_dt >= MIN_DT):
            raise ParameterError(f"plant_dt: expected a step >= {MIN_DT:g} [s] (limits.MIN_DT), got {self.plant_dt!r}")
        if not (math.isfinite(self.mass_scale) and self.mass_scale > 0):
            raise ParameterError(f"mass_scale: expected a number > 0, got {self.mass_scale!r}")
        for name in ("viscous", "coulomb"):
            v = getattr(self, name)
            if v is not None and not all(math.isfinite(x) and x >= 0 for x in v):
                raise ParameterError(f"{name} friction: expected numbers >= 0, got {v!r}")
        if self.armature is not None and not all(math.isfinite(x) and x >= 0 for x in self.armature):
            raise ParameterError(f"armature: expected numbers >= 0 [kg m^2 or kg], got {self.armature!r}")
        if not (math.isfinite(self.coulomb_velocity) and self.coulomb_velocity > 0):
            raise ParameterError(f"coulomb_velocity: expected a number > 0, got {self.coulomb_velocity!r}")
        if not (math.isfinite(self.com_shift) and self.com_shift >= 0):
            raise ParameterError(f"com_shift: expected a distance >= 0 [m], got {self.com_shift!r}")
        if self.joint_limits and self.engine != "mujoco":
            raise ParameterError("plant.joint_limits: only the mujoco engine enforces joint limits")
        if self.mjcf is not None and self.engine != "mujoco":
            raise ParameterError("plant.mjcf: a MuJoCo model file, for plant.engine mujoco")
        if self.mujoco_friction not in MUJOCO_FRICTION:
            raise ParameterError(f"plant.mujoco_friction: expected one of {', '.join(MUJOCO_FRICTION)}, got "
                                 f"{self.mujoco_friction!r}")  # fmt: skip
        if self.realtime not in REALTIME:
            raise ParameterError(f"plant.realtime: expected one of {', '.join(REALTIME)}, got {self.realtime!r}")
        if self.host is not None and not (isinstance(self.host, str) and self.host and self.host.isprintable()):
            raise ParameterError(f"plant.host: expected a host name or address, got {self.host!r}")
        self.guard()  # checks max_stall and max_error

    def guard(self) -> RobotGuard:
        """A robot's stall rule and error bound (:class:`gid_pin.sim.robot_guard.RobotGuard`)."""
        if not (isinstance(self.max_error, tuple) and len(self.max_error) == 2):
            raise ParameterError(f"plant.max_error: expected (joint [rad], task [m]), got {self.max_error!r}")
        return RobotGuard(self.max_stall, *self.max_error, max_acceleration=self.max_acceleration)


def joint_frictions(robot: RobotModel, spec: PlantSpec) -> tuple[np.ndarray, np.ndarray]:
    """(viscous, Coulomb) per joint: the URDF's <dynamics> (as Pinocchio parsed it) plus the spec's."""
    b = np.array(robot.model.damping, dtype=float).copy()
    c = np.array(robot.model.friction, dtype=float).copy()
    for arr, extra, name in ((b, spec.viscous, "viscous"), (c, spec.coulomb, "coulomb")):
        if extra is not None:
            if len(extra) != robot.nv:
                raise ParameterError(f"{name} friction: expected {robot.nv} values ({', '.join(robot.joint_names)})")
            arr += np.asarray(extra, dtype=float)
    return b, c


def perturbed_model(robot: RobotModel, spec: PlantSpec, with_payload: bool = True) -> RobotModel:
    """A copy of ``robot`` with the spec's masses scaled, centres of mass shifted and its payload attached
    (Pinocchio side; ``with_payload=False``: the model before a pick-up)."""
    model = robot.model.copy()
    if spec.mass_scale != 1.0:
        for i in range(1, model.njoints):
            Y = model.inertias[i]
            model.inertias[i] = pin.Inertia(Y.mass * spec.mass_scale, Y.lever, Y.inertia * spec.mass_scale)
    if spec.payload is not None and spec.payload.link not in link_names(robot):
        links = ", ".join(link_names(robot))
        raise PlantError(f"payload link {spec.payload.link!r} is not a link of {robot.source}; links: {links}")
    if spec.push is not None and spec.push.link not in link_names(robot):
        links = ", ".join(link_names(robot))
        raise PlantError(f"push link {spec.push.link!r} is not a link of {robot.source}; links: {links}")
    if spec.payload is not None and with_payload:
        p = spec.payload
        frame = model.frames[model.getFrameId(p.link)]
        # the point mass in the parent joint's frame: placement of the link times the offset
        lever = frame.placement.act(np.asarray(p.offset, dtype=float))
        model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + pin.Inertia(
            p.mass, lever, PAYLOAD_INERTIA * np.eye(3)
        )
    if spec.armature is not None:
        if len(spec.armature) != robot.nv:
            raise ParameterError(f"armature: expected {robot.nv} values ({', '.join(robot.joint_names)})")
        model.armature = np.asarray(model.armature, dtype=float) + np.asarray(spec.armature, dtype=float)
    if spec.com_shift:  # after the payload: a body's centre of mass with all that is welded to it, as MuJoCo fuses it
        for i in range(1, model.njoints):
            Y = model.inertias[i]
            model.inertias[i] = pin.Inertia(Y.mass, Y.lever + spec.com_shift * COM_SHIFT_DIRECTION, Y.inertia)
    suffix = []
    if spec.armature is not None and any(spec.armature):
        suffix.append(f"armature +{max(spec.armature):.3g} kg m^2 at most")
    if spec.mass_scale != 1.0:
        suffix.append(f"masses x{spec.mass_scale:g}")
    if spec.com_shift:
        suffix.append(f"centres of mass moved {spec.com_shift:g} m")
    if spec.payload is not None and with_payload:
        suffix.append(f"{spec.payload.mass:g} kg at {spec.payload.link}")
    source = robot.source + (f" ({', '.join(suffix)})" if suffix else "")
    out = RobotModel(model, source, robot.package_dirs)
    out.model.gravity = robot.model.gravity
    return out


def link_names(robot: RobotModel) -> list[str]:
    """The URDF links of the model (Pinocchio's body frames)."""
    return [f.name for f in robot.model.frames if f.type == pin.FrameType.BODY]


def last_link(robot: RobotModel) -> str:
    """The URDF link moved by the model's last joint (where a payload goes by default)."""
    model = robot.model
    last = model.njoints - 1
    bodies = [f for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == last]
    if not bodies:
        raise PlantError(f"{robot.source}: no link is moved by the last joint {model.names[last]!r}")
    return bodies[0].name


__all__ = ["COM_SHIFT_DIRECTION", "ENGINES", "HARDWARE", "MODEL_FILES", "MUJOCO_FRICTION", "MUJOCO_TOLERANCE",
           "PlantDiverged",
           "PAYLOAD_INERTIA", "PLANTS", "Payload", "PlantError", "PlantSpec", "Push", "REALTIME", "joint_frictions",
           "last_link", "link_names", "perturbed_model"]  # fmt: skip
