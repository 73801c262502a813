"""Armature (gid_pin/dynamics/armature.py): the URDF's motor_inertia x gear_ratio^2 read, a config's value set, and
Pinocchio's model.armature reaching CRBA, ABA, the compiled core and the MuJoCo plant."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, RP_URDF

import gid_pin as gp
from gid_pin.dynamics.armature import armature_of, declared_armature
from gid_pin.sim.plants import PinocchioPlant, PlantSpec


def _fr3_urdf():
    pytest.importorskip("franky_sim")
    return gp.find_robot("fr3").urdf


FINGERS = {"fr3_finger_joint1": 0.0, "fr3_finger_joint2": 0.0}


def test_the_urdfs_motor_inertia_and_gear_ratio_give_the_armature():
    declared = declared_armature(_fr3_urdf())
    assert declared["fr3_joint1"] == pytest.approx(4.206399e-05 * 120.0**2)  # 0.606 kg m^2
    assert declared["fr3_joint7"] == pytest.approx(3.211626e-05 * 80.0**2)  # 0.206
    robot = gp.load_urdf(_fr3_urdf(), FINGERS)
    np.testing.assert_allclose(robot.model.armature, [declared[j] for j in robot.joint_names])
    assert not gp.load_urdf(_fr3_urdf(), FINGERS, armature="none").model.armature.any()
    assert not gp.load_urdf(RP_URDF).model.armature.any()  # a URDF that declares none


def test_the_armature_is_on_ms_diagonal_in_crba_and_aba_and_the_core():
    r0 = gp.load_urdf(RP_URDF, armature="none")
    r1 = gp.load_urdf(RP_URDF, armature=[0.3, 0.2])
    q, u, F = r0.configuration(np.array([0.4, 1.2])), np.array([0.3, -0.2]), np.array([5.0, -3.0])
    np.testing.assert_allclose(r1.mass_matrix(q) - r0.mass_matrix(q), np.diag([0.3, 0.2]), atol=1e-12)
    a1 = r1.forward_dynamics(q, u, F)
    np.testing.assert_allclose(r1.mass_matrix(q) @ a1 + r1.coriolis(q, u) + r1.gravity(q), F, atol=1e-10)
    ref = gp.PaperRPReference()
    p = gp.GIDParameters(Q=6 * np.eye(2))
    fast, slow = gp.GIDController(r1, ref, p), gp.GIDController(r1, ref, p, implementation="reference")
    s0 = gp.GIDController(r0, ref, p)(0.0, q, u, ref(0.0).qd)
    s1, s2 = fast(0.0, q, u, ref(0.0).qd), slow(0.0, q, u, ref(0.0).qd)
    np.testing.assert_allclose(s1.F, s2.F, atol=1e-10)  # the compiled core reads the model's armature
    assert np.max(np.abs(s1.F - s0.F)) > 1e-3


def test_a_plants_armature_is_added_to_the_models_and_mujoco_agrees():
    pytest.importorskip("mujoco")
    from gid_pin.sim.plants import MuJoCoPlant

    robot = gp.load_urdf(gp.find_robot("ur5").urdf)
    spec = PlantSpec(armature=(0.1, 0.2, 0.05, 0.02, 0.03, 0.01))
    plant = PinocchioPlant(robot, spec)
    np.testing.assert_allclose(plant.robot.model.armature, spec.armature)
    mj = MuJoCoPlant(robot, robot.source, {}, PlantSpec(engine="mujoco", armature=spec.armature))
    assert mj.check_against_pinocchio() <= 1e-8  # M with the armature, as MuJoCo's dof_armature


@pytest.mark.parametrize("value, expected", [(0.05, [0.05, 0.05]), ([0.1, 0.2], [0.1, 0.2]),
                                             ({"theta": 0.3, "d": 0.0}, [0.3, 0.0]), ("none", [0.0, 0.0])])
def test_robot_armature_in_a_config(value, expected):
    from gid_pin.config.config import from_mapping, load_model

    cfg = from_mapping({"controller": {"Q": 6.0}, "robot": {"armature": value}})
    np.testing.assert_allclose(load_model(RP_URDF, cfg).model.armature, expected)


@pytest.mark.parametrize("value, needle", [(-1.0, r"robot.armature: expected a number >= 0"),
                                           ([0.1], r"robot.armature: expected a list of 2 numbers \(theta, d\)"),
                                           ({"theta": 0.1}, r"robot.armature: expected a value for every joint"),
                                           ("mine", r"robot.armature: expected a number >= 0")])
def test_a_bad_armature_is_one_line_naming_the_key(value, needle):
    from gid_pin.config.config import from_mapping, load_model

    with pytest.raises(gp.ConfigError, match=needle):
        load_model(RP_URDF, from_mapping({"controller": {"Q": 6.0}, "robot": {"armature": value}}))


def test_armature_of_refuses_what_is_not_an_armature():
    with pytest.raises(gp.ParameterError):
        armature_of([0.1, -0.2], ["a", "b"])
    with pytest.raises(gp.ParameterError):
        armature_of("motors", ["a"])
    assert ROOT.is_dir()


def test_summary_json_reports_the_models_armature_and_friction_and_the_plants_added_armature(tmp_path):
    """gid-sim's summary.json ``model``: the controller's model's armature (robot.armature), the URDF's damping and
    friction of each joint, no identified file, and the plant's added rotor inertia (plant.armature)."""
    import json

    from gid_pin.cli import main

    out = tmp_path / "run"
    assert main(["--robot", "rp", "--config", "rp_sampled", "--set", "simulation.duration=0.01", "--set",
                 "robot.armature=[0.01,0.02]", "--set", "plant.armature=[0.3,0]", "--out", str(out), "--quiet",
                 "--no-plots"]) == 0  # fmt: skip
    model = json.loads((out / "summary.json").read_text())["model"]
    robot = gp.load_urdf(RP_URDF)
    assert list(model["joints"]) == robot.joint_names
    assert [model["joints"][j]["armature"] for j in robot.joint_names] == [0.01, 0.02]
    assert [model["joints"][j]["viscous"] for j in robot.joint_names] == list(robot.model.damping)
    assert model["identified"] is None
    assert model["plant_armature"] == {"theta": 0.3, "d": 0.0}
