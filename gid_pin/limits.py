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


__all__ = [
    "MAX_CONFIG_BYTES", "MAX_DURATION", "MAX_EXPRESSION_DEPTH", "MAX_EXPRESSION_LENGTH", "MAX_EXPRESSION_NODES",
    "MAX_FRAMES", "MAX_LOG_ROWS", "MAX_STEPS", "MAX_URDF_BYTES", "MAX_URDF_LINKS", "MAX_YAML_NODES", "MIN_DT",
    "echo",
]  # fmt: skip
