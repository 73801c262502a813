"""The ``controller:`` section: which controller (``type``), the law's parameters and readings, the baselines' gains,
the watchdog, and the compensation's keys (read by :mod:`.compensation`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..control.baselines import CONTROLLER_TYPES, ComputedTorqueController, PDGravityController, default_gains
from ..control.controller import READINGS, GIDController, GIDParameters
from ..control.watchdog import Watchdog
from ..dynamics.model import RobotModel
from ..errors import ParameterError
from ..reference.trajectories import Reference
from . import compensation
from .base import ConfigData, is_task

KEYS = ("type", "a1", "a2", "Q", "gamma", "p", "beta", "delta", *READINGS, "guard", "rho_0", "kappa", "epsilon", "kp",
        "kd", "watchdog_force_factor", "watchdog_error_bound", *compensation.KEYS)  # fmt: skip


def parameters(cfg: ConfigData, n: int | None) -> GIDParameters:
    """The joint-space law's parameters; Q is checked for size once n is known.

    The values are parsed here (numbers or constant expressions); what they must satisfy is
    checked by :class:`GIDParameters` itself, and its :class:`ParameterError` is reported
    under the config's key.
    """
    c = cfg.section("controller")
    key = "controller."
    kw: dict[str, Any] = {}
    for name in ("a1", "a2", "gamma", "p", "beta", "delta", "rho_0", "kappa", "epsilon"):
        if name in c:
            kw[name] = cfg.number(c[name], key + name)
    for name in ("guard", *READINGS):
        if name in c:
            kw[name] = c[name]
    if "Q" not in c and c.get("type", "gid") != "gid":
        c = {**c, "Q": 1.0}  # a baseline does not use Q
    if "Q" not in c:
        raise cfg.error(key + "Q", "a number (Q = number * I) or an n x n symmetric positive definite matrix")
    kw["Q"] = q_matrix(cfg, c["Q"], n)
    try:
        return GIDParameters(**kw)
    except ParameterError as exc:
        if exc.key is None:
            raise
        raise cfg.error(key + exc.key, exc.expected or "", c.get(exc.key)) from None


def q_matrix(cfg: ConfigData, v: object, n: int | None) -> np.ndarray:
    """controller.Q: a number (Q = number * I) or a square matrix (n x n once n is known)."""
    key = "controller.Q"
    if isinstance(v, (int, float, str)) and not isinstance(v, bool):
        return cfg.number(v, key, positive=True) * np.eye(n or 1)
    rows = v if isinstance(v, list) else None
    if not rows or not all(isinstance(r, list) and len(r) == len(rows) for r in rows):
        raise cfg.error(key, "a number > 0 or a square matrix (list of rows)", v)
    Q = np.array([[cfg.number(x, f"{key}[{i}][{j}]") for j, x in enumerate(r)] for i, r in enumerate(rows)])
    if n is not None and Q.shape != (n, n):
        raise cfg.error(key, f"a {n}x{n} matrix (the model has {n} joints)", f"{Q.shape[0]}x{Q.shape[1]}")
    return Q


def controller_type(cfg: ConfigData) -> str:
    """controller.type (a task config's is checked by :func:`gid_pin.config.task.check`)."""
    kind = cfg.section("controller").get("type", "gid")
    if is_task(cfg):
        return kind
    if kind not in CONTROLLER_TYPES:
        raise cfg.error("controller.type", f"one of {', '.join(CONTROLLER_TYPES)}", kind)
    return kind


def watchdog(cfg: ConfigData) -> Watchdog:
    """The watchdog of step() from controller.watchdog_force_factor / watchdog_error_bound (inf disables)."""
    c = cfg.section("controller")
    kw = {}
    for name, key in (("force_factor", "watchdog_force_factor"), ("error_bound", "watchdog_error_bound")):
        if key in c:
            v = c[key]
            if isinstance(v, str) and v.strip() in ("inf", ".inf"):
                kw[name] = math.inf
            elif isinstance(v, float) and math.isinf(v) and v > 0:
                kw[name] = math.inf
            else:
                kw[name] = cfg.number(v, f"controller.{key}", positive=True)
    return Watchdog(**kw)


def joint_controller(cfg: ConfigData, robot: RobotModel, reference: Reference, params: GIDParameters,
                     q0: np.ndarray):  # fmt: skip
    """The joint-space controller of controller.type: the GID, or a baseline at the GID's bandwidth (its kp, kd
    from the config where given), before any compensation."""
    dog = watchdog(cfg)
    kind = controller_type(cfg)
    try:
        if kind == "gid":
            return GIDController(robot, reference, params, watchdog=dog)
        kp, kd = default_gains(kind, robot, params.a1, params.a2, q0)
        c = cfg.section("controller")
        unit = "[1/s^2]" if kind == "computed_torque" else "[N m/rad or N/m]"
        kp = np.array(cfg.per_joint(c["kp"], "controller.kp", robot, unit)) if "kp" in c else kp
        unit = "[1/s]" if kind == "computed_torque" else "[N m s/rad or N s/m]"
        kd = np.array(cfg.per_joint(c["kd"], "controller.kd", robot, unit)) if "kd" in c else kd
        cls = ComputedTorqueController if kind == "computed_torque" else PDGravityController
        return cls(robot, reference, kp, kd, dog)
    except ParameterError as exc:
        raise cfg.error("controller", str(exc)) from None


__all__ = ["KEYS", "controller_type", "joint_controller", "parameters", "q_matrix", "watchdog"]
