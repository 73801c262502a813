"""Baselines: computed torque and PD + gravity, with the GID controller's API."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import RP_URDF

import gid_pin as gp
from gid_pin.control.baselines import ComputedTorqueController, PDGravityController, bandwidth, default_gains
from gid_pin.reference.trajectories import Sinusoid


@pytest.mark.parametrize("a1, a2, expected", [(7.0, 4.0, (7 - math.sqrt(33)) / 2), (6.0, 8.0, 2.0), (2.0, 4.0, 2.0)])
def test_bandwidth_is_the_slowest_root_of_the_servo_constraint(a1, a2, expected):
    w = bandwidth(a1, a2)
    assert w == pytest.approx(expected)
    if a1 * a1 >= 4 * a2:
        assert w * w - a1 * w + a2 == pytest.approx(0.0, abs=1e-12)  # s = -w is a root of s^2 + a1 s + a2


def test_computed_torque_on_the_exact_model_gives_the_linear_error_dynamics():
    """e'' + K_d e' + K_p e = 0 per joint; from e(0) = e0, e'(0) = 0 (critically damped): e0 (1 + w t) e^{-w t}."""
    robot = gp.load_urdf(RP_URDF)
    ref = Sinusoid(offset=[0.2, 2.0], amplitude=[0.3, 0.4], frequency=0.2)
    w = 2.0
    ctrl = ComputedTorqueController(robot, ref, w * w, 2 * w, None)
    e0 = np.array([0.1, -0.05])
    q0 = robot.configuration(ref(0.0).q + e0)
    res = gp.simulate(ctrl, q0, ref(0.0).qd, gp.SimulationOptions(duration=2.0, dt=1e-3))
    for t in (0.5, 1.0, 2.0):
        expected = e0 * (1 + w * t) * math.exp(-w * t)
        i = int(np.argmin(np.abs(res.t - t)))
        np.testing.assert_allclose(res.e_q[i], expected, atol=1e-8)


def test_pd_gravity_holds_the_arm_at_a_resting_reference():
    robot = gp.load_urdf(RP_URDF)
    ref = Sinusoid(offset=[0.3, 1.5], amplitude=0.0, frequency=0.0)
    q = robot.configuration([0.3, 1.5])
    kp, kd = default_gains("pd_gravity", robot, 7.0, 4.0, q)
    np.testing.assert_allclose(kp, bandwidth(7, 4) ** 2 * np.diag(robot.mass_matrix(q)))
    ctrl = PDGravityController(robot, ref, kp, kd, None)
    ctrl.reset(0.0, q, np.zeros(2))
    np.testing.assert_allclose(ctrl.step(0.0, q, np.zeros(2), 1e-3), robot.gravity(q), atol=1e-12)


def test_baselines_share_the_step_api_and_refuse_bad_use():
    robot = gp.load_urdf(RP_URDF)
    ref = Sinusoid(offset=[0.3, 1.5], amplitude=0.1, frequency=0.5)
    for cls in (ComputedTorqueController, PDGravityController):
        ctrl = cls(robot, ref, 4.0, 4.0, None)
        with pytest.raises(gp.GIDError, match="reset"):
            ctrl.step(0.0, robot.configuration([0.3, 1.5]), np.zeros(2), 1e-3)
        ctrl.reset(0.0, robot.configuration([0.3, 1.5]), np.zeros(2))
        F = ctrl.step(0.0, robot.configuration([0.3, 1.5]), np.zeros(2), 1e-3)
        assert F.shape == (2,) and ctrl.last.F is F and math.isnan(ctrl.last.realisation)
        with pytest.raises(gp.GIDError, match="dt"):
            ctrl.step(0.0, robot.configuration([0.3, 1.5]), np.zeros(2), 0.0)
    with pytest.raises(gp.GIDError, match="kp"):
        ComputedTorqueController(robot, ref, [1.0, -1.0], 1.0, None)
