"""Where a URDF's ``package://`` meshes resolve, and the only places from which a mesh may be read: the directories
the user names, example-robot-data's own, and the ROS packages the URDF lies in; never ``/`` or a home directory as a
whole."""

from __future__ import annotations

import os
from collections.abc import Collection
from os.path import join, normpath
from pathlib import Path


def too_wide(d: Path) -> bool:
    """Is d a directory that must never count as a package as a whole: ``/``, a top-level directory such as
    ``/tmp`` or ``/home``, or a home directory (the user's own, or any directly under /home, /Users, or /root)?"""
    d = Path(os.path.abspath(d))
    if len(d.parts) < 3 or d == Path("/root"):
        return True
    homes = {Path(os.path.abspath(Path.home()))}
    return d in homes or (len(d.parts) == 3 and d.parts[1] in ("home", "Users"))


def erd_package_dir() -> Path | None:
    """example-robot-data's own package directory (``share/example-robot-data``), where its
    ``package://example-robot-data/robots/...`` meshes resolve; None where it is not installed."""
    try:
        from example_robot_data.robots_loader import getModelPath

        model_path = Path(normpath(getModelPath(join("panda_description", "urdf", "panda.urdf"))))
    except Exception:  # noqa: BLE001 - example-robot-data is optional for a URDF given by path
        return None
    return model_path.parent  # model_path is share/example-robot-data/robots


def ros_packages_above(urdf: Path, names: Collection[str] = ()) -> list[Path]:
    """The ROS packages a URDF lies in: each ancestor holding a ``package.xml`` (the ROS convention), nearest first,
    where it is the nearest package.xml above the URDF or its name is a package its ``package://`` meshes use; never
    a directory that is :func:`too_wide`.  A directory without a package.xml is never a package here, whatever its
    name: a URDF cannot make ``~/proj`` its mesh root by naming it in a URI (the user names other roots:
    ``--package-dir``, ``robot.package_dirs``)."""
    found: list[Path] = []
    wanted = set(names)
    have_xml = False
    for d in Path(urdf).resolve().parents:
        if too_wide(d):
            break
        if not (d / "package.xml").is_file():
            continue
        if not have_xml or d.name in wanted:
            found.append(d)
            wanted.discard(d.name)
            have_xml = True
    return found


def package_dirs_for(urdf: str | Path, named: Collection[str | os.PathLike] = (),
                     packages: Collection[str] = ()) -> tuple[Path, ...]:  # fmt: skip
    """The package directories of a URDF given by path: where its ``package://`` meshes resolve, and the only
    places (with the URDF's own directory) from which a mesh is read.

    They are the directories the user names (``named``: robot.package_dirs, --package-dir), example-robot-data's
    package directory, and the ROS convention (:func:`ros_packages_above`: an ancestor with a ``package.xml``;
    ``packages`` are the names the URDF's ``package://`` meshes use).  Never a bare ancestor of the URDF, and never
    ``/`` or a home directory as a whole (:func:`too_wide`): a named one is refused with
    :class:`~gid_pin.errors.ParameterError`.
    """
    from ..errors import ParameterError

    dirs: list[Path] = []
    for i, d in enumerate(named):
        p = Path(d).expanduser().resolve()
        if not p.is_dir():
            raise ParameterError.invalid(f"package_dirs[{i}]", "an existing directory", str(d))
        if too_wide(p):
            raise ParameterError.invalid(f"package_dirs[{i}]", "a package's directory, not / or a top-level or "
                                         "home directory as a whole", str(d))  # fmt: skip
        dirs.append(p)
    dirs += ros_packages_above(Path(urdf), packages)
    erd = erd_package_dir()
    if erd is not None:
        dirs.append(erd)
    return tuple(dict.fromkeys(dirs))


__all__ = ["erd_package_dir", "package_dirs_for", "ros_packages_above", "too_wide"]
