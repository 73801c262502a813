"""The task-space sampled loop and its outputs (gid_pin/sim/task_loop.py): the Panda circle logged with x and x_r, the
files written whole, a diverging run reported."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0, panda_circle

import gid_pin as gp
from gid_pin.control.task.objectives import JointLimits, Posture
from gid_pin.sim.plants import PinocchioPlant, PlantSpec
from gid_pin.sim.results import read_trajectory
from gid_pin.sim.task_loop import simulate_task, write_task_run

FRAME, X0 = PANDA_FRAME, list(PANDA_X0)
_circle = panda_circle


def test_the_circle_is_logged_and_written_with_the_frame(panda, tmp_path):
    lo, hi = panda.position_bounds()
    ctl = gp.TaskSpaceGIDController(panda, FRAME, _circle(panda), objectives=[Posture(np.array(X0)),
                                                                              JointLimits(lo, hi)])  # fmt: skip
    res = simulate_task(ctl, PinocchioPlant(panda, PlantSpec(plant_dt=1e-3)), panda.configuration(X0), np.zeros(7),
                        3.0)  # fmt: skip
    assert res.status == "ok", res.message
    assert res.e_x_norm[0] == pytest.approx(0.05, rel=1e-6) and res.tail_max(1.0) < 5e-4
    assert set(res.objectives) == {"posture", "joint_limits", "damping"}
    np.testing.assert_allclose(res.objectives["joint_limits"], res.margin)  # the objective's measure is the margin
    summ = write_task_run(res, tmp_path / "run")
    header, data = read_trajectory(tmp_path / "run" / "trajectory.csv")
    for col in ("x[0]", "x[1]", "x[2]", "x_r[0]", "x_r[1]", "x_r[2]", "q[panda_joint1]", "e_x_norm", "margin"):
        assert col in header
    x = data[:, [header.index(f"x[{i}]") for i in range(3)]]
    x_r = data[:, [header.index(f"x_r[{i}]") for i in range(3)]]
    np.testing.assert_allclose(np.linalg.norm(x - x_r, axis=1), data[:, header.index("e_x_norm")], rtol=1e-12)
    saved = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert saved["frame"] == FRAME == summ["frame"] and saved["status"] == "ok"
    assert saved["tail_window_s"] == pytest.approx(1.495) and saved["tail_max_task_error_norm"] < 5e-4


def test_a_diverging_run_is_reported_not_raised(panda):
    """The construction as printed (guard none) with the DSGI's scaling off leaves the circle: the watchdog's refusal
    ends the run (measured at 0.75 s), as status 'diverged' with its message, and what was logged before it is kept.
    (With the scaling of (22) it stays bounded, 1.4 m off the circle at most.)"""
    ctl = gp.TaskSpaceGIDController(panda, FRAME, _circle(panda), gp.TaskParameters(guard="none", scaling="none"))
    res = simulate_task(ctl, PinocchioPlant(panda, PlantSpec(plant_dt=1e-3)), panda.configuration(X0), np.zeros(7),
                        10.0)  # fmt: skip
    assert res.status == "diverged" and "refused" in res.message, (res.status, res.message)
    assert 0.0 < res.final_time < 10.0 and len(res.t) > 0


def test_the_loops_saturation_delay_and_noise_act_as_in_the_joint_space_loop(panda):
    """Saturation: the applied |F| stays at the limit while the command goes past it; a tick of delay: each applied
    F is the command of the tick before; noise: the run differs from the noiseless one, and repeats with its seed."""
    from gid_pin.sim.loop import LoopOptions

    lo, hi = panda.position_bounds()

    def run(loop, duration=0.3):
        ctl = gp.TaskSpaceGIDController(panda, FRAME, _circle(panda), objectives=[Posture(np.array(X0)),
                                                                                  JointLimits(lo, hi)])  # fmt: skip
        return simulate_task(ctl, PinocchioPlant(panda, PlantSpec(plant_dt=1e-3)), panda.configuration(X0),
                             np.zeros(7), duration, log_interval=0.001, loop=loop)  # fmt: skip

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
