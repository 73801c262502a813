"""An identified model: the URDF's rigid body with each joint's armature, viscous and Coulomb friction from
``gid-sim identify``'s identified.yaml (``robot.identified``), and its bodies' inertial parameters where the file
holds them (``bodies``: a physically consistent fit, ``gid-sim identify --consistent``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import GIDError
from ..limits import MAX_CONFIG_BYTES, YAMLRefused, echo, load_yaml
from .base_parameters import BODY_PARAMETERS
from .consistency import inertia, physically_consistent
from .model import RobotModel


def _finite(x) -> bool:
    """A number that is a finite float (an integer of 400 digits is not)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return False
    try:
        return math.isfinite(float(x))
    except OverflowError:
        return False


def read_identified(path: str | Path, joint_names: list[str]) -> dict[str, dict[str, Any]]:
    """identified.yaml's ``joints``: every joint of ``joint_names`` with finite armature, viscous and coulomb >= 0,
    each with its body's ten parameters (``body``: m, mc_x, ..., I_zz) where the file holds ``bodies``;
    :class:`GIDError` names the file and the key otherwise (a body that is no body too)."""
    import stat

    import yaml

    if not isinstance(path, (str, Path)) or not str(path):
        raise GIDError(f"robot.identified: expected the path of an identified.yaml, got {echo(path)}")
    path = Path(path)
    try:
        st = path.stat()
        if not stat.S_ISREG(st.st_mode):
            raise GIDError(f"{path}: expected an identified.yaml of gid-sim identify (a regular file)")
        if st.st_size > MAX_CONFIG_BYTES:
            raise GIDError(f"{path}: expected an identified.yaml of at most {MAX_CONFIG_BYTES} bytes "
                           f"(limits.MAX_CONFIG_BYTES), got {st.st_size} bytes")  # fmt: skip
        data = load_yaml(path.read_text())
    except YAMLRefused as exc:
        where = f" {exc.key}:" if exc.key else ""
        raise GIDError(f"{path}:{where} expected an identified.yaml of gid-sim identify: {exc.why}") from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise GIDError(f"{path}: expected an identified.yaml of gid-sim identify ({type(exc).__name__})"
                                  ) from None  # fmt: skip
    joints = data.get("joints") if isinstance(data, dict) else None
    if not isinstance(joints, dict):
        raise GIDError(f"{path}: expected a mapping 'joints: {{NAME: {{armature, viscous, coulomb}}}}'")
    out = {}
    for name in joint_names:
        v = joints.get(name)
        if not isinstance(v, dict):
            raise GIDError(f"{path}: expected joint {name!r} (the model's joints: {', '.join(joint_names)})")
        values = {}
        for k in ("armature", "viscous", "coulomb"):
            x = v.get(k)
            if not _finite(x):
                raise GIDError(f"{path}: joints.{name}.{k}: expected a finite number, got {echo(x)}")
            values[k] = max(0.0, float(x))  # a fit slightly below 0 is none
        out[name] = values
    bodies = data.get("bodies")
    if bodies is not None:
        if not isinstance(bodies, dict):
            raise GIDError(f"{path}: bodies: expected a mapping {{JOINT: {{{', '.join(BODY_PARAMETERS)}}}}}")
        for name in joint_names:
            b = bodies.get(name)
            if not isinstance(b, dict):
                raise GIDError(f"{path}: bodies: expected joint {name!r}'s body (the model's joints: "
                               f"{', '.join(joint_names)})")  # fmt: skip
            params = []
            for k in BODY_PARAMETERS:
                x = b.get(k)
                if not _finite(x):
                    raise GIDError(f"{path}: bodies.{name}.{k}: expected a finite number, got {echo(x)}")
                params.append(float(x))
            if not physically_consistent(np.array(params)):
                raise GIDError(f"{path}: bodies.{name}: no mass distribution has these parameters (its pseudo-inertia "
                               "has a negative eigenvalue): expected a physically consistent body")  # fmt: skip
            out[name]["body"] = params
    return out


def with_identified(robot: RobotModel, values: dict[str, dict[str, Any]], source: str) -> RobotModel:
    """A copy of ``robot`` whose armature, damping and friction are the identified ones, and its bodies where
    ``values`` hold them (every controller built on it uses them: CRBA, ABA, RNEA, and the compensation's model
    friction)."""
    names = robot.joint_names
    if not isinstance(values, dict) or any(not isinstance(values.get(j), dict) for j in names):
        raise GIDError(f"{source}: expected values for every joint ({', '.join(names)})")
    for j in names:
        for k in ("armature", "viscous", "coulomb"):
            x = values[j].get(k)
            if not _finite(x) or x < 0:
                raise GIDError(f"{source}: joints.{j}.{k}: expected a finite number >= 0, got {echo(x)}")
    model = robot.model.copy()
    model.armature = np.array([values[j]["armature"] for j in names])
    model.damping = np.array([values[j]["viscous"] for j in names])
    model.friction = np.array([values[j]["coulomb"] for j in names])
    for j in names:
        if "body" in values[j]:
            i = model.getJointId(j)
            model.inertias[i] = inertia(np.array(values[j]["body"]))
    out = RobotModel(model, robot.source, robot.package_dirs)
    out.model.gravity = robot.model.gravity
    out.identified = source
    out.payload = getattr(robot, "payload", None)
    return out


__all__ = ["read_identified", "with_identified"]
