"""The simulator: the paper's RP run converges, divergence is reported, integrators agree, plant mismatch."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import Q0, RP_CONFIG, RP_URDF, U0

from gid_pin.config.config import load_config
from gid_pin.control.controller import GIDController, GIDParameters
from gid_pin.dynamics.model import load_urdf
from gid_pin.reference.trajectories import ExpressionReference
from gid_pin.sim.continuous import SimulationOptions, simulate


def test_rp_example_tracks_to_1e_3_by_40_s(rp_robot):
    run = load_config(RP_CONFIG).build(rp_robot)
    res = simulate(run.controller, run.q0, run.u0, run.options)
    assert res.status == "ok", res.message
    assert res.final_time == pytest.approx(40.0)
    assert res.e_q_norm[-1] < 1e-3
    assert res.e_q_norm[0] == pytest.approx(np.sqrt(5.7074), rel=1e-4)  # |q0 - q_r(0)|


def test_log_rows_include_start_and_end(rp_controller, rp_robot):
    res = simulate(
        rp_controller(), rp_robot.configuration(Q0), U0, SimulationOptions(duration=0.1055, log_interval=0.01)
    )
    assert res.t[0] == 0.0 and res.t[-1] == pytest.approx(0.1055)
    np.testing.assert_allclose(np.diff(res.t[:-1]), 0.01)
    assert res.steps == 106  # 105 full steps of 1 ms and a last one of 0.5 ms


def test_runaway_state_is_reported_with_its_time(rp_controller, rp_robot):
    # |u_theta| peaks at 2.23 rad/s near t = 1.3 s in the paper's run: a threshold of 2 trips there
    opt = SimulationOptions(duration=2.0, divergence_threshold=2.0)
    res = simulate(rp_controller(), rp_robot.configuration(Q0), U0, opt)
    assert res.status == "diverged"
    assert "runaway u" in res.message and "at t = " in res.message
    assert 0.5 < res.final_time < 1.5
    assert len(res.t) > 1  # what was computed is kept


def test_failing_law_is_reported(rp_robot):
    ref = ExpressionReference(["log(0.5 - t)", "1"])  # undefined from t = 0.5 s on
    ctrl = GIDController(rp_robot, ref, GIDParameters(Q=60 * np.eye(2)))
    res = simulate(ctrl, rp_robot.configuration(Q0), U0, SimulationOptions(duration=1.0))
    assert res.status == "diverged"
    assert "the law failed at t = 0.499" in res.message


def test_adaptive_integrator_agrees_with_rk4(rp_controller, rp_robot):
    q0 = rp_robot.configuration(Q0)
    a = simulate(rp_controller(), q0, U0, SimulationOptions(duration=1.0))
    b = simulate(rp_controller(), q0, U0, SimulationOptions(duration=1.0, integrator="adaptive"))
    assert a.status == b.status == "ok"
    np.testing.assert_allclose(a.t, b.t, atol=1e-12)
    np.testing.assert_allclose(a.q, b.q, atol=1e-6)
    np.testing.assert_allclose(a.u, b.u, atol=1e-5)


def test_plant_can_differ_from_the_controller_model(rp_controller, rp_robot, tmp_path):
    heavy = tmp_path / "rp_heavy.urdf"
    heavy.write_text(RP_URDF.read_text().replace('<mass value="7"/>', '<mass value="8"/>'))
    plant = load_urdf(heavy)
    q0 = rp_robot.configuration(Q0)
    opt = SimulationOptions(duration=1.0)
    matched = simulate(rp_controller(), q0, U0, opt)
    mismatched = simulate(rp_controller(), q0, U0, opt, plant=plant)
    assert mismatched.status == "ok"
    assert np.abs(matched.q[-1] - mismatched.q[-1]).max() > 1e-3
    # same controller forces at t = 0: the difference is the plant's alone
    np.testing.assert_allclose(matched.F[0], mismatched.F[0])


def test_continuous_joints_track_across_the_wrap_at_pi():
    """A continuous joint (nq = 2, nv = 1) crosses +-pi: q wraps, e_q stays small and continuous."""
    from example_robot_data import robots_loader

    robot = load_urdf(robots_loader.ROBOTS["double_pendulum_continuous"]().df_path)
    ref = ExpressionReference(["3 + 0.5*t", "-3 - 0.5*t"])  # crosses +-pi near t = 0.28 s
    ctrl = GIDController(robot, ref, GIDParameters(Q=60 * np.eye(2)))
    res = simulate(ctrl, robot.configuration([2.9, -2.9]), np.zeros(2), SimulationOptions(duration=2.0))
    assert res.status == "ok"
    assert res.q[0, 0] > 2.8 and res.q[-1, 0] < -2.0  # the logged angle wrapped from +pi to -pi
    assert np.abs(np.diff(res.e_q_norm)).max() < 0.01
    assert res.e_q_norm[-1] < res.e_q_norm[0]
