"""The sampled-data loop, one for every controller: zero-order hold converges to the continuous loop; each
imperfection acts; a task controller's run logs the frame's x and x_r (its step record's part), and is written by
the same writer."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0, RP_CONFIG, RP_URDF, panda_circle

import gid_pin as gp
from gid_pin.config.config import load_config
from gid_pin.control.task.objectives import JointLimits, Posture
from gid_pin.sim.imperfections import LoopOptions
from gid_pin.sim.loop import simulate_sampled
from gid_pin.sim.options import SimulationOptions
from gid_pin.sim.output import read_trajectory, write_run
from gid_pin.sim.plants import PinocchioPlant, PlantSpec


@pytest.fixture(scope="module")
def robot():
    return gp.load_urdf(RP_URDF)


def _run(robot, *overrides, duration=1.0):
    cfg = load_config(RP_CONFIG, [f"simulation.duration={duration}", *overrides])
    return cfg.build(robot).simulate()


CT = ("controller.type=computed_torque",)
SAMPLED = ("simulation.mode=sampled",)


def test_zero_order_hold_computed_torque_converges_to_the_continuous_loop_at_first_order(robot):
    """|q_sampled - q_continuous| = c dt: halving the period halves it (measured c = 1.13 rad s on 2 s)."""
    cont = _run(robot, *CT, "simulation.dt=1e-4")
    dev = {}
    for rate in (500, 1000):
        res = _run(robot, *CT, *SAMPLED, f"simulation.control_rate={rate}")
        assert res.status == "ok" and res.loop_stats.ticks == rate
        dev[rate] = np.abs(res.q - cont.q).max()
    assert 1.9 < dev[500] / dev[1000] < 2.1, dev
    assert dev[1000] < 5e-3  # the hold costs about a millimetre/milliradian at 1 kHz, not more


def test_noise_changes_the_run_and_its_seed_reproduces_it(robot):
    noisy = ("loop.noise_q=1e-4", "loop.noise_u=1e-3")
    clean = _run(robot, *CT, *SAMPLED, duration=0.3)
    a = _run(robot, *CT, *SAMPLED, *noisy, "loop.seed=3", duration=0.3)
    b = _run(robot, *CT, *SAMPLED, *noisy, "loop.seed=3", duration=0.3)
    c = _run(robot, *CT, *SAMPLED, *noisy, "loop.seed=4", duration=0.3)
    np.testing.assert_array_equal(a.F, b.F)
    assert np.abs(a.F - clean.F).max() > 1e-3 and np.abs(a.F - c.F).max() > 1e-3
    assert a.loop_stats.chatter > 2 * clean.loop_stats.chatter  # noise shows as tick-to-tick torque


def test_saturation_caps_the_applied_forces(robot):
    res = _run(robot, *CT, *SAMPLED, "loop.saturation=[100, 50]", duration=0.5)
    assert np.abs(res.F[:, 0]).max() <= 100 + 1e-12 and np.abs(res.F[:, 1]).max() <= 50 + 1e-12
    assert res.loop_stats.peak_command[0] > 100  # the controller asked for more (measured 423 N m)


def test_delay_holds_the_first_command_then_lags_by_whole_ticks(robot):
    ref = _run(robot, *CT, *SAMPLED, duration=0.2)
    late = _run(robot, *CT, *SAMPLED, "loop.delay=2", duration=0.2)
    assert np.abs(late.q - ref.q).max() > 1e-6  # the delay changes the run
    # the first logged row applies the first command in both
    np.testing.assert_array_equal(late.F[0], ref.F[0])


def test_mass_error_and_payload_change_the_plant_not_the_controller(robot):
    ref = _run(robot, *CT, *SAMPLED, duration=0.3)
    for extra in ("plant.mass_scale=1.2", "plant.payload={link: arm2, mass: 1.0}"):
        res = _run(robot, *CT, *SAMPLED, extra, duration=0.3)
        np.testing.assert_array_equal(res.F[0], ref.F[0])  # same state at t = 0, same model: same command
        assert np.abs(res.q[-1] - ref.q[-1]).max() > 1e-4  # another plant moves otherwise


def test_plant_joints_must_match(robot):
    other = gp.load_urdf(gp.find_robot("ur5").urdf)
    run = load_config(RP_CONFIG, ["simulation.duration=0.1", *SAMPLED]).build(robot)
    from gid_pin.sim.plants import PinocchioPlant

    with pytest.raises(gp.GIDError, match="plant joints"):
        simulate_sampled(run.controller, PinocchioPlant(other), run.q0, run.u0, run.options)


def test_the_controller_refusing_stops_the_run_and_says_when(robot):
    """A watchdog bound below the first command: the run stops at t = 0, status diverged, the time named."""
    res = _run(robot, *SAMPLED, "controller.watchdog_force_factor=0.01", duration=0.5)
    assert res.status == "diverged" and "watchdog at t = 0 s" in res.message and res.loop_stats.ticks == 0


@pytest.mark.parametrize("bad", [{"noise_q": -1.0}, {"delay": -1}, {"delay": 1.5}, {"saturation": (0.0, 1.0)}])
def test_bad_loop_options_are_refused(bad):
    with pytest.raises(gp.GIDError):
        LoopOptions(**bad)


# ------------------------------------------------------------------ a task controller in the same loop
FRAME, X0 = PANDA_FRAME, list(PANDA_X0)
_circle = panda_circle


def test_a_task_controller_runs_in_the_same_loop_and_its_circle_is_logged_and_written_with_the_frame(panda, tmp_path):
    lo, hi = panda.position_bounds()
    ctl = gp.TaskSpaceGIDController(panda, FRAME, _circle(panda), objectives=[Posture(np.array(X0)),
                                                                              JointLimits(lo, hi)])  # fmt: skip
    res = simulate_sampled(ctl, PinocchioPlant(panda, PlantSpec(plant_dt=1e-3)), panda.configuration(X0),
                           np.zeros(7), SimulationOptions(duration=3.0))  # fmt: skip
    assert res.status == "ok", res.message
    assert res.e_x_norm[0] == pytest.approx(0.05, rel=1e-6) and res.tail_max(1.0) < 5e-4
    assert set(res.objectives) == {"posture", "joint_limits", "damping"}
    np.testing.assert_allclose(res.objectives["joint_limits"], res.margin)  # the objective's measure is the margin
    summ = write_run(res, tmp_path / "run")
    header, data = read_trajectory(tmp_path / "run" / "trajectory.csv")
    for col in ("x[0]", "x[1]", "x[2]", "x_r[0]", "x_r[1]", "x_r[2]", "q[panda_joint1]", "e_x_norm", "margin"):
        assert col in header
    x = data[:, [header.index(f"x[{i}]") for i in range(3)]]
    x_r = data[:, [header.index(f"x_r[{i}]") for i in range(3)]]
    np.testing.assert_allclose(np.linalg.norm(x - x_r, axis=1), data[:, header.index("e_x_norm")], rtol=1e-12)
    saved = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert saved["frame"] == FRAME == summ["frame"] and saved["status"] == "ok"
    # the last row is the final state (t = 3 s), so the tail is the last half of the run
    assert res.t[-1] == pytest.approx(3.0) and saved["tail_window_s"] == pytest.approx(1.5)
    assert saved["tail_max_task_error_norm"] < 5e-4


def test_a_diverging_task_run_is_reported_not_raised(panda):
    """The construction as printed (guard none) with the DSGI's scaling off leaves the circle: the watchdog's refusal
    ends the run (measured at 0.75 s), as status 'diverged' with its message, and what was logged before it is kept.
    (With the scaling of (22) it stays bounded, 1.4 m off the circle at most.)"""
    ctl = gp.TaskSpaceGIDController(panda, FRAME, _circle(panda), gp.TaskParameters(guard="none", scaling="none"))
    res = simulate_sampled(ctl, PinocchioPlant(panda, PlantSpec(plant_dt=1e-3)), panda.configuration(X0),
                           np.zeros(7), SimulationOptions(duration=10.0))  # fmt: skip
    assert res.status == "diverged" and "refused" in res.message, (res.status, res.message)
    assert 0.0 < res.final_time < 10.0 and len(res.t) > 0


def test_saturation_delay_and_noise_act_on_a_task_controller_as_on_a_joint_space_one(panda):
    """Saturation: the applied |F| stays at the limit while the command goes past it; a tick of delay: each applied
    F is the command of the tick before; noise: the run differs from the noiseless one, and repeats with its seed."""
    lo, hi = panda.position_bounds()

    def run(loop, duration=0.3):
        ctl = gp.TaskSpaceGIDController(panda, FRAME, _circle(panda), objectives=[Posture(np.array(X0)),
                                                                                  JointLimits(lo, hi)])  # fmt: skip
        options = SimulationOptions(duration=duration, log_interval=0.001)
        return simulate_sampled(ctl, PinocchioPlant(panda, PlantSpec(plant_dt=1e-3)), panda.configuration(X0),
                                np.zeros(7), options, loop)  # fmt: skip

    free = run(LoopOptions())
    limit = 0.5 * float(np.max(np.abs(free.F[:, 1])))
    sat = tuple([limit] * 7)
    clipped = run(LoopOptions(saturation=sat))
    assert np.max(np.abs(clipped.F)) <= limit + 1e-12
    assert np.max(clipped.loop_stats.peak_command) > limit  # the command went past it
    delayed = run(LoopOptions(delay=1), duration=0.01)
    first = run(LoopOptions(), duration=0.01)
    np.testing.assert_array_equal(delayed.F[0], first.F[0])
    np.testing.assert_array_equal(delayed.F[1], first.F[0])  # tick 1 applies tick 0's command
    assert np.max(np.abs(first.F[1] - first.F[0])) > 0  # which is not tick 1's
    noisy, again = run(LoopOptions(noise_q=1e-4, seed=3)), run(LoopOptions(noise_q=1e-4, seed=3))
    np.testing.assert_array_equal(noisy.F, again.F)
    assert np.max(np.abs(noisy.F - free.F)) > 1e-6
    assert free.loop_stats.ticks == 300 and free.steps == 300 and free.loop_stats.step_time_mean_s > 0
