"""Armature: the rotor inertia a joint's drive adds to M's diagonal, which the URDF standard does not say.

Pinocchio's ``model.armature`` (one value a velocity index [kg m^2 or kg]) is added to M's diagonal by CRBA
and used by ABA and RNEA, so every controller and plant built on the model includes it.  A URDF can only hint
at it outside the standard: some descriptions (franka_description's FR3 among them) declare
``<dynamics motor_inertia="..." gear_ratio="..."/>``, the motor's inertia [kg m^2] and the reduction, whose
reflected inertia is ``motor_inertia * gear_ratio**2``.  :func:`armature_of` reads that, or takes the value a
config gives (``robot.armature``), or what ``gid-sim identify`` measured (``robot.identified``).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..errors import ParameterError, URDFError
from ..limits import echo

#: the armature readings: ``urdf`` (motor_inertia x gear_ratio^2 where the URDF declares both, 0 elsewhere), ``none``
SOURCES = ("urdf", "none")


def declared_armature(path: str | Path) -> dict[str, float]:
    """joint name -> motor_inertia * gear_ratio^2 [kg m^2], for each joint whose ``<dynamics>`` declares both;
    :class:`URDFError` (one line naming the joint) where they are no numbers or their product is no finite inertia."""
    try:
        root = ET.parse(str(path)).getroot()
    except (ET.ParseError, OSError):
        return {}
    out = {}
    for joint in root.iter("joint"):
        dyn = joint.find("dynamics")
        if dyn is None or dyn.get("motor_inertia") is None or dyn.get("gear_ratio") is None:
            continue
        name = str(joint.get("name"))
        try:
            value = float(dyn.get("motor_inertia")) * float(dyn.get("gear_ratio")) ** 2
        except (ValueError, OverflowError):
            value = math.nan
        if not (math.isfinite(value) and value >= 0):
            raise URDFError(str(path), f"joint {echo(name, 40)}: <dynamics motor_inertia gear_ratio>: expected "
                            "numbers whose motor_inertia x gear_ratio^2 is a finite inertia >= 0 [kg m^2], got "
                            f"{echo(dyn.get('motor_inertia'))} and {echo(dyn.get('gear_ratio'))}",
                            joint=name)  # fmt: skip
        out[name] = value
    return out


def armature_of(source: str | float | Sequence[float] | Mapping[str, float] | None, joint_names: Sequence[str],
                urdf: str | Path | None = None) -> np.ndarray:  # fmt: skip
    """The armature per joint [kg m^2 or kg]: from the URDF (``urdf``), none, one number for every joint, one per
    joint (in ``joint_names``' order), or a mapping joint -> value covering every joint."""
    n = len(joint_names)
    if source is None or (isinstance(source, str) and source == "none"):
        return np.zeros(n)
    if isinstance(source, str):
        if source != "urdf":
            raise ParameterError.invalid("armature", f"one of {', '.join(SOURCES)}, a number or one per joint",
                                         source)  # fmt: skip
        declared = declared_armature(urdf) if urdf is not None else {}
        return np.array([declared.get(j, 0.0) for j in joint_names])
    if isinstance(source, Mapping):
        missing = [j for j in joint_names if j not in source]
        if missing or len(source) != n:
            raise ParameterError.invalid("armature", f"a value for every joint ({', '.join(joint_names)})", source)
        try:
            values = np.array([float(source[j]) for j in joint_names])
        except (TypeError, ValueError, OverflowError):
            raise ParameterError.invalid("armature", "numbers >= 0 [kg m^2 or kg], one a joint", source) from None
    elif isinstance(source, (int, float)) and not isinstance(source, bool):
        try:
            values = np.full(n, float(source))
        except OverflowError:
            raise ParameterError.invalid("armature", "a number >= 0 [kg m^2 or kg]", source) from None
    else:
        try:
            values = np.asarray(source, dtype=float).reshape(-1)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError.invalid("armature", f"{n} numbers >= 0 [kg m^2 or kg]", source) from None
        if values.shape != (n,):
            raise ParameterError.invalid("armature", f"{n} values ({', '.join(joint_names)})", source)
    if not (np.all(np.isfinite(values)) and np.all(values >= 0)):
        raise ParameterError.invalid("armature", "values >= 0 [kg m^2 or kg]", source)
    return values


__all__ = ["SOURCES", "armature_of", "declared_armature"]
