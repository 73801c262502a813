"""The watchdog of step(): no runaway torque leaves the controller."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import RP_URDF

import gid_pin as gp
from gid_pin.control.baselines import ComputedTorqueController
from gid_pin.control.watchdog import Watchdog, WatchdogError
from gid_pin.reference.trajectories import Sinusoid


def test_check_names_the_joint_time_and_error():
    dog = Watchdog(force_factor=10.0, error_bound=1.0)
    effort = np.array([100.0, np.inf])
    dog.check(0.5, np.array([999.0, 1e9]), np.array([0.1, 0.1]), effort, ["a", "b"])  # within: no raise
    with pytest.raises(WatchdogError, match=r"t = 0.5 s.*joint 'a' exceeds 10 x its effort limit 100") as exc:
        dog.check(0.5, np.array([1001.0, 0.0]), np.array([0.1, 0.0]), effort, ["a", "b"])
    assert exc.value.joint == "a" and exc.value.t == 0.5 and exc.value.e_q_norm == pytest.approx(0.1)
    with pytest.raises(WatchdogError, match=r"\|e_q\| = 2 exceeds its bound 1"):
        dog.check(0.5, np.zeros(2), np.array([0.0, 2.0]), effort, ["a", "b"])


def test_a_made_up_runaway_is_refused_by_step():
    """Computed torque asked to jump 50 m at once: the command exceeds 10 x the effort limit; step() raises."""
    robot = gp.load_urdf(RP_URDF)
    ref = Sinusoid(offset=[0.3, 1.5], amplitude=0.0, frequency=0.0)
    ctrl = ComputedTorqueController(robot, ref, 1e4, 200.0, Watchdog(error_bound=math.inf))
    q = robot.configuration([0.3, 1.5])
    ctrl.reset(0.0, q, np.zeros(2))
    ctrl.step(0.0, q, np.zeros(2), 1e-3)  # on the reference: fine
    with pytest.raises(WatchdogError, match="watchdog"):
        ctrl.step(0.001, robot.configuration([0.3, 1.5 + 50.0]), np.zeros(2), 1e-3)


def test_the_gid_controller_has_the_default_watchdog(rp_controller):
    ctrl = rp_controller()
    assert ctrl.watchdog == Watchdog(10.0, 10.0)
    robot = ctrl.robot
    ctrl.reset(0.0, robot.configuration([0.0, 2.0]), np.zeros(2))
    with pytest.raises(WatchdogError, match=r"\|e_q\|"):
        ctrl.step(0.0, robot.configuration([0.0, 20.0]), np.zeros(2), 1e-3)  # 18 m off the reference


@pytest.mark.parametrize("bad", [{"force_factor": 0.0}, {"error_bound": -1.0}, {"force_factor": float("nan")}])
def test_bad_watchdog_is_refused(bad):
    with pytest.raises(gp.GIDError):
        Watchdog(**bad)
