"""The task section of a config: the shipped task configs build and track; every mistake is one line naming its key."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0, ROOT

import gid_pin as gp
from gid_pin.config.config import from_mapping, load_config, load_model
from gid_pin.control.compensation import Compensated
from gid_pin.control.task.objectives import JointLimits, Posture
from gid_pin.dynamics.frames import frame_id, frame_position
from gid_pin.errors import ConfigError
from gid_pin.sim.run import Run

PANDA_TASK = ROOT / "configs" / "panda_task.yaml"


def _task(**task):
    base = {"frame": PANDA_FRAME, "origin": "start",
            "reference": {"type": "circle", "center": [0, 0.1, 0.05], "radius": 0.1, "frequency": 0.2}}  # fmt: skip
    base.update(task)
    return base


def _mapping(task=None, controller=None, **sections):
    data = {"robot": {"locked_joints": {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}},
            "task": _task() if task is None else task, "initial": {"q": list(PANDA_X0)},
            "controller": {"type": "gid"} if controller is None else controller,
            "simulation": {"duration": 0.3, "control_rate": 1000, "plant_dt": 1e-4}}  # fmt: skip
    data.update(sections)
    return data


def test_the_shipped_panda_task_config_builds_the_issues_circle(panda):
    cfg = load_config(PANDA_TASK)
    run = cfg.build(panda)
    assert isinstance(run, Run) and run.options.mode == "sampled"
    assert isinstance(run.controller, Compensated)  # the sampled default: observer and coulomb
    assert [m.name for m in run.controller.mechanisms] == ["observer", "coulomb"]
    ctl = run.controller.inner
    assert isinstance(ctl, gp.TaskSpaceGIDController) and ctl.frame == PANDA_FRAME
    assert [type(o) for o in ctl.objectives[:2]] == [Posture, JointLimits]
    np.testing.assert_allclose(ctl.objectives[0].nominal, PANDA_X0)
    x0 = frame_position(panda, frame_id(panda, PANDA_FRAME), run.q0)
    start = ctl.reference(0.0)
    np.testing.assert_allclose(start.x - x0, [0.0, 0.0, 0.05], atol=1e-12)  # the start 5 cm above the hand
    np.testing.assert_allclose(np.linalg.norm(start.xd), 2 * np.pi * 0.2 * 0.1, rtol=1e-12)


@pytest.mark.parametrize("kind", ["gid", "operational_space", "cartesian_impedance", "task_qp", "pink_gid"])
def test_every_task_controller_type_runs_the_config(panda, kind):
    """0.3 s of the circle from 5 cm off: each type is bounded and has closed part of the gap."""
    if kind in ("task_qp", "pink_gid"):
        pytest.importorskip({"task_qp": "proxsuite", "pink_gid": "pink"}[kind])
    cfg = from_mapping(_mapping(controller={"type": kind, "compensation": "none"}))
    run = cfg.build(panda)
    assert getattr(run.controller, "inner", run.controller).name == kind  # inside the URDF friction's wrapper
    res = run.simulate()
    assert res.status == "ok", res.message
    assert res.e_x_norm[-1] < 0.5 * res.e_x_norm[0]


def test_without_initial_q_the_start_is_the_inverse_kinematics_of_the_paths_start(panda):
    data = _mapping(task=_task(origin="world", reference={"type": "hold", "point": [0.4, 0.1, 0.5]}))
    del data["initial"]
    run = from_mapping(data).build(panda)
    x = frame_position(panda, frame_id(panda, PANDA_FRAME), run.q0)
    assert np.linalg.norm(x - [0.4, 0.1, 0.5]) <= 1e-9
    lo, hi = panda.position_bounds()
    assert np.all(panda.coordinates(run.q0) >= lo) and np.all(panda.coordinates(run.q0) <= hi)


def test_a_path_the_frame_cannot_reach_is_a_one_line_error(panda):
    data = _mapping(task=_task(origin="world", reference={"type": "hold", "point": [3.0, 0.0, 0.5]}))
    del data["initial"]
    with pytest.raises(ConfigError, match=r"task\.reference: expected a path whose start the frame reaches "
                       r"\(inverse kinematics: frame 'panda_hand' stays .* m from \[3\.0, 0\.0, 0\.5\]"):
        from_mapping(data).build(panda)


@pytest.mark.parametrize("kind, keys, at_1s", [
    ("line", {"start": [0, 0, 0], "goal": [0, 0.1, 0], "duration": 2.0}, [0, 0.05, 0]),
    ("waypoints", {"points": [[0, 0, 0], [0, 0.1, 0], [0, 0.1, 0.1]], "durations": 1.0}, [0, 0.1, 0]),
    ("hold", {"point": [0, 0, 0.02]}, [0, 0, 0.02]),
    ("expression", {"expressions": ["0", "0.05*sin(t)", "0.01*t"]}, [0, 0.05 * np.sin(1.0), 0.01]),
])  # fmt: skip
def test_each_path_type_is_read_relative_to_the_start(panda, kind, keys, at_1s):
    run = from_mapping(_mapping(task=_task(reference={"type": kind, **keys}))).build(panda)
    x0 = frame_position(panda, frame_id(panda, PANDA_FRAME), run.q0)
    np.testing.assert_allclose(run.controller.inner.reference(1.0).x - x0, at_1s, atol=1e-12)


@pytest.mark.parametrize("change, needle", [
    ({"task": {"reference": {"type": "hold", "point": [0, 0, 0]}}}, "task.frame: expected a link of the URDF"),
    ({"task": _task(kind="pose6")}, "task.kind: expected position (the frame's origin) or pose"),
    ({"task": _task(origin="base")}, "task.origin: expected world"),
    ({"task": _task(bogus=1)}, "task.bogus: expected a known key of task"),
    ({"task": _task(reference={"type": "spiral"})}, "task.reference.type: expected one of circle, line, waypoints"),
    ({"task": _task(reference={"type": "circle", "radius": 0.1, "frequency": 1})},
     "task.reference.center: expected this key for a circle path"),
    ({"task": _task(reference={"type": "circle", "center": [0, 0], "radius": 0.1, "frequency": 1})},
     "task.reference.center: expected a list of 3 numbers [m]"),
    ({"task": _task(reference={"type": "circle", "center": [0, 0, 0], "radius": -1, "frequency": 1})},
     "task.reference.radius: expected a number > 0"),
    ({"task": _task(reference={"type": "hold", "point": [0, 0, 0], "radius": 1})},
     "task.reference.radius: expected a key of a hold path (point)"),
    ({"task": _task(reference={"type": "expression", "expressions": ["t", "sin(", "0"]})}, "task.reference."),
    ({"task": _task(W=[[1, 0], [0, 1]])}, "task.W: expected a number > 0 (W = number * I) or a 3x3"),
    ({"task": _task(W=[[1, 0, 0], [0, -1, 0], [0, 0, 1]])}, "task.W: expected"),
    ({"task": _task(objectives={"postur": {}})}, "task.objectives.postur: expected an objective (posture, "),
    ({"task": _task(objectives={"posture": {"weight": -1}})}, "task.objectives.posture.weight: expected a "
                                                               "number > 0"),
    ({"task": _task(objectives={"posture": {"gain": 1}})}, "task.objectives.posture.gain: expected a key of "
                                                           "posture (weight, nominal)"),
    ({"controller": {"type": "gid", "Q": 40}}, "controller.Q: expected no key of the joint-space law in a task "
                                               "config"),
    ({"controller": {"type": "computed_torque"}}, "controller.type: expected one of gid, operational_space, "
                                                  "cartesian_impedance, task_qp, pink_gid in a task config"),
    ({"controller": {"type": "gid", "compensation": "integral"}}, "controller.compensation: expected observer, "
                                                                   "coulomb, none in a task config"),
    ({"controller": {"type": "gid", "guard": "handoff"}}, "controller.guard: expected one of feedforward, none"),
    ({"controller": {"type": "operational_space", "kp": -4}}, "controller.kp: expected a number > 0"),
    ({"reference": {"type": "sinusoid"}}, "reference: expected no joint reference in a task config"),
    ({"simulation": {"mode": "continuous"}}, "simulation.mode: expected sampled in a task config"),
])  # fmt: skip
def test_a_bad_task_config_is_one_line_naming_its_key(change, needle):
    data = _mapping()
    data.update(change)
    with pytest.raises(ConfigError) as info:
        from_mapping(data)
    msg = str(info.value)
    assert needle in msg and "\n" not in msg, msg
    assert msg.startswith("<config>: ")


def test_a_frame_the_urdf_does_not_have_names_the_key_and_the_links(panda):
    cfg = from_mapping(_mapping(task=_task(frame="hand")))
    with pytest.raises(ConfigError, match=r"task\.frame: expected a link of .*panda\.urdf \(.*panda_hand.*\), got "
                       r"'hand'"):  # fmt: skip
        cfg.build(panda)


def test_the_ur5_task_config_tracks_with_its_three_free_joints():
    """2 s of configs/ur5_task.yaml on the Pinocchio plant: the circle's start reached, the error within 1e-3 m over
    the last second (measured 2.4e-5)."""
    cfg = load_config(ROOT / "configs" / "ur5_task.yaml", ["simulation.duration=2"])
    robot = load_model(gp.find_robot("ur5").urdf, cfg)
    res = cfg.build(robot).simulate()
    assert res.status == "ok" and res.frame == "tool0"
    assert res.tail_max(1.0) < 1e-3


def test_empty_objectives_drop_the_potentials_and_keep_the_self_motions_damping(panda):
    """`objectives: {}`: no posture and no limits; the controller still adds its Damping (docs/task_space.md)."""
    from gid_pin.control.task.objectives import Damping

    run = load_config(ROOT / "configs" / "panda_task.yaml", ["task.objectives={}",
                                                             "controller.compensation=none"]).build(panda)  # fmt: skip
    law = getattr(run.controller, "inner", run.controller)
    assert [type(o) for o in law.objectives] == [Damping]
