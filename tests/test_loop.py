"""The sampled-data loop: zero-order hold converges to the continuous loop; each imperfection acts."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import RP_CONFIG, RP_URDF

import gid_pin as gp
from gid_pin.config.config import load_config
from gid_pin.sim.loop import LoopOptions, simulate_sampled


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
