"""What every section of a config shares: the data, where it came from, and how a value is read and refused.

Each section module (:mod:`.robot`, :mod:`.reference`, :mod:`.task`, :mod:`.controller`,
:mod:`.compensation`, :mod:`.simulation`, :mod:`.plant`, :mod:`.loop`, :mod:`.design`) reads its keys
from a :class:`ConfigData` with the helpers here, so every mistake is the same one line: a
:class:`ConfigError` naming the file (or the ``--set`` it came from), the dotted key, what was expected and
what it got.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..dynamics.model import RobotModel
from ..errors import ConfigError, ExpressionError
from ..limits import echo
from ..reference.expression import Expression, depends_on_t, parse


def is_task(cfg: ConfigData) -> bool:
    """Is this a task config (a ``task:`` section)?  A joint-space config is a config without one."""
    return cfg.data.get("task") is not None


@dataclass
class ConfigData:
    """A config mapping, its file, its name, the directory its paths are relative to, and its ``--set`` overrides."""

    data: dict[str, Any]
    file: str = "<config>"
    name: str = "config"
    base_dir: Path = field(default_factory=Path.cwd)
    #: --set overrides by their dotted key: "section.key" -> the "section.key=value" text given
    overrides: dict[str, str] = field(default_factory=dict)
    #: what a section parsed once (its warning said once): section name -> value
    cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def path(self, key: str, value: str) -> Path:
        """The file a path key names: as given where absolute; else relative to the working directory where a
        ``--set`` gave it (the user typed it there), and to the config's directory where the file did."""
        p = Path(value)
        if p.is_absolute():
            return p
        return (Path.cwd() if self.from_set(key) else self.base_dir) / p

    def from_set(self, key: str) -> bool:
        """Whether a ``--set`` gave ``key`` (itself, or its section as a whole)."""
        return any(key == d or key.startswith(d + ".") for d in self.overrides)

    def error(self, key: str, expected: str, got: object = None, hint: str = "") -> ConfigError:
        """The error for ``key``, located where its value came from: a ``--set`` override, or the file."""
        for dotted, item in self.overrides.items():
            if key == dotted or key.startswith((dotted + ".", dotted + "[")):
                rest = key[len(dotted) :].lstrip(".")
                # the user's own command line, quoted as typed (short and printable), else described
                said = item if len(item) <= 200 and item.isprintable() else echo(item)
                return ConfigError(f"--set {said}", f"at {rest}" if rest else "", expected, got, hint)
        return ConfigError(self.file, key, expected, got, hint)

    def section(self, name: str) -> dict[str, Any]:
        """The mapping of a section ({} where it is absent)."""
        return self.data.get(name) or {}

    def number(self, v: object, key: str, *, positive: bool = False, nonneg: bool = False, unit: str = "") -> float:
        """A number, or a constant expression such as ``-pi/2`` (parsed, never evaluated as code)."""
        what = "a number" + (" > 0" if positive else " >= 0" if nonneg else "") + (f" {unit}" if unit else "")
        if isinstance(v, bool):
            raise self.error(key, what, v)
        if isinstance(v, str):
            example = "2*pi" if positive else "pi/2" if nonneg else "-pi/2"  # one the key accepts
            try:
                tree = parse(v, constant=True)
                assert not depends_on_t(tree)
                x = Expression(v)(0.0)
            except ExpressionError as exc:
                raise self.error(key, f"{what} or a constant expression like {example} ({exc})") from None
        elif isinstance(v, (int, float)):
            x = float(v)
        else:
            raise self.error(key, what, v)
        if not math.isfinite(x) or (positive and x <= 0) or (nonneg and x < 0):
            raise self.error(key, what, v)
        return x

    def joint_mapping(self, v: Mapping, key: str, names: list[str], unit: str = "", **kw) -> list[float]:
        """A mapping joint name -> number that covers exactly ``names``: the numbers in their order."""
        unknown = [k for k in v if k not in names]
        if unknown:
            raise self.error(f"{key}.{unknown[0]}", f"a joint of the model ({', '.join(names)})")
        missing = [k for k in names if k not in v]
        if missing:
            raise self.error(key, f"a value for every joint; missing {', '.join(missing)}")
        return [self.number(v[k], f"{key}.{k}", unit=unit, **kw) for k in names]

    def vector(self, v: object, key: str, n: int, robot: RobotModel | None = None, unit: str = "", **kw
               ) -> list[float]:  # fmt: skip
        """n numbers: a list, or (with a robot) a mapping joint name -> number covering every joint."""
        if isinstance(v, Mapping) and robot is not None:
            return self.joint_mapping(v, key, robot.joint_names, unit=unit, **kw)
        if not isinstance(v, (list, tuple)) or len(v) != n:
            names = f" ({', '.join(robot.joint_names)})" if robot is not None else ""
            raise self.error(key, f"a list of {n} numbers{names}" + (f" {unit}" if unit else ""), v)
        return [self.number(x, f"{key}[{i}]", unit=unit, **kw) for i, x in enumerate(v)]

    def per_joint(self, v: object, key: str, robot: RobotModel | None, unit: str) -> tuple[float, ...] | None:
        """A number >= 0 for every joint, or one per joint (a list, or a mapping joint -> number)."""
        if v is None:
            return None
        if isinstance(v, (int, float, str)) and not isinstance(v, bool):
            x = self.number(v, key, nonneg=True, unit=unit)
            return None if robot is None else (x,) * robot.nv
        if robot is None:
            if not isinstance(v, (list, tuple, Mapping)):
                raise self.error(key, f"a number >= 0 {unit} or one per joint", v)
            return None
        return tuple(self.vector(v, key, robot.nv, robot, unit=unit, nonneg=True))


__all__ = ["ConfigData", "is_task"]
