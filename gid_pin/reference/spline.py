"""A planner's trajectory as a reference: joint coordinates sampled at times (a CSV file, ``reference.type: csv``),
interpolated twice continuously differentiable so that q_r_ddot exists.

- positions alone: the cubic spline through them with zero velocity at both ends (``clamped``: a planner's
  trajectory starts and ends at rest), C^2;
- positions, velocities and accelerations: the quintic Hermite spline through all three at every sample
  (scipy's ``BPoly.from_derivatives``), C^2 and exactly what the planner said at its samples.

Before the first sample the reference is the first sample's, at rest; after the last, held at the last sample, at
rest.  The file: a header ``t`` then one column per joint, named as the URDF's joints (``NAME`` or ``q[NAME]``; any
order), with optional ``qd[NAME]`` and ``qdd[NAME]``; every check names the row and the column it fails at.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..errors import GIDError, ParameterError
from ..limits import MIN_DT
from .trajectories import Reference, ReferenceSample

#: the largest CSV reference read [bytes], and its rows
MAX_CSV_BYTES, MAX_CSV_ROWS = 50_000_000, 1_000_000


class SplineReference(Reference):
    """q_r(t) through the samples ``q`` (rows x n) at times ``t`` (increasing), with their velocities ``qd`` and
    accelerations ``qdd`` where given (both or neither)."""

    def __init__(self, t, q, qd=None, qdd=None):
        from scipy.interpolate import BPoly, CubicSpline

        try:
            t = np.asarray(t, dtype=float).reshape(-1)
            q = np.atleast_2d(np.asarray(q, dtype=float))
        except (TypeError, ValueError):
            raise ParameterError("spline reference: expected numbers: times t and samples q (rows x joints)") from None
        if q.ndim != 2:
            raise ParameterError(f"spline reference: expected q of samples x joints (2-D), got {q.ndim}-D")
        if q.shape[0] != t.size and q.shape[1] == t.size:
            q = q.T
        if t.size < 2 or q.shape[0] != t.size:
            raise ParameterError(f"spline reference: expected at least 2 samples of q at {t.size} times")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q)) and np.all(np.diff(t) > 0)):
            raise ParameterError("spline reference: expected finite samples at strictly increasing times")
        if (qd is None) != (qdd is None):
            raise ParameterError("spline reference: expected velocities and accelerations both, or neither (a C^2 "
                                 "spline through positions and velocities alone needs the accelerations)")
        self.n = q.shape[1]
        self.t0, self.t1 = float(t[0]), float(t[-1])
        if qd is None:
            self.kind = "clamped cubic"
            self.spline = CubicSpline(t, q, axis=0, bc_type="clamped")
        else:
            qd, qdd = (np.asarray(a, dtype=float).reshape(q.shape) for a in (qd, qdd))
            if not (np.all(np.isfinite(qd)) and np.all(np.isfinite(qdd))):
                raise ParameterError("spline reference: expected finite velocities and accelerations")
            self.kind = "quintic Hermite"
            self.spline = BPoly.from_derivatives(t, np.stack([q, qd, qdd], axis=1))
        self._d1, self._d2 = self.spline.derivative(1), self.spline.derivative(2)
        self._first, self._last = np.asarray(self.spline(self.t0)), np.asarray(self.spline(self.t1))

    def __call__(self, t: float) -> ReferenceSample:
        if isinstance(t, bool) or not isinstance(t, (int, float, np.number)) or not math.isfinite(t):
            raise ParameterError.invalid("t", "a finite time [s]", t)
        if t <= self.t0 or t >= self.t1:
            z = np.zeros(self.n)
            return ReferenceSample((self._first if t <= self.t0 else self._last).copy(), z, z.copy())
        return ReferenceSample(np.asarray(self.spline(t)), np.asarray(self._d1(t)), np.asarray(self._d2(t)))

    def samples(self, times: np.ndarray) -> np.ndarray:
        times = np.asarray(times, dtype=float)
        inside = (times > self.t0) & (times < self.t1)
        out = np.zeros((len(times), 3, self.n))
        out[:, 0] = np.where((times <= self.t0)[:, None], self._first, self._last)
        if inside.any():
            ti = times[inside]
            out[inside, 0], out[inside, 1], out[inside, 2] = self.spline(ti), self._d1(ti), self._d2(ti)
        return out


def read_csv_reference(path: str | Path, joint_names: list[str], lower: np.ndarray | None = None,
                       upper: np.ndarray | None = None, velocity: np.ndarray | None = None) -> SplineReference:
    """The :class:`SplineReference` of a CSV file (see the module's text), checked: times increasing, every value
    finite, inside the position limits ``lower``, ``upper`` and the ``velocity`` limits (the samples' own velocities,
    or the spline's at each sample); a :class:`GIDError` names the file, the row and the column otherwise."""
    if not isinstance(path, (str, Path)) or not str(path):
        raise GIDError(f"reference.path: expected the path of a CSV file, got {type(path).__name__}")
    path = Path(path)
    try:
        if not path.is_file():
            raise GIDError(f"{path}: expected a CSV file (a regular file)")
        if path.stat().st_size > MAX_CSV_BYTES:
            raise GIDError(f"{path}: expected a CSV of at most {MAX_CSV_BYTES} bytes")
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise GIDError(f"{path}: expected a readable UTF-8 CSV file ({type(exc).__name__})") from None
    if len(rows) < 3:
        raise GIDError(f"{path}: expected a header and at least 2 rows")
    if len(rows) > MAX_CSV_ROWS:
        raise GIDError(f"{path}: expected at most {MAX_CSV_ROWS} rows")
    header = [h.strip() for h in rows[0]]
    if not header or header[0] != "t":
        raise GIDError(f"{path}: expected the header's first column to be 't' (the time [s])")
    cols: dict[str, dict[str, int]] = {"q": {}, "qd": {}, "qdd": {}}
    for i, h in enumerate(header[1:], start=1):
        kind, name = "q", h
        for k in ("qdd", "qd", "q"):
            if h.startswith(k + "[") and h.endswith("]"):
                kind, name = k, h[len(k) + 1 : -1]
                break
        if name not in joint_names:
            raise GIDError(f"{path}: column {i + 1} ({h!r}): expected a joint of the model ({', '.join(joint_names)}),"
                           " as NAME, q[NAME], qd[NAME] or qdd[NAME]")  # fmt: skip
        if name in cols[kind]:
            raise GIDError(f"{path}: column {i + 1} ({h!r}): the joint's {kind} a second time")
        cols[kind][name] = i
    missing = [j for j in joint_names if j not in cols["q"]]
    if missing:
        raise GIDError(f"{path}: expected a column for every joint; missing {', '.join(missing)}")
    derivs = [k for k in ("qd", "qdd") if cols[k]]
    for k in derivs:
        lacking = [j for j in joint_names if j not in cols[k]]
        if lacking:
            raise GIDError(f"{path}: expected {k}[NAME] for every joint once one is given; missing {lacking[0]}")
    data = np.empty((len(rows) - 1, len(header)))
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise GIDError(f"{path}: row {r}: expected {len(header)} values, got {len(row)}")
        for c, v in enumerate(row):
            try:
                x = float(v)
            except ValueError:
                x = math.nan
            if not math.isfinite(x):
                raise GIDError(f"{path}: row {r}, column {header[c]!r}: expected a finite number")
            data[r - 2, c] = x
    t = data[:, 0]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        raise GIDError(f"{path}: row {int(bad[0]) + 3}: expected times increasing (t = {t[bad[0] + 1]:g} after "
                       f"{t[bad[0]]:g})")  # fmt: skip
    close = np.nonzero(np.diff(t) < MIN_DT)[0]
    if close.size:
        raise GIDError(f"{path}: row {int(close[0]) + 3}: expected a time at least {MIN_DT:g} s (limits.MIN_DT) after "
                       f"the row before, got {t[close[0] + 1] - t[close[0]]:.3g} s")  # fmt: skip
    q = data[:, [cols["q"][j] for j in joint_names]]
    qd = data[:, [cols["qd"][j] for j in joint_names]] if cols["qd"] else None
    qdd = data[:, [cols["qdd"][j] for j in joint_names]] if cols["qdd"] else None
    for limit, side in ((lower, "lower"), (upper, "upper")):
        if limit is None:
            continue
        out = (q < limit - 1e-12) if side == "lower" else (q > limit + 1e-12)
        if out.any():
            r, j = (int(x[0]) for x in np.nonzero(out))
            raise GIDError(f"{path}: row {r + 2}, column {joint_names[j]!r}: {q[r, j]:.6g} is past the URDF's {side} "
                           f"limit {limit[j]:.6g}")  # fmt: skip
    try:
        ref = SplineReference(t, q, qd, qdd)
    except ParameterError as exc:
        raise GIDError(f"{path}: {exc}") from None
    with np.errstate(all="ignore"):
        s = ref.samples(t)
    if not np.all(np.isfinite(s)):  # a spline that overflows between its rows (NaN compares false to any limit)
        r, j = (int(x[0]) for x in np.nonzero(~np.all(np.isfinite(s), axis=1)))
        raise GIDError(f"{path}: row {r + 2}, column {joint_names[j]!r}: expected a trajectory whose spline is finite "
                       "(its velocity or acceleration overflows there)")  # fmt: skip
    if velocity is not None:
        v = qd if qd is not None else s[:, 1]
        fast = ~(np.abs(v) <= np.asarray(velocity) * (1 + 1e-9))
        if fast.any():
            r, j = (int(x[0]) for x in np.nonzero(fast))
            raise GIDError(f"{path}: row {r + 2}, column {joint_names[j]!r}: velocity {v[r, j]:.4g} is past the URDF's "
                           f"limit {velocity[j]:.4g}")  # fmt: skip
    return ref


__all__ = ["MAX_CSV_BYTES", "MAX_CSV_ROWS", "SplineReference", "read_csv_reference"]
