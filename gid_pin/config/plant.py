"""The ``plant:`` section (and simulation.plant_dt): what the sampled loop's plant is, and how it differs from the
controller's model (masses, a payload, friction, a push)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..dynamics.model import RobotModel
from ..sim.options import SimulationOptions
from ..sim.plants import (
    ENGINES,
    HARDWARE,
    MUJOCO_FRICTION,
    REALTIME,
    Payload,
    PlantSpec,
    Push,
    link_names,
    perturbed_model,
)
from ..sim.robot_guard import MAX_ERROR_CAP
from .base import ConfigData

KEYS = ("engine", "mass_scale", "payload", "viscous_friction", "coulomb_friction", "coulomb_velocity", "joint_limits",
        "com_shift", "push", "armature", "mjcf", "host", "realtime", "mujoco_friction", "max_stall",
        "max_error", "move_to_start", "recover")  # fmt: skip
#: the keys of a simulated plant only: a robot has the masses, the friction and the pushes it has
SIMULATION_ONLY = ("mass_scale", "payload", "viscous_friction", "coulomb_friction", "coulomb_velocity", "joint_limits",
                   "com_shift", "push", "armature", "mjcf", "mujoco_friction")  # fmt: skip
#: the keys of a robot only
ROBOT_ONLY = ("host", "realtime", "max_stall", "max_error", "move_to_start", "recover")
#: the keys of a payload mapping (plant.payload)
PAYLOAD_KEYS = ("link", "mass", "offset", "at")
#: the keys of a push mapping (plant.push)
PUSH_KEYS = ("link", "force", "start", "duration")


def _link_mapping(cfg: ConfigData, v: object, name: str, keys: tuple, required: tuple, what: str) -> None:
    """Check ``plant.<name>``: a mapping holding the ``required`` keys, no key outside ``keys``, and a ``link`` that
    is a name (payload and push)."""
    if not isinstance(v, Mapping) or not all(k in v for k in required):
        raise cfg.error(f"plant.{name}", what, v)
    for k in v:
        if k not in keys:
            raise cfg.error(f"plant.{name}.{k}", f"a key of a {name} ({', '.join(keys)})")
    if not isinstance(v["link"], str):
        raise cfg.error(f"plant.{name}.link", "a URDF link name", v["link"])


def plant_spec(cfg: ConfigData, robot: RobotModel | None) -> PlantSpec:
    """The ``plant`` section (and simulation.plant_dt) as a :class:`PlantSpec` (sizes checked with a robot)."""
    p = cfg.section("plant")
    kw: dict[str, Any] = {}
    if "engine" in p:
        if not isinstance(p["engine"], str) or p["engine"] not in ENGINES:
            raise cfg.error("plant.engine", f"one of {', '.join(ENGINES)}", p["engine"])
        kw["engine"] = p["engine"]
    robot_plant = kw.get("engine") in HARDWARE
    for k in p:
        if robot_plant and k in SIMULATION_ONLY:
            raise cfg.error(f"plant.{k}", f"a key of a simulated plant, not of plant.engine {kw['engine']} (the robot "
                            "has the masses, friction and pushes it has)")  # fmt: skip
        if not robot_plant and k in ROBOT_ONLY:
            raise cfg.error(f"plant.{k}", f"plant.engine: {', '.join(HARDWARE)} (a robot's key)")
    if "mjcf" in p:
        if kw.get("engine") != "mujoco":
            raise cfg.error("plant.mjcf", "plant.engine: mujoco (a MuJoCo model file is a MuJoCo plant)",
                            kw.get("engine", "pinocchio"))  # fmt: skip
        v = p["mjcf"]
        if not isinstance(v, str) or not v:
            raise cfg.error("plant.mjcf", "a path to a MuJoCo model file (relative to the config)", v)
        path = Path(v) if Path(v).is_absolute() else cfg.base_dir / v
        if not path.is_file():
            raise cfg.error("plant.mjcf", "an existing MuJoCo model file (relative to the config)", v)
        for k in p:
            if k in SIMULATION_ONLY and k != "mjcf":
                raise cfg.error(f"plant.{k}", "no URDF plant's key with plant.mjcf (the file says what its plant "
                                "is)")  # fmt: skip
        for k, section in (("plant_dt", "simulation"), ("plant_urdf", "robot")):
            if k in cfg.section(section):
                raise cfg.error(f"{section}.{k}", "no such key with plant.mjcf (the file has its own timestep and "
                                "model)")  # fmt: skip
        kw["mjcf"] = str(path)
    if robot_plant:
        for k in ("plant_dt",):
            if k in cfg.section("simulation"):
                raise cfg.error(f"simulation.{k}", f"no {k} with plant.engine {kw['engine']} (the robot's clock "
                                "decides)")  # fmt: skip
        for k in ("noise_q", "noise_u", "delay"):
            if k in cfg.section("loop"):
                raise cfg.error(f"loop.{k}", f"no simulated {k} with plant.engine {kw['engine']} (the robot's loop "
                                "has its own)")  # fmt: skip
        host = p.get("host")
        if not isinstance(host, str) or not host.strip() or not host.isprintable() or len(host) > 253:
            raise cfg.error("plant.host", f"the robot's address (plant.engine {kw['engine']}), e.g. 172.16.0.2, or "
                            "127.0.0.1 for franky-sim", host)  # fmt: skip
        kw["host"] = host.strip()
        if "realtime" in p:
            if p["realtime"] not in REALTIME:
                raise cfg.error("plant.realtime", f"one of {', '.join(REALTIME)} (the loop's real-time scheduling)",
                                p["realtime"])  # fmt: skip
            kw["realtime"] = p["realtime"]
        if "max_stall" in p:
            kw["max_stall"] = cfg.number(p["max_stall"], "plant.max_stall", positive=True, unit="[s]")
            if kw["max_stall"] > 1.0:
                raise cfg.error("plant.max_stall", "at most 1 s (the arm runs open loop that long)", p["max_stall"])
        if "max_error" in p:
            v = p["max_error"]
            if not isinstance(v, Mapping) or not v or any(k not in ("joint", "task") for k in v):
                raise cfg.error("plant.max_error", "a mapping of joint [rad] and/or task [m] bounds, e.g. {joint: 0.1, "
                                "task: 0.03}", v)  # fmt: skip
            bounds = dict(zip(("joint", "task"), PlantSpec().max_error, strict=True))
            for kind, unit in (("joint", "[rad]"), ("task", "[m]")):
                if kind in v:
                    b = cfg.number(v[kind], f"plant.max_error.{kind}", positive=True, unit=unit)
                    cap = MAX_ERROR_CAP[kind]
                    if b > cap:
                        raise cfg.error(f"plant.max_error.{kind}", f"a robot-sized bound, at most {cap:g} {unit}",
                                        v[kind])  # fmt: skip
                    bounds[kind] = b
            kw["max_error"] = (bounds["joint"], bounds["task"])
        move_to_start(cfg)
        if "recover" in p:
            if not isinstance(p["recover"], bool):
                raise cfg.error("plant.recover", "true or false (libfranka's automatic error recovery first)",
                                p["recover"])  # fmt: skip
            kw["recover"] = p["recover"]
        if robot is not None:
            from .robot import limits

            kw["max_acceleration"] = limits(cfg, robot).get("acceleration")
    plant_dt = cfg.section("simulation").get("plant_dt")
    if plant_dt is not None:
        kw["plant_dt"] = cfg.number(plant_dt, "simulation.plant_dt", positive=True, unit="[s]")
    if "mass_scale" in p:
        kw["mass_scale"] = cfg.number(p["mass_scale"], "plant.mass_scale", positive=True)
    if "coulomb_velocity" in p:
        kw["coulomb_velocity"] = cfg.number(p["coulomb_velocity"], "plant.coulomb_velocity", positive=True,
                                              unit="[rad/s or m/s]")  # fmt: skip
    kw["viscous"] = cfg.per_joint(p.get("viscous_friction"), "plant.viscous_friction", robot,
                                    "[N m s/rad or N s/m]")  # fmt: skip
    kw["coulomb"] = cfg.per_joint(p.get("coulomb_friction"), "plant.coulomb_friction", robot, "[N m or N]")
    kw["armature"] = cfg.per_joint(p.get("armature"), "plant.armature", robot, "[kg m^2 or kg]")
    if "joint_limits" in p:
        if not isinstance(p["joint_limits"], bool):
            raise cfg.error("plant.joint_limits", "true or false", p["joint_limits"])
        if p["joint_limits"] and kw.get("engine", "pinocchio") != "mujoco":
            raise cfg.error("plant.joint_limits", "plant.engine: mujoco (only MuJoCo enforces joint limits)",
                             p["joint_limits"])  # fmt: skip
        kw["joint_limits"] = p["joint_limits"]
    if "mujoco_friction" in p:
        v = p["mujoco_friction"]
        if v not in MUJOCO_FRICTION:
            raise cfg.error("plant.mujoco_friction", f"one of {', '.join(MUJOCO_FRICTION)} (how stiff MuJoCo's "
                            "frictionloss is)", v)  # fmt: skip
        if kw.get("engine", "pinocchio") != "mujoco":
            raise cfg.error("plant.mujoco_friction", "plant.engine: mujoco", kw.get("engine", "pinocchio"))
        kw["mujoco_friction"] = v
    pay = p.get("payload")
    if pay is not None:
        _link_mapping(cfg, pay, "payload", PAYLOAD_KEYS, ("link", "mass"),
                           "a mapping with link (a URDF link name), mass [kg] and optional offset [m] (3 numbers)")
        mass = cfg.number(pay["mass"], "plant.payload.mass", positive=True, unit="[kg]")
        offset = tuple(cfg.vector(pay.get("offset", [0, 0, 0]), "plant.payload.offset", 3, unit="[m]"))
        at = None if pay.get("at") is None else cfg.number(pay["at"], "plant.payload.at", nonneg=True,
                                                              unit="[s]")  # fmt: skip
        kw["payload"] = Payload(pay["link"], mass, offset, at)
    if "com_shift" in p:
        kw["com_shift"] = cfg.number(p["com_shift"], "plant.com_shift", nonneg=True, unit="[m]")
    push = p.get("push")
    if push is not None:
        _link_mapping(cfg, push, "push", PUSH_KEYS, PUSH_KEYS, "a mapping with link (a URDF link name), "
                           "force [N] (3 numbers, world frame), start and duration [s]")
        kw["push"] = Push(push["link"], tuple(cfg.vector(push["force"], "plant.push.force", 3, unit="[N]")),
                          cfg.number(push["start"], "plant.push.start", nonneg=True, unit="[s]"),
                          cfg.number(push["duration"], "plant.push.duration", nonneg=True, unit="[s]"))
    return PlantSpec(**kw)



def plant_parts(cfg: ConfigData, robot: RobotModel, plant: RobotModel | None) -> tuple[PlantSpec, RobotModel | None]:
    """The plant's spec (its links checked against the plant's model) and the continuous mode's plant model."""
    spec = plant_spec(cfg, robot)
    base = plant if plant is not None else robot
    for key, part in (("plant.payload.link", spec.payload), ("plant.push.link", spec.push)):
        if part is not None and part.link not in link_names(base):
            raise cfg.error(key, f"a link of {base.source} ({', '.join(link_names(base))})", part.link)
    perturbed = spec.mass_scale != 1.0 or spec.payload is not None or spec.com_shift or spec.armature is not None
    return spec, (perturbed_model(base, spec) if perturbed else plant)


#: how far [rad or m] the robot may be from initial.q when a run on it starts
START_TOLERANCE = 0.05


def on_robot(cfg: ConfigData, robot: RobotModel) -> bool:
    """Whether the config's plant is a robot (plant.engine franka)."""
    return plant_spec(cfg, robot).engine in HARDWARE


def robot_start(cfg: ConfigData, robot: RobotModel) -> tuple[np.ndarray, np.ndarray] | None:
    """Where a robot plant is now (its joint coordinates and velocities, read from it): the run starts there.  None
    for a simulated plant.  An initial.q more than :data:`START_TOLERANCE` from it is a one-line error (move the
    arm there first, or drop initial.q)."""
    spec = plant_spec(cfg, robot)
    if spec.engine not in HARDWARE:
        return None
    from ..sim.plants.franka import read_state

    if "u" in cfg.section("initial"):
        raise cfg.error("initial.u", f"no initial.u with plant.engine {spec.engine} (the run starts with the arm's own "
                        "velocity)")  # fmt: skip
    x, u = read_state(spec.host, spec.realtime)
    if x.shape != (robot.nv,):
        raise cfg.error("plant.host", f"a robot with the model's {robot.nv} joints; {spec.host} has {x.size}")
    init = cfg.section("initial")
    if "q" in init:
        want = np.array(cfg.vector(init["q"], "initial.q", robot.nv, robot, unit="[rad or m]"))
        j = int(np.argmax(np.abs(want - x)))
        if abs(want[j] - x[j]) > START_TOLERANCE:
            if move_to_start(cfg) is None:
                raise cfg.error("initial.q", f"the arm's pose within {START_TOLERANCE:g} rad (the run starts where the "
                                f"arm is: {robot.joint_names[j]} is at {x[j]:.4g}, initial.q says {want[j]:.4g}; set "
                                "plant.move_to_start: true, move the arm there first, or drop initial.q)")  # fmt: skip
    return x, u


#: the fraction of the arm's limits (the URDF's velocity, robot.limits' acceleration and jerk) the move to the start
#: takes by default (plant.move_to_start: true)
MOVE_SPEED_FRACTION = 0.2


def move_to_start(cfg: ConfigData) -> float | None:
    """plant.move_to_start: the speed fraction of the move to initial.q before the run (``true``:
    :data:`MOVE_SPEED_FRACTION`, or ``{speed_fraction: s}``), or None where it is off (the default)."""
    v = cfg.section("plant").get("move_to_start", False)
    if v is False:
        return None
    if v is True:
        return MOVE_SPEED_FRACTION
    if isinstance(v, Mapping) and set(v) == {"speed_fraction"}:
        s = cfg.number(v["speed_fraction"], "plant.move_to_start.speed_fraction", positive=True)
        if s > 1.0:
            raise cfg.error("plant.move_to_start.speed_fraction", "a fraction of the limits in (0, 1]", s)
        return s
    raise cfg.error("plant.move_to_start", "true, false or {speed_fraction: s} (a fraction of the arm's limits)", v)


def check_mode(cfg: ConfigData, opt: SimulationOptions, spec: PlantSpec) -> None:
    """What only the sampled loop has (another engine, the loop section, friction, a push, a pick-up) refused in the
    continuous mode."""
    if opt.mode != "continuous":
        return
    if spec.engine != "pinocchio":
        raise cfg.error("plant.engine", "pinocchio in the continuous mode (other engines need "
                        "simulation.mode: sampled)", spec.engine)  # fmt: skip
    if cfg.section("loop"):
        raise cfg.error("loop", "no loop section in the continuous mode (it needs simulation.mode: sampled)")
    for k in ("viscous_friction", "coulomb_friction"):
        if k in cfg.section("plant"):
            raise cfg.error(f"plant.{k}", "simulation.mode: sampled (friction is a plant of the sampled loop)")
    if "push" in cfg.section("plant"):
        raise cfg.error("plant.push", "simulation.mode: sampled (a push is a plant of the sampled loop)")
    if spec.payload is not None and spec.payload.at is not None:
        raise cfg.error("plant.payload.at", "simulation.mode: sampled (a pick-up is a plant of the sampled "
                        "loop)")  # fmt: skip


__all__ = ["KEYS", "MOVE_SPEED_FRACTION", "START_TOLERANCE", "move_to_start", "on_robot", "robot_start",
           "PAYLOAD_KEYS", "PUSH_KEYS", "ROBOT_ONLY", "SIMULATION_ONLY",
           "check_mode", "plant_parts", "plant_spec"]  # fmt: skip
