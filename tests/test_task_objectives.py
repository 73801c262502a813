"""The secondary objectives (gid_pin/control/task/objectives/): each gradient against finite differences of its
potential or measure."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.control.task.objectives import (
    Damping,
    GravityTorque,
    JointLimits,
    Manipulability,
    ObjectiveContext,
    Posture,
)
from gid_pin.dynamics.frames import frame_id, frame_state


@pytest.fixture(scope="module")
def panda():
    return load_model(gp.find_robot("panda").urdf, load_config(ROOT / "configs" / "panda.yaml"))


def _ctx(robot, x, u=None):
    fid = frame_id(robot, "panda_hand")
    q = robot.configuration(x)
    u = np.zeros(robot.nv) if u is None else u
    return ObjectiveContext(robot, fid, q, x, u, frame_state(robot, fid, q, u).J, robot.mass_matrix(q))


def _fd_gradient(f, x, h=1e-6):
    g = np.zeros(x.size)
    for i in range(x.size):
        e = np.zeros(x.size)
        e[i] = h
        g[i] = (f(x + e) - f(x - e)) / (2 * h)
    return g


X0 = np.array([0.1, -0.4, 0.2, -1.9, 0.3, 1.7, 0.6])


def test_the_posture_gradient(panda):
    o = Posture(X0 + 0.2, 10.0)
    ctx = _ctx(panda, X0)
    np.testing.assert_allclose(o.gradient(ctx), _fd_gradient(o.potential, X0), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(o.acceleration(ctx), -10.0 * o.gradient(ctx))


def test_the_joint_limit_barrier_gradient_near_a_limit(panda):
    """Joints 2 and 4 within the activation distance of a limit (one lower, one upper), the others outside it."""
    lo, hi = panda.position_bounds()
    x = X0.copy()
    x[1] = lo[1] + 0.12
    x[3] = hi[3] - 0.05
    o = JointLimits(lo, hi, weight=1e-3, activation=0.3)
    ctx = _ctx(panda, x)
    g = o.gradient(ctx)
    np.testing.assert_allclose(g, _fd_gradient(o.potential, x, 1e-7), rtol=1e-6, atol=1e-9)
    assert g[1] < 0 and g[3] > 0 and np.count_nonzero(g) == 2  # a descent pushes away from both limits
    assert o.value(ctx) == pytest.approx(0.05)


def test_the_manipulability_gradient(panda):
    o = Manipulability(1.0)

    def w(x):
        return o.value(_ctx(panda, x))

    np.testing.assert_allclose(o.gradient(_ctx(panda, X0)), _fd_gradient(w, X0), rtol=1e-5, atol=1e-8)


def test_the_gravity_torque_gradient(panda):
    o = GravityTorque(1e-3)

    def V(x):
        G = panda.gravity(panda.configuration(x))
        return 0.5 * float(G @ G)

    np.testing.assert_allclose(o.gradient(_ctx(panda, X0)), _fd_gradient(V, X0), rtol=1e-6, atol=1e-6)


def test_the_damping_is_the_kinetic_energy_it_lowers(panda):
    u = np.linspace(-0.3, 0.3, 7)
    ctx = _ctx(panda, X0, u)
    o = Damping(4.0)
    assert o.value(ctx) == pytest.approx(0.5 * u @ panda.mass_matrix(panda.configuration(X0)) @ u)
    np.testing.assert_allclose(o.acceleration(ctx), -4.0 * u)
