"""The closed loops in C++ (gid_pin.sim.compiled) run the Python loops' runs: same rows, same stops, same messages."""

from __future__ import annotations

import numpy as np
import pytest

import gid_pin as gp
from gid_pin.control import native
from gid_pin.control.watchdog import Watchdog
from gid_pin.sim import compiled
from gid_pin.sim.loop import LoopOptions, simulate_sampled
from gid_pin.sim.plants import Payload, PinocchioPlant, PlantSpec, last_link

pytestmark = pytest.mark.skipif(not native.available(), reason=f"compiled core not in use: {native.reason()}")

ROWS = ("t", "q", "u", "u_r", "q_r", "qd_r", "F", "e_q", "phi", "e_u_norm", "realisation")


def _pair(robot, reference, **params):
    p = gp.GIDParameters(Q=np.eye(robot.nv), **params)
    fast = gp.GIDController(robot, reference, p)
    slow = gp.GIDController(robot, reference, p, implementation="numba")
    assert compiled.supported(fast) and not compiled.supported(slow)
    return fast, slow


def _same_run(a, b, tol):
    assert (a.status, a.message, a.steps) == (b.status, b.message, b.steps)
    for k in ROWS:
        x, y = getattr(a, k), getattr(b, k)
        assert x.shape == y.shape, k
        assert np.all(np.abs(x - y) <= tol * np.maximum(1.0, np.abs(y))), f"{k}: {np.nanmax(np.abs(x - y)):.3g}"


@pytest.fixture(scope="module")
def ur5_robot():
    return gp.load_urdf(gp.find_robot("ur5").urdf)


def _start(robot, reference):
    x_r = reference(0.0).q
    return gp.default_initial(robot, x_r)


@pytest.mark.parametrize("params", [{}, {"guard": "none"}, {"reference_velocity": "desired", "guard": "handoff"}])
def test_continuous_rk4_gives_the_python_loops_rows(rp_robot, params):
    ref = gp.PaperRPReference()
    fast, slow = _pair(rp_robot, ref, **params)
    q0, u0 = _start(rp_robot, ref)
    opt = gp.SimulationOptions(duration=1.5, log_interval=0.01)
    _same_run(gp.simulate(fast, q0, u0, opt), gp.simulate(slow, q0, u0, opt), 1e-10)


def test_continuous_rk4_on_a_perturbed_plant_and_a_short_last_step(ur5_robot):
    """duration 0.2055 s is not a whole number of 1 ms steps: the last one is shorter, as in the Python loop."""
    ref = gp.default_reference(ur5_robot)
    fast, slow = _pair(ur5_robot, ref)
    plant = PinocchioPlant(ur5_robot, PlantSpec(mass_scale=1.2)).robot
    q0, u0 = _start(ur5_robot, ref)
    opt = gp.SimulationOptions(duration=0.2055, log_interval=0.005)
    a, b = gp.simulate(fast, q0, u0, opt, plant=plant), gp.simulate(slow, q0, u0, opt, plant=plant)
    assert a.t[-1] == pytest.approx(0.2055)
    _same_run(a, b, 1e-10)


def test_a_runaway_stops_both_loops_at_the_same_step_with_the_same_message(rp_robot):
    ref = gp.PaperRPReference()
    fast, slow = _pair(rp_robot, ref)
    q0, u0 = _start(rp_robot, ref)
    opt = gp.SimulationOptions(duration=2.0, divergence_threshold=0.8)
    a, b = gp.simulate(fast, q0, u0, opt), gp.simulate(slow, q0, u0, opt)
    assert a.status == "diverged" and "runaway" in a.message
    _same_run(a, b, 1e-10)


def test_progress_is_reported_in_order_up_to_one(rp_robot):
    fast, _ = _pair(rp_robot, gp.PaperRPReference())
    seen = []
    gp.simulate(fast, *_start(rp_robot, fast.reference), gp.SimulationOptions(duration=1.0), progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) > 10


@pytest.mark.parametrize(
    "loop, spec",
    [
        (LoopOptions(), PlantSpec()),
        (LoopOptions(noise_q=1e-4, noise_u=1e-3, seed=3, delay=2), PlantSpec(mass_scale=1.1, viscous=(0.3, 0.5))),
        (LoopOptions(saturation=(5.0, 20.0)), PlantSpec(coulomb=(0.5, 1.0), plant_dt=2.5e-4)),
    ],
)
def test_the_sampled_loop_on_the_pinocchio_plant_gives_the_python_loops_rows(rp_robot, loop, spec):
    ref = gp.PaperRPReference()
    fast, slow = _pair(rp_robot, ref)
    q0, u0 = _start(rp_robot, ref)
    opt = gp.SimulationOptions(duration=1.0, mode="sampled", control_rate=500.0, log_interval=0.01)
    a = simulate_sampled(fast, PinocchioPlant(rp_robot, spec), q0, u0, opt, loop)
    b = simulate_sampled(slow, PinocchioPlant(rp_robot, spec), q0, u0, opt, loop)
    _same_run(a, b, 1e-10)
    sa, sb = a.loop_stats, b.loop_stats
    assert sa.ticks == sb.ticks == 500
    assert sa.chatter == pytest.approx(sb.chatter, rel=1e-9)
    assert np.allclose(sa.peak_command, sb.peak_command, rtol=1e-10)
    assert np.allclose(fast.reference_velocity, slow.reference_velocity, rtol=1e-10, atol=1e-12)


def test_the_sampled_loop_with_a_payload_on_ur5(ur5_robot):
    ref = gp.default_reference(ur5_robot)
    fast, slow = _pair(ur5_robot, ref)
    spec = PlantSpec(payload=Payload(last_link(ur5_robot), 1.5, (0.0, 0.0, 0.05)))
    q0, u0 = _start(ur5_robot, ref)
    opt = gp.SimulationOptions(duration=0.3, mode="sampled", log_interval=0.01)
    a = simulate_sampled(fast, PinocchioPlant(ur5_robot, spec), q0, u0, opt)
    b = simulate_sampled(slow, PinocchioPlant(ur5_robot, spec), q0, u0, opt)
    _same_run(a, b, 1e-10)


def test_a_watchdog_refusal_stops_both_sampled_loops_with_the_same_message(rp_robot):
    ref = gp.PaperRPReference()
    p = gp.GIDParameters(Q=np.eye(2))
    wd = Watchdog(error_bound=0.02)  # the start is 0.05 off the reference
    fast = gp.GIDController(rp_robot, ref, p, watchdog=wd)
    slow = gp.GIDController(rp_robot, ref, p, implementation="numba", watchdog=wd)
    q0, u0 = _start(rp_robot, ref)
    opt = gp.SimulationOptions(duration=0.5, mode="sampled", log_interval=0.01)
    a = simulate_sampled(fast, PinocchioPlant(rp_robot), q0, u0, opt)
    b = simulate_sampled(slow, PinocchioPlant(rp_robot), q0, u0, opt)
    assert a.status == "diverged" and "watchdog" in a.message and a.steps == 0
    assert (a.message, a.steps, len(a.t)) == (b.message, b.steps, len(b.t))


def test_a_plant_runaway_stops_both_sampled_loops_at_the_same_tick(rp_robot):
    ref = gp.PaperRPReference()
    fast, slow = _pair(rp_robot, ref)
    q0, u0 = _start(rp_robot, ref)
    opt = gp.SimulationOptions(duration=2.0, mode="sampled", divergence_threshold=0.8, log_interval=0.01)
    a = simulate_sampled(fast, PinocchioPlant(rp_robot), q0, u0, opt)
    b = simulate_sampled(slow, PinocchioPlant(rp_robot), q0, u0, opt)
    assert a.status == "diverged" and "runaway" in a.message
    _same_run(a, b, 1e-10)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_a_reference_that_stops_being_defined_stops_both_loops_alike(rp_robot, mode):
    """log(0.5 - t) past t = 0.5: sampled in blocks, the compiled loop still fails at the Python loop's step."""
    ref = gp.ExpressionReference(["0.1*t + 0*log(0.5 - t)", "1.5 + 0.1*sin(t)"])
    fast, slow = _pair(rp_robot, ref)
    q0, u0 = rp_robot.configuration(ref(0.0).q + 0.01), np.zeros(2)
    opt = gp.SimulationOptions(duration=1.0, mode=mode, log_interval=0.01)
    if mode == "sampled":
        a = simulate_sampled(fast, PinocchioPlant(rp_robot), q0, u0, opt)
        b = simulate_sampled(slow, PinocchioPlant(rp_robot), q0, u0, opt)
    else:
        a, b = gp.simulate(fast, q0, u0, opt), gp.simulate(slow, q0, u0, opt)
    # continuous: step 499 fails, its last stage needs t = 0.5; sampled: tick 500 at t = 0.5
    assert a.status == "diverged" and "log" in a.message and a.steps in (499, 500)
    _same_run(a, b, 1e-10)


def _rp_sampled(*overrides):
    from conftest import RP_URDF

    from gid_pin.config.config import load_config, load_model

    cfg = load_config(gp.shipped.config_path("rp_sampled"), ["simulation.duration=2", *overrides])
    return cfg.build(load_model(RP_URDF, cfg))


def _python_loop(monkeypatch, run):
    """The run on the Python loop: the same controller object (its compensation's compiled core included)."""
    with monkeypatch.context() as m:
        m.setattr(compiled, "sampled_supported", lambda controller, plant: False)
        return run.simulate()


@pytest.mark.parametrize("overrides", [(), ("simulation.duration=12", "plant.mass_scale=1.2",
                                            "plant.coulomb_friction=[5, 2]", "loop.noise_q=1e-4", "loop.delay=1")])
def test_the_default_compensation_runs_on_the_compiled_loop_with_the_python_loops_rows(monkeypatch, overrides):
    """The shipped default ([observer, coulomb] around the GID) goes to the compiled loop: the same rows as the
    Python loop to the last bit, and the same friction learnt."""
    run = _rp_sampled(*overrides)
    assert compiled.compensation_core(run.controller) is not None
    assert compiled.sampled_supported(run.controller, run.make_plant())
    a = run.simulate()
    learnt_a = run.controller.report()["coulomb"]["coulomb"]
    b = _python_loop(monkeypatch, run)
    _same_run(a, b, 0.0)
    assert a.loop_stats.chatter == b.loop_stats.chatter
    np.testing.assert_array_equal(a.loop_stats.peak_command, b.loop_stats.peak_command)
    assert learnt_a == run.controller.report()["coulomb"]["coulomb"]
    assert (max(learnt_a) > 0) == bool(overrides)  # the plant's Coulomb friction learnt, where it has some


def test_a_refusal_of_the_compensation_stops_both_loops_with_the_same_message(monkeypatch):
    """Unmodelled friction of 300 N m: the law's F is within 0.9 x the effort limits where F plus the observer's
    estimate is not; both loops stop at the same tick with the watchdog's words."""
    over = ("controller.watchdog_force_factor=0.9", "plant.coulomb_friction=300")
    run = _rp_sampled(*over)
    a, b = run.simulate(), _python_loop(monkeypatch, run)
    assert a.status == "diverged" and "watchdog" in a.message and "|F| =" in a.message, a.message
    _same_run(a, b, 0.0)
    bare = _rp_sampled(*over, "controller.compensation=none").simulate()
    assert bare.final_time > a.final_time  # the law alone was not refused there
