"""urdf_check: yourdfpy's parse, and the refusals of a URDF that is not a physical tree."""

from __future__ import annotations

import warnings

import pytest
from conftest import RP_URDF

import gid_pin as gp
from gid_pin.dynamics.urdf_check import check_urdf, mimic_joints
from gid_pin.errors import URDFError, URDFWarning


def test_the_rp_arm_passes_and_is_yourdfpys_robot():
    robot = check_urdf(RP_URDF)
    assert [j.name for j in robot.joints] == ["theta", "d"]
    assert robot.links[1].inertial.mass == pytest.approx(10.5)


def test_every_fixed_base_model_of_example_robot_data_passes_or_names_its_link():
    """The checks on real URDFs: which pass, which carry a non-physical inertia on a moving link."""
    refused = {}
    for name in gp.robot_names():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", URDFWarning)
            try:
                check_urdf(gp.find_robot(name).urdf)
            except URDFError as exc:
                refused[name] = str(exc)
    # measured: only hands whose finger inertias break the triangle inequality
    assert set(refused) == {"allegro_right_hand", "allegro_left_hand", "alex_psyonic_hands"}, refused
    assert all("triangle inequality" in why and "robot.nonphysical_inertia: warn" in why for why in refused.values())


def test_a_non_physical_inertia_welded_to_the_base_is_a_warning():
    with pytest.warns(URDFWarning, match="base_antenna_left_link.*welded to the base"):
        check_urdf(gp.find_robot("tiago").urdf)


def test_warn_accepts_a_moving_non_physical_inertia_with_a_warning():
    urdf = gp.find_robot("allegro_right_hand").urdf
    with pytest.warns(URDFWarning, match="triangle inequality.*nonphysical_inertia: warn"):
        check_urdf(urdf, nonphysical_inertia="warn")


def test_a_locked_joint_counts_as_welded(tmp_path):
    text = RP_URDF.read_text().replace('ixx="0.5" ixy="0" ixz="0" iyy="15"', 'ixx="40" ixy="0" ixz="0" iyy="15"')
    p = tmp_path / "bad.urdf"
    p.write_text(text)
    with pytest.raises(URDFError, match="link 'arm2'.*triangle"):
        check_urdf(p)
    with pytest.raises(URDFError, match="link 'arm2'"):
        check_urdf(p, locked_joints=("d",))  # arm2 still turns with theta
    with pytest.warns(URDFWarning, match="link 'arm2'.*welded to the base"):
        check_urdf(p, locked_joints=("theta", "d"))


def test_mimic_joints_come_from_yourdfpy():
    robot = check_urdf(gp.find_robot("panda").urdf)
    assert mimic_joints(robot) == {"panda_finger_joint2": "panda_finger_joint1"}
