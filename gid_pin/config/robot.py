"""The ``robot:`` section: how the URDF is loaded (locked joints, gravity, inertias, mesh packages), the plant's
own URDF, and the arm's rated payload."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..arguments import did_you_mean
from ..dynamics.model import RobotModel
from ..dynamics.urdf_check import NONPHYSICAL_INERTIA
from ..errors import JointNotFound, ParameterError
from .base import ConfigData

KEYS = ("gravity", "locked_joints", "plant_urdf", "nonphysical_inertia", "package_dirs", "rated_payload", "armature",
        "identified", "limits", "payload")  # fmt: skip
#: robot.payload's keys: the body the arm carries (gid_pin.dynamics.payload)
PAYLOAD_KEYS = ("mass", "com", "inertia", "link")
#: robot.limits' keys: what the URDF does not say of the arm's motion (its velocity and effort limits it does)
LIMITS = {"acceleration": "[rad/s^2 or m/s^2]", "jerk": "[rad/s^3 or m/s^3]", "torque_rate": "[N m/s or N/s]"}


def locked_joints(cfg: ConfigData) -> dict[str, float]:
    """robot.locked_joints: joint name -> the coordinate it is locked at [rad or m]."""
    locked = cfg.section("robot").get("locked_joints") or {}
    return {str(k): cfg.number(v, f"robot.locked_joints.{k}") for k, v in locked.items()}


def gravity(cfg: ConfigData) -> list[float] | None:
    """robot.gravity [m/s^2], or None (the URDF loader's default)."""
    g = cfg.section("robot").get("gravity")
    if g is None:
        return None
    return cfg.vector(g, "robot.gravity", 3, unit="[m/s^2]")


def nonphysical_inertia(cfg: ConfigData) -> str:
    v = cfg.section("robot").get("nonphysical_inertia", "error")
    if not isinstance(v, str) or v not in NONPHYSICAL_INERTIA:
        raise cfg.error("robot.nonphysical_inertia", f"one of {', '.join(NONPHYSICAL_INERTIA)}", v)
    return v


def package_dirs(cfg: ConfigData) -> list[Path]:
    """robot.package_dirs: the directories the user names for ``package://`` meshes (relative to the config)."""
    v = cfg.section("robot").get("package_dirs")
    if v is None:
        return []
    if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
        raise cfg.error("robot.package_dirs", "a list of directories (relative to the config file)", v)
    return [Path(x) if Path(x).is_absolute() else cfg.base_dir / x for x in v]


def rated_payload(cfg: ConfigData) -> float | None:
    """robot.rated_payload [kg]: the payload the arm is rated for (the robustness matrix's payload_rated case)."""
    v = cfg.section("robot").get("rated_payload")
    return None if v is None else cfg.number(v, "robot.rated_payload", positive=True, unit="[kg]")


def payload(cfg: ConfigData, robot: RobotModel | None = None):
    """robot.payload: {mass [kg], com [m] (in the link's frame), inertia [kg m^2] (3 principal moments about the
    com or a 3 x 3 matrix), link (default: the link the last joint moves)} as a
    :class:`gid_pin.dynamics.payload.BodyPayload` (its link resolved with ``robot``), or None."""
    from ..dynamics.payload import BodyPayload

    v = cfg.section("robot").get("payload")
    if v is None:
        return None
    if not isinstance(v, Mapping) or "mass" not in v or any(k not in PAYLOAD_KEYS for k in v):
        raise cfg.error("robot.payload", "a mapping {mass [kg], com [m], inertia [kg m^2], link} with mass", v)
    mass = cfg.number(v["mass"], "robot.payload.mass", positive=True, unit="[kg]")
    com = tuple(cfg.vector(v.get("com", [0.0, 0.0, 0.0]), "robot.payload.com", 3, unit="[m]"))
    raw = v.get("inertia", [0.0, 0.0, 0.0])
    if isinstance(raw, list) and raw and all(isinstance(r, list) for r in raw):
        rows = [cfg.vector(r, f"robot.payload.inertia[{i}]", 3, unit="[kg m^2]") for i, r in enumerate(raw)]
        if len(rows) != 3:
            raise cfg.error("robot.payload.inertia", "3 principal moments or a 3 x 3 matrix [kg m^2]", raw)
        inertia = tuple(tuple(r) for r in rows)
    else:
        inertia = tuple(cfg.vector(raw, "robot.payload.inertia", 3, unit="[kg m^2]"))
    link = v.get("link")
    if link is not None and (not isinstance(link, str) or not link):
        raise cfg.error("robot.payload.link", "a link of the URDF", link)
    if robot is not None and link is None:
        from ..sim.plants.spec import last_link

        link = last_link(robot)
    elif robot is not None and link not in [f.name for f in robot.model.frames]:
        raise cfg.error("robot.payload.link", f"a link of {robot.source}", link)
    try:
        return BodyPayload(link or "", mass, com, inertia)
    except ParameterError as exc:
        raise cfg.error(f"robot.{exc.key}" if exc.key else "robot.payload", exc.expected or str(exc), exc.got
                        ) from None  # fmt: skip


def limits(cfg: ConfigData, robot: RobotModel | None = None) -> dict[str, tuple[float, ...] | None]:
    """robot.limits: the arm's joint acceleration, jerk and torque-rate limits (a number, or one per joint: a list or
    a mapping joint -> value, each > 0), as the maker publishes them; {} where the section has none.  On a robot the
    acceleration limit stops a run (:mod:`gid_pin.sim.robot_guard`)."""
    v = cfg.section("robot").get("limits")
    if v is None:
        return {}
    if not isinstance(v, Mapping) or not v or any(k not in LIMITS for k in v):
        raise cfg.error("robot.limits", "a mapping of acceleration [rad/s^2], jerk [rad/s^3] and/or torque_rate "
                        "[N m/s] limits (a number or one per joint)", v)  # fmt: skip
    out: dict[str, tuple[float, ...] | None] = {}
    for k, unit in LIMITS.items():
        if k not in v:
            continue
        if isinstance(v[k], (int, float, str)) and not isinstance(v[k], bool):
            cfg.number(v[k], f"robot.limits.{k}", positive=True, unit=unit)
        x = cfg.per_joint(v[k], f"robot.limits.{k}", robot, unit)
        if x is not None and not all(e > 0 for e in x):
            raise cfg.error(f"robot.limits.{k}", f"limits > 0 {unit}, one per joint", v[k])
        out[k] = x
    return out


def armature(cfg: ConfigData, joint_names: list[str] | None = None):
    """robot.armature [kg m^2 or kg]: ``urdf`` (the default: motor_inertia x gear_ratio^2 where the URDF declares
    them), ``none``, a number, or one per joint (a list, or a mapping joint -> value); checked for its joints' sizes
    once ``joint_names`` is known."""
    v = cfg.section("robot").get("armature", "urdf")
    key = "robot.armature"
    if isinstance(v, str) and v in ("urdf", "none"):
        return v
    if isinstance(v, (int, float, str)) and not isinstance(v, bool):
        return cfg.number(v, key, nonneg=True, unit="[kg m^2 or kg]")
    if isinstance(v, Mapping):
        if joint_names is None:
            return {str(k): cfg.number(x, f"{key}.{k}", nonneg=True, unit="[kg m^2 or kg]") for k, x in v.items()}
        values = cfg.joint_mapping(v, key, list(joint_names), nonneg=True, unit="[kg m^2 or kg]")
        return dict(zip(joint_names, values, strict=True))
    if isinstance(v, list):
        if joint_names is not None and len(v) != len(joint_names):
            raise cfg.error(key, f"a list of {len(joint_names)} numbers ({', '.join(joint_names)}) [kg m^2 or kg]", v)
        return [cfg.number(x, f"{key}[{i}]", nonneg=True, unit="[kg m^2 or kg]") for i, x in enumerate(v)]
    raise cfg.error(key, "urdf (motor_inertia x gear_ratio^2 where the URDF declares them), none, a number >= 0 or "
                    "one per joint [kg m^2 or kg]", v)  # fmt: skip


def identified(cfg: ConfigData) -> Path | None:
    """robot.identified: an identified.yaml of ``gid-sim identify`` (relative to the config, or to the working
    directory where ``--set`` gave it), or None."""
    v = cfg.section("robot").get("identified")
    if v is None:
        return None
    if not isinstance(v, str) or not v:
        raise cfg.error("robot.identified", "a path to an identified.yaml of gid-sim identify", v)
    path = cfg.path("robot.identified", v)
    if not path.is_file():
        where = "the working directory: --set gave it" if cfg.from_set("robot.identified") else "the config"
        raise cfg.error("robot.identified", f"an existing identified.yaml (relative to {where}; gid-sim identify "
                        "writes one)", v)  # fmt: skip
    return path


def identified_model(cfg: ConfigData, model: RobotModel) -> RobotModel:
    """The controller's model with robot.identified's armature and friction (``model`` itself without it)."""
    from ..dynamics.identified import read_identified, with_identified
    from ..errors import GIDError

    path = identified(cfg)
    if path is None:
        return model
    try:
        return with_identified(model, read_identified(path, model.joint_names), str(path))
    except GIDError as exc:
        raise cfg.error("robot.identified", str(exc).removeprefix(f"{path}: ")) from None


def plant_urdf(cfg: ConfigData) -> Path | None:
    """robot.plant_urdf: the plant's own URDF (relative to the config), or None (the controller's)."""
    p = cfg.section("robot").get("plant_urdf")
    return None if p is None else (cfg.base_dir / p if not Path(p).is_absolute() else Path(p))


def check(cfg: ConfigData) -> None:
    """Every key of the section that needs no robot."""
    locked = cfg.section("robot").get("locked_joints")
    if locked is not None and not isinstance(locked, Mapping):
        raise cfg.error("robot.locked_joints", "a mapping joint name -> coordinate [rad or m]", locked)
    locked_joints(cfg)
    gravity(cfg)
    nonphysical_inertia(cfg)
    package_dirs(cfg)
    rated_payload(cfg)
    limits(cfg)
    payload(cfg)
    armature(cfg)
    identified(cfg)
    plant = cfg.section("robot").get("plant_urdf")
    if plant is not None and not isinstance(plant, str):
        raise cfg.error("robot.plant_urdf", "a path to a URDF file", plant)


def load_model(urdf: str | Path, cfg: ConfigData) -> RobotModel:
    """The URDF loaded with the config's locked joints and gravity (a bad locked joint names the config's key)."""
    from ..dynamics.model import load_urdf

    try:
        arm = armature(cfg)
        if isinstance(arm, (list, dict)):  # its size against the URDF's joints, once they are known
            names = load_urdf(urdf, locked_joints(cfg), gravity(cfg), package_dirs=package_dirs(cfg),
                              nonphysical_inertia=nonphysical_inertia(cfg), armature="none").joint_names  # fmt: skip
            arm = armature(cfg, names)
        robot = load_urdf(urdf, locked_joints(cfg), gravity(cfg), package_dirs=package_dirs(cfg),
                          nonphysical_inertia=nonphysical_inertia(cfg), armature=arm)  # fmt: skip
        body = payload(cfg, robot)
        if body is None:
            return robot
        from ..dynamics.payload import with_payload

        return with_payload(robot, body)  # the arm carries it: the controller's model and a URDF plant
    except JointNotFound as exc:
        raise cfg.error("robot.locked_joints", f"joints of {urdf} ({', '.join(exc.valid)})", exc.name,
                        did_you_mean(exc.name, exc.valid)) from None  # fmt: skip
    except ParameterError as exc:
        if exc.key is None or not exc.key.startswith("package_dirs"):
            raise
        raise cfg.error(f"robot.{exc.key}", exc.expected or "", exc.got) from None


__all__ = ["KEYS", "PAYLOAD_KEYS", "armature", "payload", "check", "identified", "identified_model", "gravity",
           "limits", "load_model", "locked_joints", "nonphysical_inertia", "package_dirs", "plant_urdf",
           "rated_payload"]
