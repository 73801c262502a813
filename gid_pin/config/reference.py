"""The ``reference:`` section of a joint-space config: q_r(t) of the paper's RP example, a sinusoid, a quintic or an
expression in t per joint; without it, :func:`gid_pin.config.defaults.default_reference`."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..dynamics.model import RobotModel
from ..errors import ExpressionError
from ..reference.expression import Expression
from ..reference.smooth_start import SmoothStart
from ..reference.trajectories import ExpressionReference, PaperRPReference, Quintic, Reference, Sinusoid
from .base import ConfigData
from .defaults import default_reference

#: each reference type and its keys
REFERENCE_KEYS: dict[str, tuple[str, ...]] = {
    "paper_rp": ("l",),
    "sinusoid": ("offset", "amplitude", "frequency", "phase", "ramp"),
    "quintic": ("start", "goal", "duration", "t0", "ramp"),
    "expression": ("expressions", "ramp"),
    "excitation": ("harmonics", "base_frequency", "seed", "ramp", "margin", "speed_fraction", "coefficients"),
    "csv": ("path", "ramp"),
    "waypoints": ("points", "speed_fraction", "hold"),
}
#: a waypoint's margin inside the URDF's joint limits [rad or m] (the Franka connection stops at 0.05 rad)
WAYPOINT_MARGIN = 0.1
KEYS = ("type",) + tuple(sorted({k for v in REFERENCE_KEYS.values() for k in v}))


def _start(cfg: ConfigData, start: np.ndarray | None, key: str) -> np.ndarray:
    """The run's start for ``key: start``: initial.q, or the robot's pose."""
    if start is None:
        raise cfg.error(key, "initial.q to be given (or a robot's plant, plant.engine: franka) for 'start', the "
                        "joint coordinates the run starts from", "start")  # fmt: skip
    return np.asarray(start, dtype=float)


def _csv(cfg: ConfigData, robot: RobotModel, r: dict) -> Reference:
    """A planner's trajectory from a CSV file (:func:`gid_pin.reference.spline.read_csv_reference`)."""
    from pathlib import Path

    from ..errors import GIDError
    from ..reference.spline import read_csv_reference

    v = r.get("path")
    if not isinstance(v, str) or not v:
        raise cfg.error("reference.path", "a CSV file of joint coordinates (header t, then one column per joint)", v)
    path = Path(v) if Path(v).is_absolute() else cfg.base_dir / v
    if not path.is_file():
        raise cfg.error("reference.path", "an existing CSV file (relative to the config)", v)
    lo, hi = robot.position_bounds()
    try:
        return read_csv_reference(path, robot.joint_names, lo, hi, robot.velocity_limits())
    except GIDError as exc:
        raise cfg.error("reference.path", str(exc).removeprefix(f"{path}: ")) from None


def _excitation(cfg: ConfigData, robot: RobotModel, r: dict, start: np.ndarray | None) -> Reference:
    """An identification's excitation (:func:`gid_pin.reference.excitation.excitation`) about the start (the middle of
    the joint ranges without initial.q), over the run's duration."""
    from ..errors import ParameterError
    from ..reference.excitation import excitation
    from .simulation import options

    lo, hi = robot.position_bounds()
    if start is None:
        start = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (np.nan_to_num(lo) + np.nan_to_num(hi)), 0.0)
    kw = {}
    for name, unit in (("base_frequency", "[Hz]"), ("ramp", "[s]"), ("margin", "[rad or m]"), ("speed_fraction", "")):
        if name in r:
            kw[name] = cfg.number(r[name], f"reference.{name}", positive=True, unit=unit)
    for name in ("harmonics", "seed"):
        if name in r:
            v = r[name]
            if isinstance(v, bool) or not isinstance(v, int) or v < (1 if name == "harmonics" else 0):
                raise cfg.error(f"reference.{name}", "a whole number " + (">= 1" if name == "harmonics" else ">= 0"), v)
            kw[name] = v
    duration = options(cfg).duration
    start = np.asarray(start, dtype=float)
    collides, unchecked = self_collision(robot, start)
    try:
        if "coefficients" in r:
            ref = _given(cfg, robot, r, start, lo, hi, duration, kw, collides)
        else:
            ref = excitation(start, lo, hi, robot.velocity_limits(), duration, **kw, collides=collides)
    except ParameterError as exc:
        raise cfg.error("reference", f"an excitation that fits the run ({exc})") from None
    ref.self_collision = unchecked or "checked"  # what gid-sim identify reports
    return ref


def _given(cfg, robot, r, start, lo, hi, duration, kw, collides) -> Reference:
    """reference.coefficients: {a, b}, n x harmonics each (``gid-sim identify --optimise`` writes them), scaled to
    the limits as a draw is; refused where the arm would touch itself."""
    from ..reference.excitation import fitted, grid_of, limits_room

    c = r["coefficients"]
    n = robot.nv
    if not isinstance(c, dict) or set(c) != {"a", "b"}:
        raise cfg.error("reference.coefficients", f"a mapping {{a, b}} of {n} rows of the harmonics each", c)
    ab = []
    for k in ("a", "b"):
        try:
            m = np.asarray(c[k], dtype=float)
        except (TypeError, ValueError):
            m = None
        if m is None or m.ndim != 2 or m.shape[0] != n or m.shape[1] < 1 or not np.all(np.isfinite(m)):
            raise cfg.error(f"reference.coefficients.{k}", f"{n} rows (one a joint) of finite numbers, one a harmonic",
                            c[k])  # fmt: skip
        ab.append(m)
    if ab[0].shape != ab[1].shape or not np.any(ab[0]) and not np.any(ab[1]):
        raise cfg.error("reference.coefficients", "a and b of the same shape, not all zero", c)
    room, vmax = limits_room(start, lo, hi, robot.velocity_limits(), kw.get("margin", 0.1),
                             kw.get("speed_fraction", 0.4))  # fmt: skip
    grid = grid_of(duration)
    ref = fitted(start, ab[0], ab[1], room, vmax, kw.get("base_frequency", 0.1), duration, kw.get("ramp", 1.0), grid)
    hit = collides(grid, ref.samples(grid)[:, 0]) if collides is not None else None
    if hit is not None:
        raise cfg.error("reference.coefficients", "an excitation along which the arm does not touch itself",
                        f"one that touches: {hit}")  # fmt: skip
    ref.limits = (room, vmax)
    return ref


#: the share of robot.limits.torque_rate a motion's jerk may take (the feedback's own corrections take the rest)
TORQUE_RATE_SHARE = 0.5


def motion_limits(cfg: ConfigData, robot: RobotModel, key: str, fraction: float = 1.0, poses=()):
    """(v_max, a_max, j_max) per joint for a motion Ruckig times: the URDF's velocity limits and robot.limits'
    acceleration and jerk, times ``fraction``; one line naming ``key`` where the URDF or robot.limits lacks one.

    Where robot.limits has a ``torque_rate`` (libfranka's 1000 N m/s), the jerk is also kept where the torque it
    takes, M q_dddot, changes no faster than :data:`TORQUE_RATE_SHARE` of it at the ``poses`` (joint coordinates):
    |tau_dot_j| <= sum_k |M_jk| J for a common jerk bound J, so J <= share x rate_j / sum_k |M_jk| (the FR3's
    published 5000 rad/s^3 would ask 4-15 N m a tick of its first joints)."""
    from .robot import limits

    v = robot.velocity_limits()
    if not np.all(np.isfinite(v) & (v > 0)):
        j = int(np.argmax(~(np.isfinite(v) & (v > 0))))
        raise cfg.error(key, f"a velocity limit for every joint in the URDF ({robot.joint_names[j]} has none)")
    lim = limits(cfg, robot)
    missing = [k for k in ("acceleration", "jerk") if lim.get(k) is None]
    if missing:
        raise cfg.error(key, f"robot.limits.{missing[0]} (the arm's published {' and '.join(missing)} limits, which "
                        "Ruckig keeps the motion within; configs/fr3.yaml has the FR3's)")  # fmt: skip
    jerk = fraction * np.asarray(lim["jerk"])
    if lim.get("torque_rate") is not None:
        rate = np.asarray(lim["torque_rate"])
        for x in poses:
            M = np.abs(robot.mass_matrix(robot.configuration(np.asarray(x, dtype=float))))
            jerk = np.minimum(jerk, TORQUE_RATE_SHARE * np.min(rate / M.sum(axis=1)))
    return fraction * v, fraction * np.asarray(lim["acceleration"]), jerk


def _waypoints(cfg: ConfigData, robot: RobotModel, r: dict, start: np.ndarray | None) -> Reference:
    """Joint goals (:class:`gid_pin.reference.waypoints.JointWaypoints`) from the run's start, each within the joint
    limits by :data:`WAYPOINT_MARGIN`, the path checked against self-collision before the arm moves."""
    from ..errors import ParameterError
    from ..reference.waypoints import JointWaypoints

    n = robot.nv
    pts = r.get("points")
    if not isinstance(pts, list) or not pts:
        raise cfg.error("reference.points", f"a list of joint goals, each {n} coordinates [rad or m]", pts)
    goals = [np.array(cfg.vector(p, f"reference.points[{i}]", n, robot, unit="[rad or m]")) for i, p in enumerate(pts)]
    lo, hi = robot.position_bounds()
    for i, g in enumerate(goals):
        out = (g < lo + WAYPOINT_MARGIN) | (g > hi - WAYPOINT_MARGIN)
        if out.any():
            j = int(np.argmax(out))
            raise cfg.error(f"reference.points[{i}]", f"{robot.joint_names[j]} within its limits [{lo[j]:.4g}, "
                            f"{hi[j]:.4g}] by {WAYPOINT_MARGIN:g}", float(g[j]))  # fmt: skip
    s = cfg.number(r.get("speed_fraction", 0.2), "reference.speed_fraction", positive=True)
    if s > 1.0:
        raise cfg.error("reference.speed_fraction", "a fraction of the limits in (0, 1]", r["speed_fraction"])
    hold = cfg.number(r.get("hold", 0.5), "reference.hold", nonneg=True, unit="[s]")
    if start is None:
        raise cfg.error("reference.points", "initial.q (or a robot's plant) to start the motion from: the waypoints "
                        "begin where the arm is")  # fmt: skip
    v, a, j = motion_limits(cfg, robot, "reference", s, [start, *goals])
    try:
        ref = JointWaypoints(start, goals, v, a, j, hold)
    except ParameterError as exc:
        raise cfg.error("reference", f"waypoints Ruckig can time ({exc})") from None
    collides, unchecked = self_collision(robot, np.asarray(start, dtype=float))
    if collides is not None:
        grid = np.arange(0.0, ref.duration + 1e-9, 0.01)
        hit = collides(grid, ref.samples(grid)[:, 0])
        if hit is not None:
            raise cfg.error("reference.points", "goals the arm reaches without touching itself",
                            hint=f"the path touches: {hit}")  # fmt: skip
    ref.self_collision = unchecked or "checked"
    ref.speed_fraction = s
    return ref


def self_collision(robot: RobotModel, start: np.ndarray):
    """(a function of times and joint coordinates saying where they make the arm touch itself, None) from the
    URDF's collision geometry (:mod:`gid_pin.dynamics.collision`), or (None, why it is not checked)."""
    from ..dynamics.collision import SelfCollision

    try:
        check = SelfCollision(robot, start)
    except ValueError as exc:
        return None, f"not checked: {exc}"

    def collides(times, xs):
        hit = check.first(xs)
        return None if hit is None else f"{hit.describe()} at t = {times[hit.index]:.3f} s"

    return collides, None


def reference(cfg: ConfigData, robot: RobotModel, start: np.ndarray | None = None) -> Reference:
    """The reference of the config, or :func:`gid_pin.config.defaults.default_reference` when it has none; with
    ``reference.ramp`` [s] begun at rest (:class:`gid_pin.reference.smooth_start.SmoothStart`).

    ``start``: the joint coordinates the run starts from (initial.q, or the robot's where it is one), which a
    sinusoid's ``offset: start`` and a quintic's ``start: start`` name."""
    ref = _reference(cfg, robot, start)
    r = cfg.data.get("reference")
    if isinstance(r, Mapping) and "ramp" in r and r.get("type") != "excitation":
        return SmoothStart(ref, cfg.number(r["ramp"], "reference.ramp", positive=True, unit="[s]"))
    return ref


def _reference(cfg: ConfigData, robot: RobotModel, start: np.ndarray | None = None) -> Reference:
    if "reference" not in cfg.data or cfg.data["reference"] is None:
        return default_reference(robot)
    r = cfg.section("reference")
    n = robot.nv
    kind = r.get("type")
    if not isinstance(kind, str) or kind not in REFERENCE_KEYS:
        raise cfg.error("reference.type", f"one of {', '.join(REFERENCE_KEYS)}", kind)
    for k in r:
        if k != "type" and k not in REFERENCE_KEYS[kind]:
            raise cfg.error(f"reference.{k}", f"a key of a {kind} reference ({', '.join(REFERENCE_KEYS[kind])})")
    if kind == "paper_rp":
        if n != 2:
            raise cfg.error(
                "reference.type", f"paper_rp only for a 2-joint RP arm; the model has {n} joints", kind
            )
        return PaperRPReference(cfg.number(r.get("l", 1.0), "reference.l", positive=True, unit="[m]"))
    if kind == "excitation":
        return _excitation(cfg, robot, r, start)
    if kind == "csv":
        return _csv(cfg, robot, r)
    if kind == "waypoints":
        return _waypoints(cfg, robot, r, start)
    if kind == "sinusoid":

        def vec(name, default, **kw):
            v = r.get(name, default)
            if v == "start" and name == "offset":
                return list(_start(cfg, start, "reference.offset"))
            if isinstance(v, (int, float, str)) and not isinstance(v, bool):
                return [cfg.number(v, f"reference.{name}", **kw)] * n
            return cfg.vector(v, f"reference.{name}", n, robot, **kw)

        return Sinusoid(
            vec("offset", 0.0), vec("amplitude", 0.0), vec("frequency", 0.0, nonneg=True), vec("phase", 0.0)
        )
    if kind == "quintic":
        for k in ("start", "goal", "duration"):
            if k not in r:
                raise cfg.error(f"reference.{k}", "this key for a quintic reference")
        return Quintic(
            cfg.vector(r["start"], "reference.start", n, robot),
            cfg.vector(r["goal"], "reference.goal", n, robot),
            cfg.number(r["duration"], "reference.duration", positive=True, unit="[s]"),
            cfg.number(r.get("t0", 0.0), "reference.t0", unit="[s]"),
        )
    exprs = r.get("expressions")
    if isinstance(exprs, Mapping):
        names = robot.joint_names
        for k in exprs:
            if k not in names:
                raise cfg.error(f"reference.expressions.{k}", f"a joint of the model ({', '.join(names)})")
        missing = [k for k in names if k not in exprs]
        if missing:
            raise cfg.error(
                "reference.expressions", f"an expression for every joint; missing {', '.join(missing)}"
            )
        items = [(f"reference.expressions.{k}", exprs[k]) for k in names]
    elif isinstance(exprs, list) and len(exprs) == n:
        items = [(f"reference.expressions[{i}]", e) for i, e in enumerate(exprs)]
    else:
        raise cfg.error(
            "reference.expressions", f"a list of {n} expressions in t or a mapping joint -> expression", exprs
        )
    texts = []
    for key, e in items:
        text = str(e) if isinstance(e, (int, float)) and not isinstance(e, bool) else e
        try:
            ex = Expression(text)
            ok = all(math.isfinite(f(0.0)) for f in (ex, ex.d1, ex.d2))
        except (ExpressionError, ValueError, ZeroDivisionError, OverflowError) as exc:
            raise cfg.error(key, "an expression in t such as pi*sin(pi/6*t)", f"{e} ({exc})") from None
        if not ok:
            raise cfg.error(key, "an expression finite at t = 0 with its derivatives", e)
        texts.append(text)
    return ExpressionReference(texts)


__all__ = ["KEYS", "REFERENCE_KEYS", "WAYPOINT_MARGIN", "motion_limits", "reference", "self_collision"]
