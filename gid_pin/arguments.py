"""Checks of library arguments, shared by the library and the config layer.

Each raises :class:`gid_pin.errors.ParameterError` made by ``ParameterError.invalid``: it
names the argument, what was expected and what it got.  The config layer catches it and
names its own key for the same check, so a rule is written once.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .errors import ParameterError


def did_you_mean(name: object, valid) -> str:
    """'did you mean X?' for the closest valid name (difflib), or ''."""
    import difflib

    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}?" if close else ""


def number(key: str, v: object, *, positive: bool = False, nonneg: bool = False, at_least: float | None = None,
           at_most: float | None = None, unit: str = "") -> float:  # fmt: skip
    """A finite real number (not a bool), with an optional bound; returned as float."""
    what = "a finite number"
    if positive:
        what += " > 0"
    elif nonneg:
        what += " >= 0"
    elif at_least is not None:
        what += f" >= {at_least:g}"
    if at_most is not None:
        what += f" <= {at_most:g}"
    if unit:
        what += f" {unit}"
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ParameterError.invalid(key, what, v)
    x = float(v)
    bad = not math.isfinite(x) or (positive and x <= 0) or (nonneg and x < 0)
    bad = bad or (at_least is not None and x < at_least) or (at_most is not None and x > at_most)
    if bad:
        raise ParameterError.invalid(key, what, v)
    return x


def tick(t: object, dt: object) -> None:
    """A control tick's time t (finite) and period dt (finite, > 0) [s]: two comparisons in the common case,
    the full check (and its error) only when they fail."""
    try:
        ok = 0.0 < dt < math.inf and -math.inf < t < math.inf  # type: ignore[operator]
    except TypeError:
        ok = False
    if not ok:
        number("dt", dt, positive=True, unit="[s] (the tick period)")
        number("t", t, unit="[s]")


def finite_state(**arrays: np.ndarray) -> None:
    """Each array (a state such as q, u, u_r) holds only finite numbers: a :class:`ParameterError` names the first
    that does not, before anything is computed from it (a NaN q would otherwise surface as a failed Cholesky)."""
    for key, a in arrays.items():
        if not np.isfinite(a).all():
            raise not_finite(key, np.size(a))


def not_finite(key: str, n: int) -> ParameterError:
    """The error for an argument ``key`` of n numbers that holds an inf or a nan."""
    return ParameterError.invalid(key, f"{n} finite numbers", "inf or nan")


def choice(key: str, v: object, allowed: Sequence[str]) -> str:
    """One of the allowed names (a list or a mapping given instead is refused, not hashed)."""
    if not isinstance(v, str) or v not in allowed:
        raise ParameterError.invalid(key, f"one of {', '.join(allowed)}", v)
    return v


def vector(key: str, v: object, n: int | None = None, unit: str = "") -> np.ndarray:
    """A 1-D array of finite floats (of size n when given)."""
    size = f"{n} " if n is not None else ""
    what = f"{size}finite numbers" + (f" {unit}" if unit else "")
    try:
        arr = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError.invalid(key, what, v) from None
    if (n is not None and arr.size != n) or not np.all(np.isfinite(arr)):
        raise ParameterError.invalid(key, what, v)
    return arr


def spd_matrix(key: str, v: object, n: int | None = None) -> np.ndarray:
    """A finite, symmetric positive definite square matrix (n x n when given)."""
    try:
        Q = np.array(v, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError.invalid(key, "a square matrix of numbers", v) from None
    if Q.ndim != 2 or Q.shape[0] != Q.shape[1] or Q.size == 0 or (n is not None and Q.shape[0] != n):
        size = f"a {n}x{n}" if n is not None else "a square"
        raise ParameterError.invalid(key, f"{size} matrix", f"shape {Q.shape}")
    if not np.all(np.isfinite(Q)):
        raise ParameterError.invalid(key, "finite entries", "inf or nan")
    if not np.allclose(Q, Q.T, rtol=0, atol=1e-12 * max(1.0, float(np.abs(Q).max()))):
        raise ParameterError.invalid(key, "a symmetric matrix", "an asymmetric one")
    w = float(np.linalg.eigvalsh(Q)[0])
    if w <= 0:
        raise ParameterError.invalid(key, "a positive definite matrix (all eigenvalues > 0)",
                                     f"smallest eigenvalue {w:.3g}")  # fmt: skip
    return Q


__all__ = ["did_you_mean", "choice", "number", "spd_matrix", "tick", "vector"]
