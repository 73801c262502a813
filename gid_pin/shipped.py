"""The files gid_pin ships: the paper's RP arm (urdf/rp.urdf) and the configs (configs/*.yaml).

In a source checkout they are the repository's own ``urdf/`` and ``configs/``; an installed
wheel carries the same files (CMake installs them from the repository, so there is no second
copy to drift) under ``gid_pin/data/``.  :func:`examples_dir` says where they are.

    gid-sim --robot rp --config rp          # the paper's example, by name, from anywhere
"""

from __future__ import annotations

from pathlib import Path

from .errors import ConfigError
from .limits import echo

_PACKAGE = Path(__file__).resolve().parent


def examples_dir() -> Path:
    """The directory holding ``urdf/`` and ``configs/``: the wheel's ``gid_pin/data``, or the source checkout."""
    data = _PACKAGE / "data"
    if (data / "configs").is_dir():
        return data
    return _PACKAGE.parent


def urdf_names() -> list[str]:
    """The shipped URDFs by name (``rp``: the paper's RP arm)."""
    return sorted(p.stem for p in (examples_dir() / "urdf").glob("*.urdf"))


def config_names() -> list[str]:
    """The shipped configs by name (``rp``, ``panda``, ``ur5``, ``default``)."""
    return sorted(p.stem for p in (examples_dir() / "configs").glob("*.yaml"))


def shipped_urdf(name: str) -> Path | None:
    """The shipped URDF called ``name`` (``rp``), or None."""
    path = examples_dir() / "urdf" / f"{name}.urdf"
    return path if name in urdf_names() and path.is_file() else None


def config_path(text: str) -> str:
    """``--config``'s file: a path as given when it exists or looks like one, else a shipped config by bare name.

    A bare name (no directory, no suffix) that is not a file here is looked up among
    :func:`config_names` (ConfigError when it is none of them); anything else is returned
    unchanged, for the config loader to check.  A directory of that name here (``runs/ur5``'s
    parent holds ``ur5/`` after a run) does not hide the shipped config.
    """
    p = Path(text)
    if p.is_file() or p.suffix or len(p.parts) != 1:
        return text
    shipped = examples_dir() / "configs" / f"{text}.yaml"
    if text in config_names() and shipped.is_file():
        return str(shipped)
    names = ", ".join(config_names())
    raise ConfigError(echo(text), "", f"an existing YAML file or a shipped config ({names})")


__all__ = ["config_names", "config_path", "examples_dir", "shipped_urdf", "urdf_names"]
