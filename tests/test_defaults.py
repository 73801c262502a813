"""Default reference and initial state: inside the URDF's limits, a real initial error."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import RP_URDF

import gid_pin as gp
from gid_pin.config.defaults import default_initial, default_reference, joint_kinds


def _models():
    ur5 = gp.load_urdf(gp.find_robot("ur5").urdf)
    panda = gp.load_urdf(gp.find_robot("panda").urdf, {"panda_finger_joint1": 0, "panda_finger_joint2": 0})
    return {"ur5": ur5, "panda": panda}


MODELS = _models()


@pytest.mark.parametrize("name", sorted(MODELS))
def test_default_reference_stays_inside_position_and_half_velocity_limits(name):
    robot = MODELS[name]
    ref = default_reference(robot)
    lo, hi = robot.position_bounds()
    vmax = robot.velocity_limits()
    t = np.linspace(0.0, 10.0, 2001)  # one period at 0.1 Hz
    q = np.array([ref(ti).q for ti in t])
    qd = np.array([ref(ti).qd for ti in t])
    assert np.all(q >= lo) and np.all(q <= hi)
    assert np.all(np.abs(qd) <= 0.5 * vmax + 1e-12)
    assert np.all(np.ptp(q, axis=0) > 0.1)  # every joint moves


@pytest.mark.parametrize("name", sorted(MODELS))
def test_default_initial_state_is_off_the_reference_inside_the_limits(name):
    robot = MODELS[name]
    x_r = default_reference(robot)(0.0).q
    x0, u0 = default_initial(robot, x_r)
    lo, hi = robot.position_bounds()
    assert np.all(x0 >= lo) and np.all(x0 <= hi)
    assert np.allclose(np.abs(x0 - x_r), 0.2) and np.all(u0 == 0)


def test_a_zero_width_range_counts_as_unbounded():
    robot = gp.load_urdf(gp.find_robot("double_pendulum").urdf)  # its URDF says lower = upper = 0
    lo, hi = robot.position_bounds()
    assert np.all(np.isinf(lo)) and np.all(np.isinf(hi))
    ref = default_reference(robot)
    assert np.all(ref.amplitude > 0)


def test_prismatic_joints_get_metric_defaults():
    rp = gp.load_urdf(RP_URDF)
    assert joint_kinds(rp) == ["revolute", "prismatic"]
    ref = default_reference(rp)
    assert ref.amplitude[1] <= 0.05 + 1e-15
    x0, _ = default_initial(rp, ref(0.0).q)
    assert abs(x0[1] - ref(0.0).q[1]) == pytest.approx(0.02)
