"""URDF checks on yourdfpy, before Pinocchio sees the file.

urdfdom (Pinocchio's parser) drops what it cannot read with a message on C-level stderr
and goes on: ``iyy="nan"`` or ``izz="abc"`` loses the whole ``<inertial>`` and the run
simulates another robot.  So a URDF is first parsed here, with lxml (entities not resolved,
no network) and yourdfpy's element parsers, and refused with one line naming the link or
joint when it is not a physical arm:

- every number is finite (origins, axes, masses, inertias, limits, dynamics);
- a mass is >= 0; an inertia is symmetric positive semi-definite and its principal moments
  satisfy the triangle inequality (each at most the sum of the other two);
- a joint's axis is not zero, its limits have lower <= upper, effort and velocity >= 0;
- link and joint names are unique, every joint's parent and child are links, each link has
  at most one parent joint, and there is a single root (a tree: no loops);
- at most ``limits.MAX_URDF_BYTES`` bytes and ``limits.MAX_URDF_LINKS`` links.

:func:`check_urdf` returns yourdfpy's ``Robot`` (its dataclasses), which the rest of the
package reads for mimic joints and meshes instead of its own XML walks.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Collection
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from lxml import etree

if TYPE_CHECKING:
    from yourdfpy import Robot

from .. import arguments
from ..errors import URDFError, URDFWarning
from ..limits import MAX_URDF_BYTES, MAX_URDF_LINKS, echo

#: joint types of the URDF specification
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
#: what a non-physical inertia on a moving link is: ``error`` (default) or ``warn``
NONPHYSICAL_INERTIA = ("error", "warn")
#: relative tolerance of the inertia checks (URDFs round their inertias to a few digits)
INERTIA_RTOL = 1e-6


def _parser() -> etree.XMLParser:
    return etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False, remove_comments=True,
                           load_dtd=False)  # fmt: skip


def _floats(el: etree._Element, attr: str, n: int, where: str, source: str, default: str | None = None) -> None:
    text = el.get(attr, default)
    if text is None:
        return
    parts = text.split()
    try:
        vals = [float(x) for x in parts]
    except ValueError:
        vals = []
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        what = "a finite number" if n == 1 else f"{n} finite numbers"
        raise URDFError(source, f"{where}: expected {attr}= {what}, got {echo(text)}")


def _check_numbers(root: etree._Element, source: str) -> None:
    """Every numeric attribute yourdfpy and urdfdom read is finite, element by element."""
    for link in root.findall("link"):
        name = f"link {echo(link.get('name'))}"
        inertial = link.find("inertial")
        if inertial is not None:
            origin = inertial.find("origin")
            if origin is not None:
                _floats(origin, "xyz", 3, f"{name}: <inertial><origin>", source)
                _floats(origin, "rpy", 3, f"{name}: <inertial><origin>", source)
            mass = inertial.find("mass")
            if mass is not None:
                _floats(mass, "value", 1, f"{name}: <mass>", source, default="")
            inertia = inertial.find("inertia")
            if inertia is not None:
                for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    _floats(inertia, a, 1, f"{name}: <inertia>", source)
        for kind in ("visual", "collision"):
            for el in link.findall(kind):
                origin = el.find("origin")
                if origin is not None:
                    _floats(origin, "xyz", 3, f"{name}: <{kind}><origin>", source)
                    _floats(origin, "rpy", 3, f"{name}: <{kind}><origin>", source)
    for joint in root.findall("joint"):
        name = f"joint {echo(joint.get('name'))}"
        for tag, attrs in (("origin", (("xyz", 3), ("rpy", 3))), ("axis", (("xyz", 3),)),
                           ("limit", (("lower", 1), ("upper", 1), ("effort", 1), ("velocity", 1))),
                           ("dynamics", (("damping", 1), ("friction", 1))),
                           ("mimic", (("multiplier", 1), ("offset", 1)))):  # fmt: skip
            el = joint.find(tag)
            if el is not None:
                for attr, n in attrs:
                    _floats(el, attr, n, f"{name}: <{tag}>", source)


def _check_inertial(link, source: str, static: bool, nonphysical_inertia: str) -> None:
    try:
        _check_inertia(link, source)
    except URDFError as exc:
        if not (static or nonphysical_inertia == "warn"):
            raise URDFError(source, f"{str(exc).removeprefix(source + ': ')}; fix the URDF, or accept it with "
                            "robot.nonphysical_inertia: warn") from None  # fmt: skip
        why = ("it is welded to the base, so it does not enter M, C, G" if static else
               "accepted by nonphysical_inertia: warn")  # fmt: skip
        warnings.warn(f"{exc} ({why})", URDFWarning, stacklevel=4)


def _static_links(robot: Robot, locked: Collection[str]) -> set[str]:
    """Links welded to the root through fixed (or locked) joints only: their inertia moves with nothing."""
    children: dict[str, list] = {}
    for j in robot.joints:
        children.setdefault(j.parent, []).append(j)
    child_links = {j.child for j in robot.joints}
    stack = [link.name for link in robot.links if link.name not in child_links]
    static: set[str] = set()
    while stack:
        name = stack.pop()
        static.add(name)
        stack += [j.child for j in children.get(name, []) if (j.type == "fixed" or j.name in locked)
                  and j.child not in static]  # fmt: skip
    return static


def _check_inertia(link, source: str) -> None:
    name = f"link {echo(link.name)}"
    inertial = link.inertial
    if inertial is None:
        return
    if inertial.mass is not None and inertial.mass < 0:
        raise URDFError(source, f"{name}: expected a mass >= 0 [kg], got {inertial.mass:g}")
    if inertial.inertia is None:
        return
    inertia = np.asarray(inertial.inertia, dtype=float)
    scale = max(float(np.abs(inertia).max()), 1e-300)
    w = np.linalg.eigvalsh(inertia)
    if w[0] < -INERTIA_RTOL * scale:
        raise URDFError(source, f"{name}: the inertia is not positive semi-definite (principal moments "
                        f"{', '.join(f'{x:.4g}' for x in w)} [kg m^2])")  # fmt: skip
    if w[2] > w[0] + w[1] + INERTIA_RTOL * scale:
        raise URDFError(source, f"{name}: the inertia's principal moments {', '.join(f'{x:.4g}' for x in w)} "
                        "[kg m^2] break the triangle inequality (each must be at most the sum of the other two): "
                        "no rigid body has it")  # fmt: skip


def _check_joint(joint, links: set[str], source: str) -> None:
    name = f"joint {echo(joint.name)}"
    if joint.type not in JOINT_TYPES:
        raise URDFError(source, f"{name}: expected a type of {', '.join(JOINT_TYPES)}, got {echo(joint.type)}",
                        joint=joint.name)  # fmt: skip
    for role in ("parent", "child"):
        link = getattr(joint, role)
        if link is None:
            raise URDFError(source, f"{name}: expected a <{role} link=...>", joint=joint.name)
        if link not in links:
            raise URDFError(source, f"{name}: its {role} {echo(link)} is not a link of the URDF", joint=joint.name)
    if joint.type in ("revolute", "continuous", "prismatic"):
        if joint.axis is not None and not np.linalg.norm(joint.axis) > 0:
            raise URDFError(source, f"{name}: expected a non-zero <axis xyz>", joint=joint.name)
    lim = joint.limit
    if lim is not None:
        for attr in ("effort", "velocity"):
            v = getattr(lim, attr)
            if v is not None and v < 0:
                raise URDFError(source, f"{name}: expected a <limit {attr}> >= 0, got {v:g}", joint=joint.name)
        if joint.type in ("revolute", "prismatic") and lim.lower is not None and lim.upper is not None:
            if lim.lower > lim.upper:
                raise URDFError(source, f"{name}: expected <limit lower> <= upper, got lower {lim.lower:g} > "
                                f"upper {lim.upper:g}", joint=joint.name)  # fmt: skip


def _check_tree(robot: Robot, source: str) -> None:
    parent_of: dict[str, str] = {}
    for j in robot.joints:
        if j.child in parent_of:
            raise URDFError(source, f"link {echo(j.child)} is the child of two joints ({echo(parent_of[j.child])} and "
                            f"{echo(j.name)}): a URDF is a tree, loops are not supported", joint=j.name)  # fmt: skip
        parent_of[j.child] = j.name
    roots = [link.name for link in robot.links if link.name not in parent_of]
    if len(roots) != 1:
        shown = ", ".join(echo(r) for r in roots[:4]) + (", ..." if len(roots) > 4 else "")
        raise URDFError(source, f"expected one root link, got {len(roots)}" + (f" ({shown})" if roots else
                        " (the joints form a loop)"))  # fmt: skip


def check_urdf(path: str | Path, locked_joints: Collection[str] = (), nonphysical_inertia: str = "error") -> Robot:
    """Parse ``path`` with yourdfpy and refuse a URDF that is not a physical tree of links (module docstring).

    A non-physical inertia (not positive semi-definite, or breaking the triangle inequality) is a
    :class:`URDFWarning` on a link welded to the base through fixed or ``locked_joints``, where it
    enters none of M, C, G; on a moving link it is a :class:`URDFError`, or a warning with
    ``nonphysical_inertia="warn"`` (several example-robot-data hands ship such inertias).
    """
    arguments.choice("nonphysical_inertia", nonphysical_inertia, NONPHYSICAL_INERTIA)
    path = Path(path)
    source = str(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise URDFError(source, f"cannot be read ({exc.strerror})") from None
    if size > MAX_URDF_BYTES:
        raise URDFError(source, f"{size} bytes; at most {MAX_URDF_BYTES} are accepted (limits.MAX_URDF_BYTES)")
    try:
        root = etree.parse(str(path), parser=_parser()).getroot()
    except etree.XMLSyntaxError as exc:
        line = getattr(exc, "lineno", None)
        raise URDFError(source, "not well-formed XML" + (f" (line {line})" if line else "")) from None
    except OSError as exc:
        raise URDFError(source, f"cannot be read ({exc})") from None
    if root.tag != "robot":
        raise URDFError(source, f"expected a <robot> root element, got <{echo(str(root.tag))}>")
    links = root.findall("link")
    if len(links) > MAX_URDF_LINKS:
        raise URDFError(source, f"{len(links)} links; at most {MAX_URDF_LINKS} are accepted (limits.MAX_URDF_LINKS)")
    _check_numbers(root, source)
    names = [link.get("name") for link in links]
    if None in names:
        raise URDFError(source, "a <link> has no name")
    from yourdfpy import URDF  # imports trimesh (about a second): only when a URDF is loaded

    try:
        robot = URDF._parse_robot(root)
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        raise URDFError(source, f"yourdfpy cannot parse the URDF ({type(exc).__name__})") from None
    for kind, items in (("link", [link.name for link in robot.links]), ("joint", [j.name for j in robot.joints])):
        seen: set[str] = set()
        for n in items:
            if n is None:
                raise URDFError(source, f"a <{kind}> has no name")
            if n in seen:
                raise URDFError(source, f"two {kind}s are named {echo(n)}; names must be unique")
            seen.add(n)
    link_names = {link.name for link in robot.links}
    for j in robot.joints:
        _check_joint(j, link_names, source)
    _check_tree(robot, source)
    static = _static_links(robot, set(locked_joints))
    for link in robot.links:
        _check_inertial(link, source, link.name in static, nonphysical_inertia)
    return robot


def mimic_joints(robot: Robot) -> dict[str, str]:
    """Mimic joints of a URDF: name -> the joint it mimics."""
    return {j.name: j.mimic.joint for j in robot.joints if j.mimic is not None}


def mesh_packages(robot: Robot) -> set[str]:
    """The package names NAME of the URDF's ``package://NAME/...`` meshes (visual and collision)."""
    names = set()
    for link in robot.links:
        for el in (*link.visuals, *link.collisions):
            mesh = el.geometry.mesh if el.geometry is not None else None
            name = (mesh.filename or "") if mesh is not None else ""
            if name.startswith("package://"):
                names.add(name[len("package://") :].split("/", 1)[0])
    return names


__all__ = ["INERTIA_RTOL", "JOINT_TYPES", "NONPHYSICAL_INERTIA", "check_urdf", "mesh_packages", "mimic_joints"]
