"""Defaults for a config that gives no reference or no initial state: any arm runs out of the box.

The default reference is a per-joint sinusoid about the middle of each joint's range
(the neutral coordinate where the URDF gives no finite range), with an amplitude and a
frequency that keep the reference inside the position limits and below half the
velocity limits.  The default initial state starts every joint a few tenths of a
radian (or a few centimetres) off the reference, towards the middle of its range.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..dynamics.model import RobotModel
from ..reference.trajectories import Sinusoid

#: frequency of the default reference [Hz]
DEFAULT_FREQUENCY = 0.1
#: largest default amplitude: revolute [rad], prismatic [m]
MAX_AMPLITUDE = {"revolute": 0.5, "prismatic": 0.05}
#: default initial offset from the reference: revolute [rad], prismatic [m]
INITIAL_OFFSET = {"revolute": 0.2, "prismatic": 0.02}


def joint_kinds(robot: RobotModel) -> list[str]:
    """``revolute`` or ``prismatic`` for each velocity index (continuous joints count as revolute)."""
    kinds = ["revolute"] * robot.nv
    for jid in range(1, robot.model.njoints):
        j = robot.model.joints[jid]
        kind = j.shortname()  # JointModelPX/PY/PZ, JointModelPrismaticUnaligned; revolute: RX.., RUBX.., Revolute..
        if "Prismatic" in kind or re.fullmatch(r"JointModelP[XYZ]", kind):
            kinds[j.idx_v] = "prismatic"
    return kinds


def default_reference(robot: RobotModel, frequency: float = DEFAULT_FREQUENCY) -> Sinusoid:
    """q_r(t) = c + a sin(2 pi f t + phase), inside the URDF's position limits and half its velocity limits.

    c is the middle of the joint's range (neutral where the range is not finite); a is the
    smallest of a quarter of the range, :data:`MAX_AMPLITUDE`, and the amplitude whose peak
    velocity 2 pi f a is half the velocity limit.  Phases are staggered so the joints do not
    move in lockstep.
    """
    lo, hi = robot.position_bounds()
    neutral = robot.coordinates(robot.neutral)
    vel = robot.velocity_limits()
    kinds = joint_kinds(robot)
    bounded = np.isfinite(lo) & np.isfinite(hi)
    lo_b, hi_b = np.where(bounded, lo, 0.0), np.where(bounded, hi, 0.0)
    offset = np.where(bounded, 0.5 * (lo_b + hi_b), neutral)
    cap = np.array([MAX_AMPLITUDE[k] for k in kinds])
    amplitude = np.minimum(cap, np.where(bounded, 0.25 * (hi_b - lo_b), np.inf))
    amplitude = np.minimum(amplitude, 0.5 * vel / (2 * math.pi * frequency))
    phase = np.arange(robot.nv) * (2 * math.pi / max(robot.nv, 1))
    return Sinusoid(offset, amplitude, np.full(robot.nv, frequency), phase)


def default_initial(robot: RobotModel, x_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint coordinates x0 = x_r +- :data:`INITIAL_OFFSET` (towards the middle of the range), u0 = 0.

    x_r: the reference's joint coordinates at t0 [rad or m].
    """
    lo, hi = robot.position_bounds()
    x_r = np.asarray(x_r, dtype=float)
    kinds = joint_kinds(robot)
    step = np.array([INITIAL_OFFSET[k] for k in kinds])
    bounded = np.isfinite(lo) & np.isfinite(hi)
    lo_b, hi_b = np.where(bounded, lo, 0.0), np.where(bounded, hi, 0.0)
    middle = np.where(bounded, 0.5 * (lo_b + hi_b), x_r + 1.0)
    sign = np.where(middle >= x_r, 1.0, -1.0)
    step = np.where(bounded, np.minimum(step, 0.25 * (hi_b - lo_b)), step)
    return x_r + sign * step, np.zeros(robot.nv)


__all__ = ["default_initial", "default_reference", "joint_kinds"]
