"""An identified model: the URDF's rigid body with each joint's armature, viscous and Coulomb friction from
``gid-sim identify``'s identified.yaml (``robot.identified``), and its bodies' inertial parameters where the file
holds them (``bodies``: a physically consistent fit, ``gid-sim identify --consistent``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import GIDError
from .base_parameters import BODY_PARAMETERS
from .consistency import inertia, physically_consistent
from .model import RobotModel


def read_identified(path: str | Path, joint_names: list[str]) -> dict[str, dict[str, Any]]:
    """identified.yaml's ``joints``: every joint of ``joint_names`` with finite armature, viscous and coulomb >= 0,
    each with its body's ten parameters (``body``: m, mc_x, ..., I_zz) where the file holds ``bodies``;
    :class:`GIDError` names the file and the key otherwise (a body that is no body too)."""
    import yaml

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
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
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise GIDError(f"{path}: joints.{name}.{k}: expected a finite number, got {x!r}")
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
                if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                    raise GIDError(f"{path}: bodies.{name}.{k}: expected a finite number, got {x!r}")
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
    model = robot.model.copy()
    names = robot.joint_names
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
    return out


__all__ = ["read_identified", "with_identified"]
