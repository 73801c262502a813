"""A config file read: YAML with duplicate keys refused, its size and expansion bounded, its errors naming the file
and the line (never its content); and the ``--set section.key=value`` overrides applied to the data."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..errors import ConfigError
from ..limits import MAX_CONFIG_BYTES, MAX_YAML_NODES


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
            value = yaml.safe_load(text)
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


class _Loader(yaml.SafeLoader):
    """yaml's SafeLoader that refuses duplicate keys and documents that expand past MAX_YAML_NODES."""

    def construct_mapping(self, node, deep=False):
        seen: dict[object, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.setdefault(key, key_node.start_mark.line + 1)
            except TypeError:  # an unhashable key: yaml's own error follows
                continue
            if first != key_node.start_mark.line + 1:
                raise _DuplicateKey(key, first, key_node.start_mark.line + 1)
        return super().construct_mapping(node, deep)

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None and _expanded_size(node) > MAX_YAML_NODES:
            raise _TooLarge()
        return node


class _DuplicateKey(Exception):
    def __init__(self, key, first, line):
        self.key, self.first, self.line = key, first, line


class _TooLarge(Exception):
    pass


def _expanded_size(node) -> int:
    """Nodes of a composed YAML graph, an alias counted at each use (memoised, so this is linear)."""
    memo: dict[int, int] = {}

    def size(n) -> int:
        key = id(n)
        if key not in memo:
            memo[key] = MAX_YAML_NODES + 1  # a cycle counts as too large
            if isinstance(n, yaml.MappingNode):
                total = 1 + sum(size(k) + size(v) for k, v in n.value)
            elif isinstance(n, yaml.SequenceNode):
                total = 1 + sum(size(v) for v in n.value)
            else:
                total = 1
            memo[key] = min(total, MAX_YAML_NODES + 1)
        return memo[key]

    return size(node)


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
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader
    except _DuplicateKey as exc:
        raise ConfigError(str(path), str(exc.key) if len(str(exc.key)) <= 40 else "",
                          f"each key once (line {exc.line} repeats the key of line {exc.first})") from None  # fmt: skip
    except _TooLarge:
        raise ConfigError(str(path), "", f"a config of at most {MAX_YAML_NODES} YAML nodes, aliases counted at each "
                          "use (limits.MAX_YAML_NODES)") from None  # fmt: skip
    except RecursionError:
        raise ConfigError(str(path), "", "YAML nested less deeply") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(str(path), "", f"valid YAML (a parse error{where})") from None


__all__ = ["apply_overrides", "read_yaml"]
