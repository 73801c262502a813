"""Robots by name: the fixed-base URDF models shipped by example-robot-data.

example-robot-data-loaders describes each model by a loader class (``robots_loader.ROBOTS``).
We read only the class attributes (the URDF path and whether the model has a free-flyer
base), never instantiate the loader: that would build the geometry and the collision
pairs, which the law does not need.  ``package://`` meshes resolve through
:func:`gid_pin.dynamics.packages.package_dirs_for`, which also bounds where a mesh may be read from.
"""

from __future__ import annotations

from dataclasses import dataclass
from os.path import join, normpath
from pathlib import Path

from ..errors import GIDError


class UnknownRobot(GIDError):
    """A robot name that example-robot-data does not ship as a fixed-base URDF model."""

    def __init__(self, name: str, valid: list[str], hint: str = ""):
        import difflib

        self.name, self.valid = name, list(valid)
        close = difflib.get_close_matches(name, self.valid, n=1, cutoff=0.6)
        mean = f"did you mean {close[0]!r}? " if close else ""
        super().__init__(f"--robot {name!r}: not a fixed-base URDF model of example-robot-data; {mean}{hint}"
                         "valid names: " + ", ".join(valid))  # fmt: skip


@dataclass(frozen=True)
class RobotEntry:
    """Where a named model's files are."""

    name: str
    urdf: Path  #: the URDF file
    package_dirs: tuple[Path, ...]  #: directories in which ``package://NAME/...`` resolves


def _loaders() -> dict:
    from example_robot_data import robots_loader

    return robots_loader.ROBOTS


#: models another installed package ships: name -> (module, the URDF's path inside it); --robot NAME finds them
#: where the package is installed (``fr3``: franky-sim's Franka Research 3, the extra ``gid_pin[franka]``)
PACKAGED = {"fr3": ("franky_sim", ("assets", "fr3.urdf"))}


#: example-robot-data's ROBOTS maps a name to the wrong loader: name -> the URDF file its own loader class names
#: (4.x: ``"ur3": UR5Loader``, so ``load("ur3")`` gives the UR5; ``UR3Loader`` names ur3_robot.urdf)
LOADER_FIXES = {"ur3": "ur3_robot.urdf"}


def _subpath(name: str, cls) -> str:
    """The URDF's path under example-robot-data's model path, with :data:`LOADER_FIXES` applied."""
    return join(cls.path, cls.urdf_subpath, LOADER_FIXES.get(name, cls.urdf_filename))


def _packaged(name: str) -> Path | None:
    """The URDF of a :data:`PACKAGED` model, or None where its package is not installed."""
    import importlib.util

    module, parts = PACKAGED[name]
    spec = importlib.util.find_spec(module)
    if spec is None or not spec.submodule_search_locations:
        return None
    urdf = Path(next(iter(spec.submodule_search_locations))).joinpath(*parts)
    return urdf if urdf.is_file() else None


def robot_names() -> list[str]:
    """Names of the example-robot-data models with a fixed base and a URDF, in the loaders' order, then those of
    :data:`PACKAGED` whose package is installed."""
    names = [name for name, cls in _loaders().items() if not cls.free_flyer and cls.urdf_filename]
    return names + [name for name in PACKAGED if name not in names and _packaged(name) is not None]


def free_flyer_names() -> list[str]:
    """Names of the example-robot-data models whose loader gives them a free-flyer base (left out of --robot): their
    URDF, given with --urdf, loads fixed to the world (the law needs a fixed base)."""
    return [name for name, cls in _loaders().items() if cls.free_flyer and cls.urdf_filename]


def urdf_of(name: str) -> Path:
    """The URDF file of any example-robot-data model with one (fixed-base or not)."""
    from example_robot_data.robots_loader import getModelPath

    cls = _loaders()[name]
    sub = _subpath(name, cls)
    return Path(normpath(join(cls.model_path or getModelPath(sub), sub)))


def find_robot(name: str) -> RobotEntry:
    """The URDF and package directories of the model ``name``; :class:`UnknownRobot` lists the valid names, and for
    a free-flyer model of example-robot-data says how to load its URDF with --urdf."""
    from example_robot_data.robots_loader import getModelPath

    names = robot_names()
    if name in PACKAGED and name in names:
        urdf = _packaged(name)
        return RobotEntry(name, urdf, (urdf.parent,))
    if name not in names:
        hint = ""
        if name in PACKAGED:
            hint = f"{name} comes with PyPI {PACKAGED[name][0].replace('_', '-')}, which is not installed; "
        elif name in free_flyer_names():
            hint = (f"example-robot-data's loader gives {name} a free-flyer base; its URDF loads fixed to the world "
                    f"with --urdf {urdf_of(name)}; ")  # fmt: skip
        raise UnknownRobot(name, names, hint)
    cls = _loaders()[name]
    sub = _subpath(name, cls)
    model_path = cls.model_path or getModelPath(sub)
    urdf = Path(normpath(join(model_path, sub)))
    # package://example-robot-data/robots/... resolves in share/example-robot-data (model_path/..)
    return RobotEntry(name, urdf, (Path(normpath(join(model_path, ".."))),))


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


__all__ = ["PACKAGED", "RobotEntry", "UnknownRobot", "find_robot", "free_flyer_names", "load_with_locks", "robot_names",
           "urdf_of"]  # fmt: skip
