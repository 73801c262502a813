"""The task-space law on the compiled core (gid_pin/control/task/native_task.py, src/native/task_law.cpp) against the
Python law: the same TaskStep to 1e-10, tick by tick along a closed loop, for each guard, scaling, objective set and
path; the checks of step() and the fallback to Python."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0, panda_circle

from gid_pin.control import native
from gid_pin.control.task.controller import TaskParameters, TaskSpaceGIDController
from gid_pin.control.task.objectives import Damping, JointLimits, Manipulability, Posture
from gid_pin.control.watchdog import WatchdogError
from gid_pin.errors import GIDError
from gid_pin.reference.task import Hold, Offset, Waypoints
from gid_pin.sim.plants import PinocchioPlant, PlantSpec

pytestmark = pytest.mark.skipif(not native.available(), reason=f"the compiled core is not in use: {native.reason()}")


def _pair(robot, reference, params, objectives):
    fast = TaskSpaceGIDController(robot, PANDA_FRAME, reference, params, objectives)
    slow = TaskSpaceGIDController(robot, PANDA_FRAME, reference, params, objectives, implementation="python")
    return fast, slow


def _compare(robot, fast, slow, steps=600, dt=1e-3, x0=PANDA_X0):
    """Step the Python law along its own loop on the Pinocchio plant; at each tick evaluate the core at the same
    state: the largest relative difference of F, tau, A, A_s, y, qd_r and of B, phi, phi_dot, objective values."""
    assert fast.core is not None and slow.core is None
    plant = PinocchioPlant(robot, PlantSpec(plant_dt=dt))
    q, u = robot.configuration(x0), np.zeros(robot.nv)
    plant.reset(q, u)
    slow.reset(0.0, q, u)
    worst = 0.0
    for k in range(steps):
        t = k * dt
        F = slow.step(t, q, u, dt)
        a, b = fast(t, q, u), slow.last
        for x, y in ((a.F, b.F), (a.tau, b.tau), (a.A, b.A), (a.A_s, b.A_s), (a.y, b.y), (a.qd_r, b.qd_r),
                     (a.x, b.x), (a.e_x, b.e_x), (a.x_r, b.x_r), (a.xd_r, b.xd_r)):  # fmt: skip
            worst = max(worst, float(np.max(np.abs(x - y)) / (1.0 + np.max(np.abs(y)))))
        for x, y in ((a.B, b.B), (a.phi, b.phi), (a.phi_dot, b.phi_dot)):
            worst = max(worst, abs(x - y) / (1.0 + abs(y)))
        assert a.objectives.keys() == b.objectives.keys()
        for name in a.objectives:
            worst = max(worst, abs(a.objectives[name] - b.objectives[name]) / (1.0 + abs(b.objectives[name])))
        plant.advance(F, dt)
        q, u = plant.q, plant.u
    return worst


@pytest.mark.parametrize("guard, scaling", [("feedforward", "none"), ("feedforward", "p_power"), ("none", "none")])
def test_the_core_is_the_python_law_on_the_circle(panda, guard, scaling):
    lo, hi = panda.position_bounds()
    objectives = [Posture(np.array(PANDA_X0) + 0.2), JointLimits(lo, hi), Damping(3.0), Damping(1.0)]
    fast, slow = _pair(panda, panda_circle(panda), TaskParameters(guard=guard, scaling=scaling), objectives)
    assert fast._cxx_path  # the circle is sampled in C++
    assert _compare(panda, fast, slow, steps=400 if guard == "none" else 600) < 1e-10


def test_the_core_is_the_python_law_with_the_barrier_active_and_a_path_sampled_in_python(panda):
    """Joint 4 starts 0.1 rad from its lower limit (inside the barrier's 0.3 rad); the path is minimum-jerk
    waypoints, which Python samples for the core."""
    lo, hi = panda.position_bounds()
    x0 = np.array(PANDA_X0)
    x0[3] = lo[3] + 0.1
    from gid_pin.dynamics.frames import frame_id, frame_position

    start = frame_position(panda, frame_id(panda, PANDA_FRAME), panda.configuration(x0))
    path = Waypoints([start, start + [0.0, 0.1, 0.0], start + [0.0, 0.1, 0.1]], 0.4)
    fast, slow = _pair(panda, path, TaskParameters(W=np.diag([1.0, 2.0, 0.5])), [JointLimits(lo, hi, weight=0.5)])
    assert not fast._cxx_path
    assert _compare(panda, fast, slow, x0=x0) < 1e-10
    assert slow.last.objectives["joint_limits"] < 0.3  # the barrier was active


def test_an_offset_hold_is_sampled_in_cxx(panda):
    hold = Offset(Hold([0.0, 0.0, 0.0]), [0.45, 0.05, 0.6])
    fast, slow = _pair(panda, hold, TaskParameters(), [])
    assert fast._cxx_path
    assert _compare(panda, fast, slow, steps=300) < 1e-10


def test_an_objective_the_core_lacks_keeps_the_python_law(panda):
    ctl = TaskSpaceGIDController(panda, PANDA_FRAME, panda_circle(panda), TaskParameters(), [Manipulability()])
    assert ctl.core is None
    two = TaskSpaceGIDController(panda, PANDA_FRAME, panda_circle(panda), TaskParameters(),
                                 [Posture(np.zeros(7)), Posture(np.ones(7))])  # fmt: skip
    assert two.core is None


def test_the_cores_step_checks_as_the_python_step_does(panda):
    fast, slow = _pair(panda, panda_circle(panda), TaskParameters(), [])
    q, u = panda.configuration(PANDA_X0), np.zeros(7)
    for c in (fast, slow):
        c.reset(0.0, q, u)
    bad = u.copy()
    bad[2] = math.nan
    for c in (fast, slow):
        with pytest.raises(Exception, match="finite"):
            c.step(0.0, q, bad, 1e-3)
    far = panda.configuration(np.array(PANDA_X0) + 1.5)  # the frame far from the path: |e_x| past the bound
    for c in (fast, slow):
        c.watchdog = type(c.watchdog)(error_bound=0.1)
        with pytest.raises(WatchdogError):
            c.step(0.0, far, u, 1e-3)
    with pytest.raises(GIDError):
        fast.step(0.0, q, u, 0.0)  # dt must be > 0
