"""A config file read: YAML with duplicate keys refused, its size and expansion bounded, its errors naming the file
and the line (never its content); and the ``--set section.key=value`` overrides applied to the data."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..errors import ConfigError
from ..limits import MAX_CONFIG_BYTES, YAMLRefused, load_yaml


def apply_overrides(data: Any, overrides: list[str], file: str, given: dict[str, str] | None = None) -> dict[str, Any]:
    """Apply ``section.key=value`` overrides (value read as YAML, e.g. ``controller.Q=[[60,0],[0,60]]``).

    ``given``, when passed, receives each override's dotted key and text (so an error can name the --set it
    came from)."""
    if not isinstance(data, dict):
        return data
    for item in overrides:
        key, sep, text = item.partition("=")
        parts = key.strip().split(".")
        if not sep or len(parts) != 2 or not all(parts):
            raise ConfigError(file, f"--set {item}", "section.key=value, e.g. controller.nullspace_gain=literal")
        try:
            value = load_yaml(text)
        except YAMLRefused as exc:
            raise ConfigError(file, f"--set {key.strip()}" if len(key) <= 80 else "--set",
                              f"a YAML value after '=' ({exc.why})") from None  # fmt: skip
        except yaml.YAMLError:
            raise ConfigError(file, key, "a YAML value after '='", text) from None
        section = data.setdefault(parts[0], {})
        if section is None:
            section = data[parts[0]] = {}
        if not isinstance(section, dict):
            raise ConfigError(file, parts[0], "a mapping of keys", section)
        section[parts[1]] = value
        if given is not None:
            given[f"{parts[0].strip()}.{parts[1].strip()}"] = item.strip()
    return data


def read_yaml(path: Path) -> Any:
    """A YAML file's data; the errors name the file and the line, never its content."""
    try:
        size = path.stat().st_size
        if size > MAX_CONFIG_BYTES:
            raise ConfigError(str(path), "", f"a config of at most {MAX_CONFIG_BYTES} bytes (limits.MAX_CONFIG_BYTES)",
                              f"{size} bytes")  # fmt: skip
        text = path.read_text()
    except UnicodeDecodeError:
        raise ConfigError(str(path), "", "a UTF-8 text file") from None
    except OSError as exc:
        raise ConfigError(str(path), "", f"a readable YAML file ({exc.strerror})") from None
    try:
        return load_yaml(text)
    except YAMLRefused as exc:
        why = exc.why if not exc.why.startswith("at most") else f"a config of {exc.why}"
        raise ConfigError(str(path), exc.key, why) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(str(path), "", f"valid YAML (a parse error{where})") from None


__all__ = ["apply_overrides", "read_yaml"]
