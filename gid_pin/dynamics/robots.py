"""Robots by name: the fixed-base URDF models shipped by example-robot-data.

example-robot-data-loaders describes each model by a loader class (``robots_loader.ROBOTS``).
We read only the class attributes (the URDF path and whether the model has a free-flyer
base), never instantiate the loader: that would build the geometry and the collision
pairs, which the law does not need.  ``package://`` meshes resolve through
:func:`package_dirs`.
"""

from __future__ import annotations

from dataclasses import dataclass
from os.path import join, normpath
from pathlib import Path

from ..errors import GIDError


class UnknownRobot(GIDError):
    """A robot name that example-robot-data does not ship as a fixed-base URDF model."""

    def __init__(self, name: str, valid: list[str]):
        self.name, self.valid = name, list(valid)
        super().__init__(f"--robot {name!r}: not a fixed-base URDF model of example-robot-data; valid names: "
                         + ", ".join(valid))  # fmt: skip


@dataclass(frozen=True)
class RobotEntry:
    """Where a named model's files are."""

    name: str
    urdf: Path  #: the URDF file
    package_dirs: tuple[Path, ...]  #: directories in which ``package://NAME/...`` resolves


def _loaders() -> dict:
    from example_robot_data import robots_loader

    return robots_loader.ROBOTS


def robot_names() -> list[str]:
    """Names of the example-robot-data models with a fixed base and a URDF, in the loaders' order."""
    return [name for name, cls in _loaders().items() if not cls.free_flyer and cls.urdf_filename]


def find_robot(name: str) -> RobotEntry:
    """The URDF and package directories of the model ``name``; :class:`UnknownRobot` lists the valid names."""
    from example_robot_data.robots_loader import getModelPath

    names = robot_names()
    if name not in names:
        raise UnknownRobot(name, names)
    cls = _loaders()[name]
    sub = join(cls.path, cls.urdf_subpath, cls.urdf_filename)
    model_path = cls.model_path or getModelPath(sub)
    urdf = Path(normpath(join(model_path, sub)))
    # the loaders resolve package:// against model_path/../.. (the share/ directory)
    share = Path(normpath(join(model_path, "..", "..")))
    return RobotEntry(name, urdf, (share, Path(normpath(model_path))))


def load_with_locks(urdf: str | Path, max_locks: int = 40, nonphysical_inertia: str = "error"):
    """Load a URDF, locking (at coordinate 0) each joint the loader names as what keeps it from loading.

    That is a mimic joint (with the joint it mimics) or a joint that moves no mass.  Returns
    (robot, locked joints {name: 0.0}, the reasons: "mimic" / "no mass").  Other errors pass through.
    """
    from ..errors import URDFError
    from .model import load_urdf

    locked: dict[str, float] = {}
    reasons: list[str] = []
    for _ in range(max_locks):
        try:
            return load_urdf(urdf, locked, nonphysical_inertia=nonphysical_inertia), locked, reasons
        except URDFError as exc:
            if exc.joint is None or exc.joint in locked:
                raise
            for j in (exc.joint, *exc.related):
                locked.setdefault(j, 0.0)
            reasons.append("mimic" if "mimics" in str(exc) else "no mass")
    raise URDFError(str(urdf), f"still does not load after locking {len(locked)} joints")


def package_dirs_for(urdf: str | Path) -> tuple[Path, ...]:
    """Package directories to try for a URDF given by path: its own ancestors, and example-robot-data's share/."""
    urdf = Path(urdf).resolve()
    dirs = list(urdf.parents)[:4]
    try:
        from example_robot_data.robots_loader import getModelPath

        model_path = Path(normpath(getModelPath(join("panda_description", "urdf", "panda.urdf"))))
        dirs += [model_path.parent.parent, model_path]
    except Exception:  # noqa: BLE001 - example-robot-data is optional for a URDF given by path
        pass
    return tuple(dict.fromkeys(dirs))


__all__ = ["RobotEntry", "UnknownRobot", "find_robot", "load_with_locks", "package_dirs_for", "robot_names"]
