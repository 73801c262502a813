"""The task-space law on the compiled core (``gid_pin._native.TaskCore``, src/native/task_law.cpp).

:class:`TaskSpaceGIDController` evaluates its law here when the core is in use and every objective
is one the core has: at most one :class:`Posture`, at most one :class:`JointLimits`, any number of
:class:`Damping` (their weights summed).  Another objective (manipulability, gravity_torque) keeps
the Python law, one paper object at a time; so does ``implementation="python"``.  The core computes
the same objects in the same order as the Python law: a test checks F to 1e-10 on the Panda circle.
"""

from __future__ import annotations

import numpy as np

from ...reference.task import Circle, Hold, Offset
from .. import native
from .objectives import Damping, JointLimits, Posture

_SCALING = {"p_power": 0, "none": 2}
_GUARD = {"none": 0, "feedforward": 3}


def supported(objectives) -> bool:
    """Can the core evaluate the law with these objectives?"""
    kinds = [type(o) for o in objectives]
    return (native.available() and all(k in (Posture, JointLimits, Damping) for k in kinds)
            and kinds.count(Posture) <= 1 and kinds.count(JointLimits) <= 1)  # fmt: skip


def task_core(robot, fid: int, params, objectives):
    """The ``TaskCore`` of the law with these parameters and objectives (see :func:`supported`)."""
    prm = params
    vec = np.array([prm.a1, prm.a2, prm.p, _SCALING[prm.scaling], prm.rho_0, prm.task_damping, _GUARD[prm.guard],
                    prm.jacobian_damping], dtype=float)  # fmt: skip
    posture = next((o for o in objectives if isinstance(o, Posture)), None)
    limits = next((o for o in objectives if isinstance(o, JointLimits)), None)
    nv = robot.nv
    lower, upper = (limits.lower, limits.upper) if limits is not None else (np.zeros(nv), np.zeros(nv))
    lim = np.array([limits.weight, limits.activation, limits.floor]) if limits is not None else np.zeros(0)
    damping = sum(o.weight for o in objectives if isinstance(o, Damping))
    return native.module().TaskCore(robot.model.saveToString(), int(fid), vec, np.asarray(prm.W, dtype=float),
                                    np.zeros(0) if posture is None else np.asarray(posture.nominal, dtype=float),
                                    0.0 if posture is None else posture.weight, np.asarray(lower, dtype=float),
                                    np.asarray(upper, dtype=float), lim, float(damping))  # fmt: skip


def set_path(core, reference) -> bool:
    """Let the core sample the path where it can (a Circle or a Hold, moved or not by an Offset); True if it does."""
    offset = np.zeros(3)
    ref = reference
    if type(ref) is Offset:
        offset, ref = ref.offset, ref.inner
    zero = np.zeros(3)
    if type(ref) is Circle:
        core.set_reference(1, ref.center + offset, ref.e1, ref.e2, ref.radius, 2.0 * np.pi * ref.frequency, ref.phase)
        return True
    if type(ref) is Hold:
        core.set_reference(2, ref.point + offset, zero, zero, 0.0, 0.0, 0.0)
        return True
    return False


__all__ = ["set_path", "supported", "task_core"]
