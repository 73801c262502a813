"""The ``initial:`` section of a joint-space config: q(0) and u(0); without them, a few tenths off the reference at
t = 0, at rest (:func:`gid_pin.config.defaults.default_initial`).  A task config's start is
:func:`gid_pin.config.task.start`."""

from __future__ import annotations

import warnings

import numpy as np

from ..dynamics.model import RobotModel
from ..errors import ConfigWarning
from .base import ConfigData
from .defaults import default_initial

KEYS = ("q", "u")


def joint_start(cfg: ConfigData, robot: RobotModel, x_r0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(q0, u0): initial.q and initial.u, or the defaults about ``x_r0`` (the reference's joint coordinates at t = 0);
    an initial.q outside the URDF's limits is a warning (the law does not enforce limits)."""
    init = cfg.section("initial")
    n = robot.nv
    x_def, u_def = default_initial(robot, x_r0)
    x0 = cfg.vector(init["q"], "initial.q", n, robot, unit="[rad or m]") if "q" in init else x_def
    u0 = cfg.vector(init["u"], "initial.u", n, robot, unit="[rad/s or m/s]") if "u" in init else u_def
    q0 = robot.configuration(x0)
    if "q" in init:
        lo, hi = robot.position_bounds()
        for name, x, a, b in zip(robot.joint_names, x0, lo, hi, strict=True):
            if not a - 1e-12 <= x <= b + 1e-12:
                warnings.warn(f"{cfg.file}: initial.q: joint {name!r} starts at {x:.6g}, outside its URDF "
                              f"limits [{a:.6g}, {b:.6g}] (the law does not enforce limits)", ConfigWarning,
                              stacklevel=3)  # fmt: skip
    return q0, np.array(u0)


__all__ = ["KEYS", "joint_start"]
