"""The library's exceptions.

Every error a user can cause derives from :class:`GIDError`, so the CLI can print
one line and exit with code 2 instead of a traceback.
"""

from __future__ import annotations

import re

from .limits import echo

_KEY = re.compile(r"[A-Za-z0-9_.\[\]\- =,+*/^()]{1,80}")


class GIDError(Exception):
    """Base class of every gid_pin error."""


class ConfigError(GIDError):
    """A configuration file is invalid.

    Attributes:
        file: path of the YAML file (or ``"<config>"`` for an in-memory mapping).
        key: dotted key that is wrong, e.g. ``"controller.a1"``.
        expected: what the key should hold.
        got: what it holds (its repr), or None.
    """

    def __init__(self, file: str, key: str, expected: str, got: object = None, hint: str = ""):
        self.file, self.key, self.expected, self.got = file, key, expected, got
        if key and not _KEY.fullmatch(key):  # a key that is not a name may be a line of some other file
            key = "a key that is not a name"
        where = f"{file}: {key}" if key else file
        msg = f"{where}: expected {expected}"
        if got is not None:
            msg += f", got {echo(got)}"  # quoted only when short and plain: never a file's content
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)


class URDFError(GIDError):
    """A URDF file cannot be used: it does not parse, or describes a robot the law cannot handle."""

    def __init__(self, file: str, message: str, joint: str | None = None, related: tuple[str, ...] = ()):
        self.file, self.joint, self.related = file, joint, tuple(related)  #: the joint at fault, if one is
        super().__init__(f"{file}: {message}")


class JointNotFound(GIDError):
    """A joint name is not in the model; lists the valid names."""

    def __init__(self, name: str, valid: list[str], where: str = ""):
        self.name, self.valid = name, list(valid)
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}joint {name!r} is not in the model; valid joints: {', '.join(valid)}")


class ParameterError(GIDError, ValueError):
    """A library argument is invalid (an unknown option value, a size that does not match).

    Made by :meth:`invalid`, it also carries the argument's name (``key``), what was expected
    and what it got, so the config layer can name its own key for the same check.
    """

    key: str | None = None
    expected: str | None = None
    got: object = None

    @classmethod
    def invalid(cls, key: str, expected: str, got: object) -> ParameterError:
        err = cls(f"{key}: expected {expected}, got {echo(got)}")
        err.key, err.expected, err.got = key, expected, got
        return err


class DimensionError(GIDError):
    """An array has the wrong size for the model."""


class SingularGainError(GIDError):
    """The nullprojected Lyapunov equation (69) has no unique solution (h(delta) in {1, 2})."""


class ExpressionError(GIDError):
    """A trajectory expression in t cannot be parsed."""


class URDFWarning(UserWarning):
    """Something urdfdom reported about a URDF that parsed (printed by gid-sim as one warning line)."""


class ConfigWarning(UserWarning):
    """A config that runs but is probably not what was meant (e.g. initial.q outside the URDF's limits)."""
