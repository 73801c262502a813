"""The ``plant:`` section (and simulation.plant_dt): what the sampled loop's plant is, and how it differs from the
controller's model (masses, a payload, friction, a push)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..dynamics.model import RobotModel
from ..sim.options import SimulationOptions
from ..sim.plants import ENGINES, Payload, PlantSpec, Push, link_names, perturbed_model
from .base import ConfigData

KEYS = ("engine", "mass_scale", "payload", "viscous_friction", "coulomb_friction", "coulomb_velocity", "joint_limits",
        "com_shift", "push")  # fmt: skip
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
        if p["engine"] not in ENGINES:
            raise cfg.error("plant.engine", f"one of {', '.join(ENGINES)}", p["engine"])
        kw["engine"] = p["engine"]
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
    if "joint_limits" in p:
        if not isinstance(p["joint_limits"], bool):
            raise cfg.error("plant.joint_limits", "true or false", p["joint_limits"])
        if p["joint_limits"] and kw.get("engine", "pinocchio") != "mujoco":
            raise cfg.error("plant.joint_limits", "plant.engine: mujoco (only MuJoCo enforces joint limits)",
                             p["joint_limits"])  # fmt: skip
        kw["joint_limits"] = p["joint_limits"]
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
    perturbed = spec.mass_scale != 1.0 or spec.payload is not None or spec.com_shift
    return spec, (perturbed_model(base, spec) if perturbed else plant)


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


__all__ = ["KEYS", "PAYLOAD_KEYS", "PUSH_KEYS", "check_mode", "plant_parts", "plant_spec"]
