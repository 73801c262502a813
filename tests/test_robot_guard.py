"""A robot's time and the guard beside the controller (gid_pin/sim/robot_guard.py, the loop's robot path).

A late tick is a step told dt whose next state came later: ``elapse(h)`` makes every integrator go on over the
rest, so that step(dt) + elapse(h) is step(dt + h) exactly (u_r of (41), the momentum observer, compiled or not,
the integral action). The loop is tried against a stand-in robot that skips periods as franky-sim does when a
command is late (its clock moves on, the last torque held): every controller stays bounded and the reference's
clock is the robot's; a gap past plant.max_stall stops the run; an error past plant.max_error stops it."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.errors import GIDError, ParameterError
from gid_pin.sim.loop import simulate_sampled
from gid_pin.sim.plants import PinocchioPlant, PlantSpec
from gid_pin.sim.robot_guard import RobotGuard

PERIOD = 1e-3


class SkippingRobot:
    """A robot stand-in: the Pinocchio plant behind a robot's clock that, at the ticks in ``skips``, lets that many
    periods more pass with the command held (a late command: franky-sim's lockstep). Hardware, as the Franka plant:
    the loop takes its start, its clock and its guard from it, and closes it."""

    hardware = True
    engine = "skipping"

    def __init__(self, robot, skips: dict[int, int], spec: PlantSpec | None = None):
        self.inner = PinocchioPlant(robot, PlantSpec(plant_dt=5e-4))
        self.robot, self.skips, self.guard = robot, skips, (spec or PlantSpec()).guard()
        self.t, self.ticks, self.closed = 0.0, 0, ""

    @property
    def clock(self) -> float:
        return self.t

    @property
    def q(self):
        return self.inner.q

    @property
    def u(self):
        return self.inner.u

    def reset(self, q, u) -> None:
        self.inner.reset(q, u)
        self.t, self.ticks = 0.0, 0

    def advance(self, F, duration) -> None:
        periods = 1 + self.skips.get(self.ticks, 0)
        self.inner.advance(F, periods * PERIOD)  # the command held over the periods the loop missed
        self.t = round(self.t + periods * PERIOD, 9)
        self.ticks += 1

    def close(self, why: str = "") -> None:
        self.closed = why or "closed"

    def report(self) -> dict:
        return {"ticks": self.ticks}


@pytest.fixture(scope="module")
def fr3():
    cfg = load_config(ROOT / "configs" / "fr3.yaml")
    return load_model(gp.find_robot("fr3").urdf, cfg)


def _run(fr3, skips, *overrides, duration=3.0, spec=None):
    cfg = load_config(ROOT / "configs" / "fr3.yaml", [f"simulation.duration={duration}", *overrides])
    run = cfg.build(fr3)
    plant = SkippingRobot(fr3, skips, spec)
    return simulate_sampled(run.controller, plant, run.q0, run.u0, run.options), plant, run


def test_elapse_continues_u_r_as_one_longer_step(fr3):
    """GID: step(t, q, u, dt) then elapse(h) leaves u_r where step(t, q, u, dt + h) does (explicit Euler of (41))."""
    cfg = load_config(ROOT / "configs" / "fr3.yaml", ["controller.compensation=none"])
    a, b = cfg.build(fr3).controller, cfg.build(fr3).controller
    q0 = cfg.build(fr3).q0
    q, u = q0 + 0.01, np.full(fr3.nv, 0.05)
    for c in (a, b):
        c.reset(0.0, q0, np.zeros(fr3.nv))
    a.step(0.0, q, u, PERIOD)
    a.elapse(0.066)
    b.step(0.0, q, u, PERIOD + 0.066)
    np.testing.assert_allclose(a.reference_velocity, b.reference_velocity, rtol=0, atol=1e-15)
    assert np.abs(a.reference_velocity - a.last.u_r).max() > 1e-4  # u_r did move over the gap


@pytest.mark.parametrize("implementation", ["fast", "python"])
def test_elapse_integrates_the_held_torque_in_the_observer_compiled_or_not(fr3, implementation):
    """The compensated default (observer + learnt Coulomb): step(dt), elapse(h), step gives the second step's F of
    step(dt + h), step: the residual integrates the torque held over the whole gap, in C++ as in Python."""
    from gid_pin.control.compensation.base import Compensated

    cfg = load_config(ROOT / "configs" / "fr3.yaml")

    def build():
        c = cfg.build(fr3).controller
        return c if implementation == "fast" else Compensated(c.inner, c.mechanisms, c.friction, "python")

    a, b = build(), build()
    assert isinstance(a, Compensated) and ((a._core is not None) == (implementation == "fast"))
    q0 = cfg.build(fr3).q0
    for c in (a, b):
        c.reset(0.0, q0, np.zeros(fr3.nv))
    q1, u1 = q0 + 0.01, np.full(fr3.nv, 0.05)  # away from the reference: a torque beyond the model's n is held
    q2, u2 = q0 + 0.012, np.full(fr3.nv, 0.06)
    for c in (a, b):
        c.reset(0.0, q1, u1)  # r = 0 at the first step (the filter's first step then moves nothing)
    a.step(0.0, q1, u1, PERIOD)
    a.elapse(0.02)
    Fa = a.step(0.021, q2, u2, PERIOD)
    b.step(0.0, q1, u1, PERIOD + 0.02)
    Fb = b.step(0.021, q2, u2, PERIOD)
    np.testing.assert_allclose(Fa, Fb, rtol=0, atol=1e-9)
    c = build()  # the same without elapse: the observer sees a torque it was not told of
    c.reset(0.0, q1, u1)
    c.step(0.0, q1, u1, PERIOD)
    assert np.abs(c.step(0.021, q2, u2, PERIOD) - Fb).max() > 1e-3


def test_elapse_continues_the_integral_action(fr3):
    from gid_pin.control.compensation.base import Compensated

    cfg = load_config(ROOT / "configs" / "fr3.yaml", ["controller.compensation=[integral]"])
    a, b = (Compensated(c.inner, c.mechanisms, c.friction, "python")
            for c in (cfg.build(fr3).controller, cfg.build(fr3).controller))  # fmt: skip
    q0 = cfg.build(fr3).q0
    for c in (a, b):
        c.reset(0.0, q0, np.zeros(fr3.nv))
    a.step(0.0, q0 + 0.01, np.zeros(fr3.nv), PERIOD)
    a.elapse(0.01)
    b.step(0.0, q0 + 0.01, np.zeros(fr3.nv), PERIOD + 0.01)
    np.testing.assert_allclose(a.mechanisms[0].z, b.mechanisms[0].z, rtol=0, atol=1e-15)


def test_every_controller_rides_through_late_ticks_on_the_robots_clock(fr3):
    """The fr3 config's default, computed torque and the task law against a robot that loses 30 periods (a 31 ms
    gap) every 0.5 s: each ends ok and on its track, and every row's reference is the reference at the row's time
    on the robot's clock (the plan runs with the robot: it does not wait for a late command)."""
    skips = {k: 30 for k in range(300, 3000, 500)}
    runs = {"gid": _run(fr3, skips), "computed_torque": _run(fr3, skips, "controller.type=computed_torque")}
    for name, (res, plant, run) in runs.items():
        assert res.status == "ok", (name, res.message)
        assert plant.t == pytest.approx(3.0, abs=PERIOD), name
        assert res.t[-1] == pytest.approx(plant.t)
        gaps = np.diff(res.t)
        assert gaps.max() > 0.03  # the rows carry the robot's clock, gaps included
        ref = run.controller.reference
        i = len(res.t) // 2
        np.testing.assert_allclose(res.q_r[i], ref(res.t[i]).q, atol=1e-12)
        tail = res.t >= 2.0
        assert np.linalg.norm(res.e_q[tail], axis=1).max() < 2e-2, name


def test_a_gap_past_max_stall_stops_the_run_naming_it(fr3):
    res, plant, _ = _run(fr3, {500: 80})  # an 81 ms gap at t = 0.5 s
    assert res.status == "stopped"
    assert "plant.max_stall" in res.message and "81.0 ms" in res.message, res.message
    assert plant.closed and res.t[-1] == pytest.approx(0.581, abs=2e-3)
    res, _, _ = _run(fr3, {500: 80}, spec=PlantSpec(max_stall=0.1), duration=1.5)
    assert res.status == "ok", res.message  # below its own bound it rides through


def test_the_error_bound_stops_the_run_before_the_arm_goes_further(fr3):
    """Gains far too high (a1 300, a2 20000 of the issue) against a stalling robot: whatever the law does, the run
    stops where |e_q| passes plant.max_error.joint, and no logged error is past it by more than one tick's growth."""
    bound = 0.02
    res, plant, _ = _run(fr3, {k: 40 for k in range(200, 3000, 300)}, "controller.a1=300", "controller.a2=20000",
                         spec=PlantSpec(max_error=(bound, 0.03), max_stall=0.5))  # fmt: skip
    err = np.linalg.norm(res.e_q, axis=1)
    if res.status == "stopped":
        assert "plant.max_error.joint" in res.message, res.message
        assert err[:-1].max() <= bound
    else:  # it tracked after all: then it never passed the bound
        assert res.status == "ok" and err.max() <= bound, res.message


def test_the_error_bound_fires_on_a_step_record(fr3):
    g = RobotGuard(max_error_joint=0.1)
    cfg = load_config(ROOT / "configs" / "fr3.yaml")
    c = cfg.build(fr3).controller
    q0 = cfg.build(fr3).q0
    c.reset(0.0, q0, np.zeros(fr3.nv))
    c.step(0.0, q0 + 0.02, np.zeros(fr3.nv), PERIOD)
    assert g.error(0.0, c.last) is None
    c.step(0.001, q0 + 0.2, np.zeros(fr3.nv), PERIOD)
    assert "plant.max_error.joint" in g.error(0.001, c.last)


@pytest.mark.parametrize("kw", [{"max_stall": 0.0}, {"max_stall": float("nan")}, {"max_error_joint": 0.3},
                                {"max_error_task": -1.0}, {"max_error_task": float("inf")}])  # fmt: skip
def test_bad_guard_bounds_are_refused(kw):
    with pytest.raises(ParameterError, match="plant.max_"):
        RobotGuard(**kw)


@pytest.mark.parametrize("setting, key", [("plant.max_stall=0", "plant.max_stall"),
                                          ("plant.max_stall=5", "plant.max_stall"),
                                          ("plant.max_error={joint: 0.5}", "plant.max_error.*joint.*0.2"),
                                          ("plant.max_error={elbow: 0.1}", "plant.max_error"),
                                          ("plant.max_error=0.1", "plant.max_error")])  # fmt: skip
def test_bad_guard_keys_are_one_line_naming_the_key(setting, key):
    with pytest.raises(GIDError, match=key):
        load_config(ROOT / "configs" / "fr3.yaml", ["plant.engine=franka", "plant.host=127.0.0.1", setting])


def test_the_guard_keys_are_a_robots():
    with pytest.raises(GIDError, match="plant.max_stall"):
        load_config(ROOT / "configs" / "fr3.yaml", ["plant.max_stall=0.02"])


def test_a_joint_past_its_acceleration_limit_stops_the_run_naming_it(fr3):
    """The FR3's published 10 rad/s^2 (configs/fr3.yaml's robot.limits) is far above what its sinusoid asks (0.3 rad
    at 0.2 Hz: 0.47 rad/s^2); a limit below it stops the run at the joint that passes it."""
    spec = load_config(ROOT / "configs" / "fr3.yaml", ["plant.engine=franka", "plant.host=127.0.0.1"]).plant_spec(fr3)
    assert spec.max_acceleration == (10.0,) * fr3.nv
    res, _, _ = _run(fr3, {}, duration=2.0, spec=spec)
    assert res.status == "ok", res.message
    acc = np.abs(np.diff(res.u, axis=0) / np.diff(res.t)[:, None])
    limit = 0.5 * acc[res.t[1:] > 1.2].max()  # half of what the run reached once its smooth start is over
    res, plant, _ = _run(fr3, {}, duration=2.0, spec=PlantSpec(max_acceleration=(limit,) * fr3.nv))
    assert res.status == "stopped" and "past robot.limits.acceleration" in res.message, res.message
    assert res.message.split()[0] in fr3.joint_names and plant.closed


def test_the_acceleration_limit_is_per_joint_over_the_robots_clock():
    g = RobotGuard(max_acceleration=(1.0, 2.0))
    assert g.motion(0.0, np.zeros(2), np.array([0.0015, 0.0]), 1e-3, ["a", "b"]).startswith("a accelerated at 1.5")
    assert g.motion(0.0, np.zeros(2), np.array([0.0015, 0.0]), 2e-3, ["a", "b"]) is None  # 0.75 over two periods
    assert g.motion(0.0, np.zeros(2), np.array([0.0, 0.0019]), 1e-3, ["a", "b"]) is None
    assert RobotGuard().motion(0.0, np.zeros(2), np.ones(2), 1e-3, ["a", "b"]) is None  # no limits: not watched


@pytest.mark.parametrize("setting, key", [("robot.limits={acceleration: 0}",
                                           "robot.limits.*at acceleration: expected a number > 0"),
                                          ("robot.limits={acceleration: [1, 2]}", "robot.limits.*at acceleration"),
                                          ("robot.limits={speed: 1}", "robot.limits"),
                                          ("robot.limits=3", "robot.limits"),
                                          ("robot.limits={jerk: -1}", "robot.limits.*at jerk")])  # fmt: skip
def test_bad_robot_limits_are_one_line_naming_the_key(fr3, setting, key):
    with pytest.raises(GIDError, match=key):
        cfg = load_config(ROOT / "configs" / "fr3.yaml", ["plant.engine=franka", "plant.host=127.0.0.1", setting])
        cfg.plant_spec(fr3)
