"""The protocol of a secondary objective, and what each is given at a tick.

An objective proposes a joint acceleration a_obj [rad/s^2 or m/s^2] for the null-control; the
controller sums them (each already weighted) and projects the sum by the orthogonal N_k = I - J^+ J
(:func:`gid_pin.control.task.law.kinematic_nullprojector`), the self-motion damping by N = I - J_#
J: they then move neither the task frame nor phi.  A potential V(q) proposes a_obj = -k grad V
(descent), or +k grad w for a measure w to raise; ``value`` is the measure itself, for the plots and
the tests.  A new objective is one file with ``name``, ``value`` and ``acceleration`` (and
``gradient`` where it is a potential), and a line in
:data:`gid_pin.control.task.objectives.OBJECTIVES`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ....dynamics.model import RobotModel


@dataclass
class ObjectiveContext:
    """The state of one tick, as the objectives see it."""

    robot: RobotModel
    fid: int  #: the task frame's Pinocchio index
    q: np.ndarray  #: configuration (nq)
    x: np.ndarray  #: joint coordinates (nv) [rad or m]
    u: np.ndarray  #: joint velocity (nv)
    J: np.ndarray  #: the task frame's linear Jacobian (3 x nv)
    M: np.ndarray  #: the inertia matrix (nv x nv)


class Objective(Protocol):
    name: str

    def value(self, ctx: ObjectiveContext) -> float: ...

    def acceleration(self, ctx: ObjectiveContext) -> np.ndarray: ...


__all__ = ["Objective", "ObjectiveContext"]
