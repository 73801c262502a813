"""The task-space GID controller (gid_pin/control/task/controller.py) on the Panda: a circle tracked from 5 cm off,
the objectives not costing the task, and improving their measures."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0, panda_circle

from gid_pin.control.task.controller import TaskParameters, TaskSpaceGIDController
from gid_pin.control.task.objectives import JointLimits, Manipulability, Posture
from gid_pin.control.task.objectives.manipulability import manipulability
from gid_pin.dynamics.frames import frame_id, frame_state
from gid_pin.errors import ParameterError
from gid_pin.sim.plants import PinocchioPlant, PlantSpec

FRAME, X0 = PANDA_FRAME, list(PANDA_X0)
_circle = panda_circle


def _run(robot, objectives=(), duration=5.0, dt=1e-3):
    ctl = TaskSpaceGIDController(robot, FRAME, _circle(robot), TaskParameters(), objectives)
    plant = PinocchioPlant(robot, PlantSpec(plant_dt=dt))
    q, u = robot.configuration(X0), np.zeros(robot.nv)
    plant.reset(q, u)
    ctl.reset(0.0, q, u)
    e, qs = [], []
    for k in range(int(round(duration / dt))):
        F = ctl.step(k * dt, q, u, dt)
        e.append(np.linalg.norm(ctl.last.e_x))
        plant.advance(F, dt)
        q, u = plant.q, plant.u
        qs.append(q.copy())
    t = dt * np.arange(len(e))
    return t, np.array(e), np.array(qs)


@pytest.fixture(scope="module")
def runs(panda):
    lo, hi = panda.position_bounds()
    plain = _run(panda)
    posture = _run(panda, [Posture(np.array(X0) + np.array([0.3, 0, -0.3, 0, 0.3, 0, 0]), 10.0)])
    every = _run(panda, [Posture(np.array(X0), 10.0), JointLimits(lo, hi), Manipulability()])
    return plain, posture, every


def test_the_circle_is_tracked_within_the_target(runs):
    """Sampled at 1 kHz (Pinocchio plant): the tail max |e_x| over the last 2 s of 5 s is within the issue's 5e-4 m
    (measured 3.6e-5 over the last 5 s of a 10 s run)."""
    t, e, _ = runs[0]
    assert e[0] == pytest.approx(0.05, rel=1e-6)
    assert np.max(e[t >= 3.0]) < 5e-4, np.max(e[t >= 3.0])


def test_the_objectives_do_not_cost_the_task(runs):
    """Every objective on (posture, joint limits, manipulability): the tail error at most 1.2 x the run without."""
    (t, e0, _), _, (_, e1, _) = runs
    tail = t >= 3.0
    assert np.max(e1[tail]) <= 1.2 * np.max(e0[tail]), (np.max(e1[tail]), np.max(e0[tail]))


def test_posture_and_manipulability_improve_their_measures(panda, runs):
    """Over the last 2 s: the posture objective brings the mean distance to its nominal posture below 0.8 x that of
    the run without objectives, and the run with every objective has a larger mean sqrt(det J J^T) than the run
    without."""
    (t, _, q0), (_, _, q1), (_, _, q2) = runs
    nominal = np.array(X0) + np.array([0.3, 0, -0.3, 0, 0.3, 0, 0])
    tail = t >= 3.0

    def dist(qs):
        return np.mean([np.linalg.norm(panda.coordinates(q) - nominal) for q in qs[tail]])

    assert dist(q1) < 0.8 * dist(q0), (dist(q1), dist(q0))
    fid = frame_id(panda, FRAME)
    w = [np.mean([manipulability(frame_state(panda, fid, q, np.zeros(7)).J) for q in qs[tail]]) for qs in (q0, q2)]
    assert w[1] > w[0], w


def test_an_unknown_frame_is_a_one_line_error(panda):
    with pytest.raises(ParameterError, match=r"task.frame: expected a link of .*panda_hand.*got 'hand'"):
        TaskSpaceGIDController(panda, "hand", _circle(panda))


def _continuous(robot, objectives, duration, dt=1e-3, scaling="none"):
    """The law at every RK4 stage on the model itself (the continuous mode): phi(t) and the realisation factor."""
    # the floor of the measurement in the docstrings (rho_0 = 1e-10, the default then)
    ctl = TaskSpaceGIDController(robot, FRAME, _circle(robot), TaskParameters(scaling=scaling, rho_0=1e-10),
                                 objectives)  # fmt: skip
    q, u = robot.configuration(X0), np.zeros(robot.nv)

    def f(t, q_, u_):
        return u_, robot.forward_dynamics(q_, u_, ctl(t, q_, u_).F)

    phi, real = [], []
    for k in range(int(round(duration / dt))):
        t = k * dt
        s = ctl(t, q, u)
        phi.append(s.phi)
        real.append(s.realisation)
        k1 = f(t, q, u)
        k2 = f(t + dt / 2, robot.integrate(q, 0.5 * dt * k1[0]), u + 0.5 * dt * k1[1])
        k3 = f(t + dt / 2, robot.integrate(q, 0.5 * dt * k2[0]), u + 0.5 * dt * k2[1])
        k4 = f(t + dt, robot.integrate(q, dt * k3[0]), u + dt * k3[1])
        q = robot.integrate(q, dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]))
        u = u + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return np.array(phi), np.array(real)


def test_the_objectives_do_not_reach_phi_where_the_servo_constraint_is_realised(panda):
    """Continuous mode, 1 s: with every objective on, phi(t) matches the run without them to 1e-9 (absolute, phi
    starts at 2.5e-3 m^2) wherever both runs realise (10) (A A_s^+ >= 0.999: measured until t = 0.91 s, where
    |e_x| = 6.5e-4 m; the largest difference there 9.4e-12), and phi decays by 4 orders in that second."""
    lo, hi = panda.position_bounds()
    nominal = np.array(X0) + np.array([0.3, 0, -0.3, 0, 0.3, 0, 0])
    phi0, r0 = _continuous(panda, [], 1.0)
    phi1, r1 = _continuous(panda, [Posture(nominal, 10.0), JointLimits(lo, hi), Manipulability()], 1.0)
    realised = (r0 >= 0.999) & (r1 >= 0.999)
    assert realised.mean() > 0.9, realised.mean()
    assert np.max(np.abs(phi1 - phi0)[realised]) < 1e-9, np.max(np.abs(phi1 - phi0)[realised])
    assert phi0[0] == pytest.approx(2.5e-3, rel=1e-6)
    assert phi0[-1] < 1e-4 * phi0[0] and np.all(np.isfinite(phi0)), phi0[-1]


def test_the_joint_limit_objective_keeps_a_driven_joint_inside(panda):
    """A posture objective whose nominal puts joint 7 0.5 rad beyond its upper limit (a pure self-motion: the hand's
    origin is on its axis) drives it through the limit (the Pinocchio plant does not stop it: measured -0.58 rad);
    with the joint-limit barrier (default weight) every joint stays 0.1 rad inside its limits (measured 0.142), and
    the circle is still tracked within the target."""
    lo, hi = panda.position_bounds()
    nominal = np.array(X0)
    nominal[6] = hi[6] + 0.5
    margins = {}
    for with_limits in (False, True):
        objectives = [Posture(nominal, 10.0)] + ([JointLimits(lo, hi)] if with_limits else [])
        t, e, qs = _run(panda, objectives, duration=5.0)
        x = np.array([panda.coordinates(q) for q in qs])
        margins[with_limits] = float(np.min(np.minimum(x - lo, hi - x)))
        if with_limits:
            assert np.max(e[t >= 3.0]) < 5e-4, np.max(e[t >= 3.0])
    assert margins[False] < 0.0 and margins[True] >= 0.1, margins


def test_the_joint_limit_objective_keeps_the_ur5s_wrist_inside():
    """The UR5 (3 joints left to the objectives): a posture whose nominal puts wrist 3 0.5 rad beyond its limit (2 pi;
    tool0's origin is on its axis) drives it through (measured -0.52 rad over 5 s); with the barrier every joint
    stays 0.1 rad inside (measured 0.107), and the circle is tracked within the target (1.8e-5 m either way)."""
    import gid_pin as gp
    from gid_pin.dynamics.frames import frame_position
    from gid_pin.dynamics.model import load_urdf
    from gid_pin.sim.loop import simulate_sampled
    from gid_pin.sim.options import SimulationOptions

    ur5 = load_urdf(gp.find_robot("ur5").urdf)
    x0 = np.array([0.1, -1.0, 1.5, -1.5, -1.5, 0.1])
    start = frame_position(ur5, frame_id(ur5, "tool0"), ur5.configuration(x0))
    circle = gp.Circle(start + np.array([0.0, 0.1, 0.05]), 0.1, 0.2, normal=(1, 0, 0))
    lo, hi = ur5.position_bounds()
    nominal = x0.copy()
    nominal[5] = hi[5] + 0.5
    margins = {}
    for with_limits in (False, True):
        objectives = [Posture(nominal, 10.0)] + ([JointLimits(lo, hi)] if with_limits else [])
        ctl = TaskSpaceGIDController(ur5, "tool0", circle, TaskParameters(), objectives)
        res = simulate_sampled(ctl, PinocchioPlant(ur5, PlantSpec(plant_dt=1e-3)), ur5.configuration(x0),
                               np.zeros(6), SimulationOptions(duration=5.0))  # fmt: skip
        assert res.status == "ok" and res.tail_max(2.0) < 5e-4
        margins[with_limits] = float(np.min(res.margin))
    assert margins[False] < 0.0 and margins[True] >= 0.1, margins
