"""Robots by name from example-robot-data."""

from __future__ import annotations

import pytest

import gid_pin as gp
from gid_pin.dynamics.packages import package_dirs_for
from gid_pin.dynamics.robots import UnknownRobot, find_robot, robot_names


def test_names_are_the_fixed_base_urdf_models():
    names = robot_names()
    assert {"panda", "ur5", "double_pendulum_continuous", "talos_arm"} <= set(names)
    # free-flyer models are not arms with a fixed base
    assert not {"talos", "anymal", "solo12", "go1"} & set(names)


def test_find_robot_gives_an_existing_urdf_and_package_dirs_that_resolve_its_meshes():
    entry = find_robot("panda")
    assert entry.urdf.is_file() and entry.urdf.suffix == ".urdf"
    text = entry.urdf.read_text()
    mesh = text.split('filename="package://', 1)[1].split('"', 1)[0]  # e.g. example-robot-data/robots/...
    name, rest = mesh.split("/", 1)  # package://NAME/rest resolves in the package's own directory
    assert name == "example-robot-data"
    assert [d.name for d in entry.package_dirs] == ["example-robot-data"]
    assert any((d / rest).is_file() for d in entry.package_dirs), mesh
    assert [d.name for d in package_dirs_for(entry.urdf)] == ["example-robot-data"]  # nothing wider
    assert any((d / rest).is_file() for d in package_dirs_for(entry.urdf)), mesh


def test_unknown_name_lists_the_valid_ones():
    with pytest.raises(UnknownRobot) as err:
        find_robot("pandaa")
    msg = str(err.value)
    assert "'pandaa'" in msg and "panda" in msg and "ur5" in msg and "\n" not in msg


def test_mimic_joints_are_refused_unless_locked():
    urdf = find_robot("panda").urdf
    with pytest.raises(gp.URDFError, match="'panda_finger_joint2' mimics 'panda_finger_joint1'") as err:
        gp.load_urdf(urdf)
    assert err.value.joint == "panda_finger_joint2" and err.value.related == ("panda_finger_joint1",)
    robot = gp.load_urdf(urdf, {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    assert robot.nv == 7 and all(n.startswith("panda_joint") for n in robot.joint_names)


def test_a_joint_that_moves_no_mass_is_named():
    with pytest.raises(gp.URDFError, match="moves no mass") as err:
        gp.load_urdf(find_robot("bravo7_gripper").urdf)
    assert err.value.joint == "bravo_finger1_joint"


def test_load_with_locks_locks_exactly_what_blocks_loading():
    from gid_pin.dynamics.robots import load_with_locks

    robot, locked, reasons = load_with_locks(find_robot("panda").urdf)
    assert locked == {"panda_finger_joint2": 0.0, "panda_finger_joint1": 0.0} and reasons == ["mimic"]
    assert robot.nv == 7
    robot, locked, reasons = load_with_locks(find_robot("ur5").urdf)
    assert locked == {} and reasons == [] and robot.nv == 6
    _, locked, reasons = load_with_locks(find_robot("bravo7_gripper").urdf)
    assert "bravo_finger1_joint" in locked and set(reasons) == {"no mass"}


def test_ur3_is_the_ur3_not_example_robot_datas_ur5():
    """example-robot-data 4.x maps "ur3" to its UR5 loader: gid_pin names the UR3's own URDF (LOADER_FIXES)."""
    ur3, ur5 = find_robot("ur3"), find_robot("ur5")
    assert ur3.urdf.name == "ur3_robot.urdf" and ur3.urdf.is_file()
    m3 = sum(i.mass for i in gp.load_urdf(ur3.urdf).model.inertias)
    m5 = sum(i.mass for i in gp.load_urdf(ur5.urdf).model.inertias)
    assert m3 < 0.7 * m5, (m3, m5)  # the UR3's links: 10.6 kg, the UR5's 21.0 kg (measured)
