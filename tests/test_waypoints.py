"""Joint goals timed by Ruckig (gid_pin/reference/waypoints.py): the profile within the limits, C^2, each goal
reached at rest and held; the move to a run's start state; the config's checks before the arm moves; the goals
reached by the GID on the FR3's own model."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.errors import GIDError
from gid_pin.reference.trajectories import Sinusoid
from gid_pin.reference.waypoints import JointWaypoints, MoveThenRun

pytest.importorskip("ruckig")

HOME = [0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785]  # franky-sim's home pose (configs/fr3.yaml)
GOALS = [[0.3, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785], [0.3, 0.3, 0.0, -1.8, 0.0, 1.9, 0.785],
         [-0.2, 0.3, 0.3, -1.8, 0.3, 1.9, 0.5], [-0.2, -0.2, 0.3, -2.0, 0.3, 1.6, 0.5], HOME]  # fmt: skip
DT = 1e-3


def _profile(ref, end):
    t = np.arange(0.0, end, DT)
    return t, ref.samples(t)


def test_the_profile_keeps_every_limit_and_reaches_each_goal_at_rest():
    v, a, j = np.linspace(0.5, 1.1, 7), np.linspace(2.0, 3.5, 7), np.linspace(50.0, 90.0, 7)
    ref = JointWaypoints(HOME, GOALS, v, a, j, hold=0.3)
    t, s = _profile(ref, ref.duration + 0.5)
    assert np.all(np.abs(s[:, 1]) <= v * (1 + 1e-9)) and np.all(np.abs(s[:, 2]) <= a * (1 + 1e-9))
    jerk = np.diff(s[:, 2], axis=0) / DT
    assert np.all(np.abs(jerk) <= j * (1 + 1e-6))  # the acceleration is continuous: C^2, jerk-limited
    for goal, tg in zip(GOALS, ref.goal_times, strict=True):
        held = (t >= tg) & (t < tg + ref.hold)
        assert held.any() and np.array_equal(s[held, 0], np.broadcast_to(goal, (held.sum(), 7)))
        assert not np.any(s[held, 1]) and not np.any(s[held, 2])
    # time-optimal under the limits: at least one joint of each motion reaches one of its limits
    assert np.isclose(np.max(np.abs(s[:, 1]) / v), 1.0) or np.isclose(np.max(np.abs(s[:, 2]) / a), 1.0)
    assert ref.duration == pytest.approx(ref.goal_times[-1] + ref.hold)


def test_the_derivatives_are_the_positions_finite_differences():
    ref = JointWaypoints(HOME, GOALS[:2], 1.0, 2.0, 50.0, hold=0.0)
    h = 1e-6
    for t in np.linspace(0.01, ref.duration - 0.01, 37):
        lo, mid, hi = ref(t - h), ref(t), ref(t + h)
        assert np.allclose((hi.q - lo.q) / (2 * h), mid.qd, atol=1e-6)
        assert np.allclose((hi.qd - lo.qd) / (2 * h), mid.qdd, atol=1e-4)


def test_the_move_to_start_ends_in_the_runs_start_state_and_hands_over_to_it():
    run = Sinusoid(HOME, [0.3] * 7, [0.2] * 7, [0.0] * 7)  # starts moving: 0.38 rad/s
    here = np.array(HOME) + [0.4, -0.35, 0.45, 0, 0, 0, 0]
    ref = MoveThenRun(here, run, 1.0, 2.0, 50.0)
    assert np.allclose(ref(0.0).q, here) and not np.any(ref(0.0).qd)
    T = ref.move_time
    for a, b in zip(ref(T), run(0.0), strict=True):  # position, velocity and acceleration: Ruckig's target state
        assert np.allclose(a, b, atol=1e-9)
    for a, b in zip(ref(T + 2.5), run(2.5), strict=True):
        assert np.array_equal(a, b)
    assert ref.phases[0]["t1"] == ref.phases[1]["t0"] == T


def test_limits_ruckig_cannot_keep_are_one_line():
    from gid_pin.errors import ParameterError

    with pytest.raises(ParameterError, match="max_jerk"):
        JointWaypoints(HOME, GOALS, 1.0, 2.0, 0.0)
    with pytest.raises(ParameterError, match="points"):
        JointWaypoints(HOME, [[0.0] * 6], 1.0, 2.0, 50.0)


@pytest.fixture(scope="module")
def fr3():
    return load_model(gp.find_robot("fr3").urdf, load_config(ROOT / "configs" / "fr3.yaml"))


WAYPOINTS = ROOT / "configs" / "fr3_waypoints.yaml"


def test_the_gid_reaches_each_goal_and_tracks_the_motions_on_the_fr3s_model(fr3):
    """configs/fr3_waypoints.yaml on the FR3's own model as its plant (Pinocchio): the joint-space GID with the
    candidate reading of docs/robustness.md (rho_0 1e-12, reference_velocity desired); measured 5.6e-5 rad at most
    during a hold (6.3e-5 with the torque-rate bound on the jerk)."""
    run = load_config(WAYPOINTS).build(fr3)
    ref = run.controller.reference
    assert ref.self_collision == "checked" and ref.duration < run.options.duration
    out = run.simulate()
    assert out.status == "ok", out.message
    assert np.linalg.norm(out.e_q, axis=1).max() <= 1e-3
    for goal, tg in zip(ref.points, ref.goal_times, strict=True):
        held = (out.t >= tg) & (out.t < tg + ref.hold)
        assert np.linalg.norm(out.q[held] - goal, axis=1).max() <= 1e-4, tg


@pytest.mark.parametrize("setting, match", [
    ("reference.points=[[3.0, 0, 0, -1.57, 0, 1.57, 0.785]]",
     r"at \[0\]: expected fr3_joint1 within its limits .* by 0.1, got 3"),
    ("reference.points=[[0, 0, 0]]", r"at \[0\]"),
    ("reference.points=[]", r"expected a list of joint goals"),
    ("reference.speed_fraction=2", "reference.speed_fraction"),
    ("reference.hold=-1", "reference.hold"),
    ("reference.points=[[0, 0, 0, -2.967, 0, 1.57, 0.785]]",  # the elbow folded: the fingers on link 1
     r"expected goals the arm reaches without touching itself; the path touches: fr3_link1_0 with fr3_.* at t = "),
])  # fmt: skip
def test_bad_waypoints_are_one_line_naming_the_key(fr3, setting, match):
    with pytest.raises(GIDError, match=match):
        load_config(WAYPOINTS, [setting]).build(fr3)


def test_waypoints_need_the_arms_acceleration_and_jerk_limits(tmp_path, fr3):
    text = WAYPOINTS.read_text()
    start, end = text.index("  limits:"), text.index("  locked_joints:")
    bare = tmp_path / "fr3_waypoints.yaml"
    bare.write_text(text[:start] + text[end:])  # without robot.limits
    with pytest.raises(GIDError, match=r"reference: expected robot.limits.acceleration"):
        load_config(bare).build(fr3)
