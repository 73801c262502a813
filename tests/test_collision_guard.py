"""Collision detection on the momentum observer's residual (gid_pin/sim/collision_guard.py, the safety section):
the residual's departure from its slow baseline against per-joint thresholds; a box in the FR3's path on its
MuJoCo file detected within milliseconds of the first contact, the same run without the box never alarming; the
section's errors one line."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.errors import GIDError, ParameterError
from gid_pin.sim.collision_guard import CollisionGuard

JOINTS = ["a", "b"]


def test_a_slow_drift_follows_the_baseline_and_a_step_fires_at_its_joint():
    g = CollisionGuard((1.0, 2.0), baseline=2.0)
    g.reset()
    dt = 1e-3
    for k in range(5000):  # a model error growing 1 N m a second: the baseline follows it within 0.5 N m
        assert g.check(k * dt, np.array([1.0 * k * dt, 0.0]), dt, JOINTS) is None
    assert 0.4 < g.peak[0] < 0.51  # the lag of a ramp through the low pass: slope / w_b
    msg = g.check(5.0, np.array([5.0 + 1.5, 0.0]), dt, JOINTS)  # a contact's step of 1.5 N m
    assert msg is not None and msg.startswith("a collision at a: ") and "threshold 1" in msg
    assert g.events[-1]["joint"] == "a" and g.events[-1]["reaction"] == "stop"


def test_the_reaction_none_records_and_does_not_stop():
    g = CollisionGuard((1.0, 1.0), reaction="none")
    g.reset()
    g.check(0.0, np.zeros(2), 1e-3, JOINTS)
    assert g.check(1e-3, np.array([0.0, -3.0]), 1e-3, JOINTS) is None
    assert g.events[0]["joint"] == "b" and g.events[0]["residual"] == pytest.approx(-3.0)
    assert g.report()["collision"]["peak"] == [0.0, 3.0]


@pytest.mark.parametrize("kw", [{"threshold": (0.0, 1.0)}, {"threshold": (1.0,), "baseline": 0.0},
                                {"threshold": (1.0,), "reaction": "retreat"}])  # fmt: skip
def test_bad_guards_are_refused(kw):
    with pytest.raises(ParameterError, match="safety.collision"):
        CollisionGuard(**kw)


def _bench():
    spec = importlib.util.spec_from_file_location("collision_box", ROOT / "benchmarks" / "collision_box.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    pytest.importorskip("mujoco")
    pytest.importorskip("franky_sim")
    bench = _bench()
    at = bench.hand_at(1.8)  # where the reference puts the hand 0.8 s after its smooth start
    d = tmp_path_factory.mktemp("box")
    return bench, bench.box_scene(at, d / "fr3_box.xml"), bench.box_scene(at + [0, 0, 1.0], d / "fr3_clear.xml")


def test_a_box_in_the_hands_path_is_detected_within_milliseconds_and_the_run_stops(box):
    bench, scene, _ = box
    res, plant = bench.run(scene, 3.0)
    assert plant.first is not None, "the hand never touched the box"
    assert res.status == "stopped" and res.message.startswith("a collision at fr3_joint"), res.message
    assert res.final_time - plant.first <= 0.03  # the target: within 30 ms of the first contact
    event = res.safety["collision"]["events"][0]
    assert event["reaction"] == "stop" and abs(event["residual"]) > event["threshold"]
    unguarded, pushed = bench.run(scene, 3.0, "safety.collision={enabled: false}")
    assert unguarded.final_time > res.final_time + 0.5 and pushed.force > plant.force  # without it: it pushes on


def test_the_same_run_without_the_box_in_its_path_never_alarms(box):
    bench, _, clear = box
    res, plant = bench.run(clear, 3.0)
    assert plant.first is None and res.status == "ok", res.message
    c = res.safety["collision"]
    assert c["events"] == [] and max(p / t for p, t in zip(c["peak"], c["threshold"], strict=True)) < 0.6


@pytest.fixture(scope="module")
def fr3():
    return load_model(gp.find_robot("fr3").urdf, load_config(ROOT / "configs" / "fr3.yaml"))


def test_the_detector_is_on_where_contact_happens_and_off_on_a_urdf_plant(fr3):
    assert load_config(ROOT / "configs" / "fr3.yaml").build(fr3).safety is None  # the Pinocchio plant
    on = load_config(ROOT / "configs" / "fr3.yaml", ["safety.collision={enabled: true}"]).build(fr3).safety
    assert on.threshold == pytest.approx(tuple(0.2 * fr3.effort_limits()))
    robot = load_config(ROOT / "configs" / "fr3.yaml", ["plant.engine=franka", "plant.host=127.0.0.1"])
    from gid_pin.config.safety import collision

    spec = robot.plant_spec(fr3)
    assert collision(robot, fr3, spec, True, True) is not None and collision(robot, fr3, spec, False, True) is None


@pytest.mark.parametrize("setting, match", [
    ("safety.collision={enabled: maybe}", "safety.collision.*enabled: expected auto, true or false"),
    ("safety.collision={reaction: retreat}", "safety.collision.*reaction: expected one of stop, none"),
    ("safety.collision={threshold: -1}", "safety.collision.*threshold"),
    ("safety.collision={speed: 1}", "safety.collision.*speed: expected a key of safety.collision"),
    ("safety.collision=3", "safety.collision=3: expected a mapping"),
    ("safety.wall=1", "safety.wall=1: expected a known key of safety"),
])  # fmt: skip
def test_bad_safety_keys_are_one_line_naming_the_key(setting, match):
    with pytest.raises(GIDError, match=match):
        load_config(ROOT / "configs" / "fr3.yaml", [setting])


def test_the_detector_needs_the_observer(fr3):
    with pytest.raises(GIDError, match="safety.collision.*enabled: expected controller.compensation with observer"):
        load_config(ROOT / "configs" / "fr3.yaml", ["safety.collision={enabled: true}",
                                                    "controller.compensation=none"]).build(fr3)  # fmt: skip
