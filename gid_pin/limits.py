"""Resource limits on input, and how an error may quote a value it refuses.

A small input must not be able to exhaust the machine, and an error message must never
echo a file's content.  Every limit is a module constant here, documented in docs/config.md
("Limits"), and each refusal names the limit and the key or file it applies to.
"""

from __future__ import annotations

import re

#: YAML nodes a config may expand to (aliases counted at every use): stops "billion laughs"
MAX_YAML_NODES = 20_000
#: bytes of a YAML config file
MAX_CONFIG_BYTES = 1_000_000
#: characters of one expression in t
MAX_EXPRESSION_LENGTH = 2_000
#: nesting depth of one expression (parentheses, operators, function calls)
MAX_EXPRESSION_DEPTH = 64
#: nodes of an expression tree and of its two derivatives (each counted without sharing)
MAX_EXPRESSION_NODES = 200_000
#: bytes of a URDF file
MAX_URDF_BYTES = 20_000_000
#: links of a URDF
MAX_URDF_LINKS = 2_000
#: integration steps (continuous mode: duration / dt; sampled mode: duration * control_rate * substeps)
MAX_STEPS = 200_000_000
#: logged rows of a run (duration / log_interval)
MAX_LOG_ROWS = 5_000_000
#: frames of a playback (--html or --view)
MAX_FRAMES = 200_000
#: simulated time [s]
MAX_DURATION = 1e6
#: smallest step, log interval or plant step [s]
MIN_DT = 1e-7

_PLAIN = re.compile(r"[A-Za-z0-9_.+\-*/^() \[\],]*")
_PATH = re.compile(r"[A-Za-z0-9_.+\-/:~@ ]*")


def echo(value: object, limit: int = 60, path: bool = False) -> str:
    """How an error quotes a value: its repr when short and plain, else only its type and size.

    Numbers, booleans and short strings of identifier, number and expression characters are
    quoted; anything else (long text, a line of a file that is not a config) is described,
    never reproduced.  With ``path``, a file name of the URDF (``package://pkg/mesh.dae``) may
    also hold ``:`` and ``~`` and be up to ``limit`` characters.
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    if value is None or isinstance(value, (bool, int, float)):
        return repr(value)
    if isinstance(value, str):
        if len(value) <= limit and (_PATH if path else _PLAIN).fullmatch(value):
            return repr(value)
        return f"a text of {len(value)} characters"
    if isinstance(value, (list, tuple)):
        if len(value) <= 8 and all(v is None or isinstance(v, (bool, int, float)) for v in value):
            text = repr(list(value))
            if len(text) <= limit:
                return text
        return f"a list of {len(value)} items"
    if isinstance(value, dict):
        return f"a mapping of {len(value)} keys"
    return f"a {type(value).__name__}"


class YAMLRefused(Exception):
    """YAML text :func:`load_yaml` refuses: ``why`` says what a file of it must be (the caller names the file)."""

    def __init__(self, why: str, key: str = ""):
        super().__init__(why)
        self.why, self.key = why, key  #: ``key``: the mapping key repeated, where it is short


def load_yaml(text: str):
    """The data of YAML ``text`` by yaml's SafeLoader, with what a small input must not do refused
    (:class:`YAMLRefused`): a key given twice in one mapping, a document that expands past :data:`MAX_YAML_NODES`
    nodes (aliases counted at every use: "billion laughs"), nesting deeper than the parser's recursion; yaml's own
    ``YAMLError`` passes through."""
    import yaml

    class Loader(yaml.SafeLoader):
        def construct_mapping(self, node, deep=False):
            seen: dict[object, int] = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.setdefault(key, key_node.start_mark.line + 1)
                except TypeError:  # an unhashable key: yaml's own error follows
                    continue
                if first != key_node.start_mark.line + 1:
                    short = str(key) if len(str(key)) <= 40 else ""
                    raise YAMLRefused(f"each key once (line {key_node.start_mark.line + 1} repeats the key "
                                      f"{'of' if short else echo(key, 40) + ' of'} line {first})", short)  # fmt: skip
            return super().construct_mapping(node, deep)

        def get_single_node(self):
            node = super().get_single_node()
            if node is not None and _expanded_size(node) > MAX_YAML_NODES:
                raise YAMLRefused(f"at most {MAX_YAML_NODES} YAML nodes, aliases counted at each use "
                                  "(limits.MAX_YAML_NODES)")  # fmt: skip
            return node

    try:
        return yaml.load(text, Loader=Loader)  # noqa: S506 - a SafeLoader
    except RecursionError:
        raise YAMLRefused("YAML nested less deeply") from None


def _expanded_size(node) -> int:
    """Nodes of a composed YAML graph, an alias counted at each use (memoised, so this is linear)."""
    import yaml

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

    try:
        return size(node)
    except RecursionError:
        raise YAMLRefused("YAML nested less deeply") from None


__all__ = [
    "MAX_CONFIG_BYTES", "MAX_DURATION", "MAX_EXPRESSION_DEPTH", "MAX_EXPRESSION_LENGTH", "MAX_EXPRESSION_NODES",
    "MAX_FRAMES", "MAX_LOG_ROWS", "MAX_STEPS", "MAX_URDF_BYTES", "MAX_URDF_LINKS", "MAX_YAML_NODES", "MIN_DT",
    "YAMLRefused", "echo", "load_yaml",
]  # fmt: skip
