"""Config validation: each kind of bad config gets one message naming the file, the key and what was expected."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml
from conftest import RP_CONFIG

import gid_pin as gp
from gid_pin.config.config import SCHEMA, from_mapping, load_config
from gid_pin.errors import ConfigError

BASE = yaml.safe_load(RP_CONFIG.read_text())


def config_file(tmp_path, edit=None, text=None):
    data = copy.deepcopy(BASE)
    if edit:
        edit(data)
    p = tmp_path / "case.yaml"
    p.write_text(text if text is not None else yaml.safe_dump(data))
    return p


def load_and_build(path, robot):
    return load_config(path).build(robot)


def test_the_rp_config_builds_the_papers_example(rp_robot):
    """configs/rp.yaml is section 12 as printed: Q = 60 I of (126), guard none, continuous, no compensation."""
    run = load_and_build(RP_CONFIG, rp_robot)
    prm = run.controller.params  # the bare GID controller: nothing wraps it in the continuous mode
    assert (prm.a1, prm.a2, prm.gamma, prm.p, prm.beta, prm.delta) == (7, 4, 100, 4, 0.6, 0.1)
    assert prm.guard == "none" and run.options.mode == "continuous"
    np.testing.assert_array_equal(prm.Q, 60 * np.eye(2))
    np.testing.assert_allclose(rp_robot.coordinates(run.q0), [-np.pi / 2, 2.8])
    np.testing.assert_array_equal(run.u0, [0.4, -0.2])
    assert run.options.duration == 40 and run.options.dt == 1e-3


def test_the_rp_sampled_config_is_the_default_controller_on_the_papers_arm(rp_robot):
    from gid_pin.control.compensation import Compensated, MomentumObserver, ReversalCoulomb

    run = load_and_build(RP_CONFIG.parent / "rp_sampled.yaml", rp_robot)
    assert isinstance(run.controller, Compensated) and run.options.mode == "sampled"
    assert [type(m) for m in run.controller.mechanisms] == [MomentumObserver, ReversalCoulomb]
    prm = run.controller.inner.params
    assert prm.guard == "feedforward" and (prm.a1, prm.a2) == (4.5, 4.5)
    np.testing.assert_allclose(rp_robot.coordinates(run.q0), [-np.pi / 2, 2.8])


def set_(path, value):
    def edit(d):
        node = d
        *head, last = path
        for k in head:
            node = node.setdefault(k, {})
        node[last] = value

    return edit


def delete(path):
    def edit(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]

    return edit


BAD = [
    ("unknown section", set_(["controlr"], {}), "controlr", "known section"),
    ("unknown key", set_(["controller", "gain"], 3), "controller.gain", "known key of controller"),
    ("missing section", delete(["controller"]), "controller", "present"),
    ("a1 <= 0", set_(["controller", "a1"], 0), "controller.a1", "> 0"),
    ("a2 < 0", set_(["controller", "a2"], -4), "controller.a2", "> 0"),
    ("wrong type", set_(["controller", "a1"], "fast"), "controller.a1", "a number"),
    ("bool is no number", set_(["controller", "p"], True), "controller.p", "a number"),
    ("delta makes h = 1", set_(["controller", "delta"], 0), "controller.delta", "h(delta)"),
    ("delta makes h = 2", set_(["controller", "delta"], -1), "controller.delta", "h(delta)"),
    ("Q not symmetric", set_(["controller", "Q"], [[60, 1], [0, 60]]), "controller.Q", "symmetric"),
    ("Q not positive definite", set_(["controller", "Q"], [[1, 2], [2, 1]]), "controller.Q", "positive definite"),
    ("Q negative scalar", set_(["controller", "Q"], -60), "controller.Q", "> 0"),
    ("Q wrong size", set_(["controller", "Q"], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]), "controller.Q", "2x2"),
    ("Q missing", delete(["controller", "Q"]), "controller.Q", "positive definite"),
    ("p < 1", set_(["controller", "p"], 0.5), "controller.p", ">= 1"),
    ("beta < 0", set_(["controller", "beta"], -0.1), "controller.beta", ">= 0"),
    ("bad reading", set_(["controller", "nullspace_gain"], "both"), "controller.nullspace_gain", "projected, literal"),
    ("initial q wrong size", set_(["initial", "q"], [0.0]), "initial.q", "list of 2 numbers (theta, d)"),
    ("initial u by an unknown joint", set_(["initial", "u"], {"theta": 0, "elbow": 0}), "initial.u.elbow", "joint"),
    ("initial q missing a joint", set_(["initial", "q"], {"theta": 0}), "initial.q", "missing d"),
    ("initial q depends on t", set_(["initial", "q"], ["t", 2.8]), "initial.q[0]", "constant"),
    ("reference type", set_(["reference", "type"], "circle"), "reference.type", "paper_rp, sinusoid"),
    ("reference key of another type", set_(["reference", "amplitude"], 1), "reference.amplitude", "paper_rp"),
    (
        "bad expression",
        lambda d: d.__setitem__("reference", {"type": "expression", "expressions": ["sin(t", "1"]}),
        "reference.expressions[0]",
        "expression in t",
    ),
    (
        "expression for an unknown joint",
        lambda d: d.__setitem__("reference", {"type": "expression", "expressions": {"theta": "t", "x": "1"}}),
        "reference.expressions.x",
        "joint",
    ),
    (
        "quintic without goal",
        lambda d: d.__setitem__("reference", {"type": "quintic", "start": [0, 1], "duration": 2}),
        "reference.goal",
        "quintic",
    ),
    ("integrator", set_(["simulation", "integrator"], "euler"), "simulation.integrator", "rk4, adaptive"),
    ("dt > duration", set_(["simulation", "dt"], 100), "simulation.dt", "<= duration"),
    ("log interval", set_(["simulation", "log_interval"], 0.0015), "simulation.log_interval", "multiple of dt"),
    ("gravity size", set_(["robot", "gravity"], [0, -9.81]), "robot.gravity", "3 numbers"),
]


@pytest.mark.parametrize("case, edit, key, expected", BAD, ids=[b[0] for b in BAD])
def test_bad_config_names_file_key_and_expectation(tmp_path, rp_robot, case, edit, key, expected):
    path = config_file(tmp_path, edit)
    with pytest.raises(Exception) as info:
        load_and_build(path, rp_robot)
    msg = str(info.value)
    assert str(path) in msg
    assert key in msg and expected in msg, msg
    assert "\n" not in msg


def test_locked_joint_error_comes_from_the_model(tmp_path):
    from gid_pin.dynamics.model import load_urdf
    from gid_pin.errors import JointNotFound

    cfg = load_config(config_file(tmp_path, set_(["robot", "locked_joints"], {"elbow": 0})))
    with pytest.raises(JointNotFound, match="robot.locked_joints: joint 'elbow'"):
        load_urdf(RP_CONFIG.parents[1] / "urdf" / "rp.urdf", cfg.locked_joints)


def test_yaml_syntax_error_gives_the_line(tmp_path):
    path = config_file(tmp_path, text="controller:\n  a1: [1, 2\n  a2: 3\n")
    with pytest.raises(ConfigError, match=r"valid YAML \(a parse error at line \d"):
        load_config(path)


def test_top_level_must_be_a_mapping(tmp_path):
    with pytest.raises(ConfigError, match="YAML mapping"):
        load_config(config_file(tmp_path, text="- 1\n- 2\n"))


def test_missing_config_file(tmp_path):
    with pytest.raises(ConfigError, match="existing YAML file"):
        load_config(tmp_path / "none.yaml")


def test_joint_mappings_and_constant_expressions_are_accepted(tmp_path, rp_robot):
    def edit(d):
        d["initial"] = {"q": {"d": 2.8, "theta": "-pi/2"}, "u": {"theta": 0.4, "d": -0.2}}
        d["reference"] = {"type": "expression", "expressions": {"theta": "pi*sin(pi/6*t)", "d": 1}}
        d["controller"]["Q"] = [[60, 0], [0, 60]]

    run = load_and_build(config_file(tmp_path, edit), rp_robot)
    np.testing.assert_allclose(rp_robot.coordinates(run.q0), [-np.pi / 2, 2.8])
    assert run.controller.reference(3.0).q[1] == 1.0


def test_schema_lists_the_sections():
    assert set(SCHEMA) == {"robot", "reference", "initial", "controller", "simulation", "design", "plant", "loop",
                           "task", "safety"}


@pytest.mark.parametrize(
    "edit, key, expected",
    [
        (set_(["design", "samples"], 0), "design.samples", "integer >= 1"),
        (set_(["design", "velocity_bound"], [1.0]), "design.velocity_bound", "list of 2 numbers"),
        (set_(["design", "velocity_bound"], [1.0, -1.0]), "design.velocity_bound", ">= 0"),
        (lambda d: d.__setitem__("design", {"q_lower": [0, 1], "q_upper": [1, 0]}), "design.q_upper", "q_lower"),
    ],
)
def test_bad_design_section(tmp_path, rp_robot, edit, key, expected):
    cfg = load_config(config_file(tmp_path, edit))
    with pytest.raises(ConfigError) as info:
        cfg.design_options(rp_robot)
    assert key in str(info.value) and expected in str(info.value)


def test_design_section_is_read(tmp_path, rp_robot):
    cfg = load_config(config_file(tmp_path, set_(["design", "velocity_bound"], ["pi^2/6", 1.0])))
    assert cfg.design_options(rp_robot)["velocity_bound"] == pytest.approx([np.pi**2 / 6, 1.0])


def test_a_sinusoid_about_the_start_takes_initial_q_and_needs_it(tmp_path):
    """reference.offset: start is the run's start (initial.q); without initial.q it is a one-line error."""
    from conftest import RP_URDF

    robot = gp.load_urdf(RP_URDF)
    base = {"controller": {"Q": 6.0}, "reference": {"type": "sinusoid", "offset": "start", "amplitude": 0.1,
                                                    "frequency": 0.2}}  # fmt: skip
    run = from_mapping({**base, "initial": {"q": [0.3, 1.2]}}).build(robot)
    np.testing.assert_allclose(run.controller.reference(0.0).q, [0.3, 1.2])
    with pytest.raises(gp.ConfigError, match=r"reference.offset: expected initial.q to be given .* for 'start'"):
        from_mapping(base).build(robot)


def test_a_robot_plant_refuses_initial_u_and_simulation_only_keys_before_connecting():
    from conftest import RP_URDF

    robot = gp.load_urdf(RP_URDF)
    base = {"controller": {"Q": 6.0}, "simulation": {"mode": "sampled"},
            "plant": {"engine": "franka", "host": "127.0.0.1"}}  # fmt: skip
    with pytest.raises(gp.ConfigError, match=r"plant.mass_scale: expected a key of a simulated plant"):
        from_mapping({**base, "plant": {**base["plant"], "mass_scale": 1.1}})
    with pytest.raises(gp.ConfigError, match=r"plant.host: expected plant.engine: franka"):
        from_mapping({**base, "plant": {"host": "127.0.0.1"}})
    with pytest.raises(gp.ConfigError, match=r"initial.u: expected no initial.u with plant.engine franka"):
        from_mapping({**base, "initial": {"u": [0, 0]}}).build(robot)
