"""Model layer: Pinocchio from urdf/rp.urdf against the hand-written (116)-(118), (124);
C_m against finite differences; other arms; refused URDFs."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import RP_URDF
from example_robot_data import robots_loader

from gid_pin.dynamics.model import load_urdf
from gid_pin.dynamics.rp_arm import RPArm
from gid_pin.errors import JointNotFound, URDFError


def random_rp_states(n=50, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield np.array([rng.uniform(-2 * np.pi, 2 * np.pi), rng.uniform(0, 3.5)]), rng.normal(scale=2, size=2)


def test_rp_model_matches_the_paper_116_118_124(rp_robot):
    arm = RPArm()
    for q, u in random_rp_states():
        np.testing.assert_allclose(rp_robot.mass_matrix(q), arm.mass_matrix(q), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(rp_robot.coriolis(q, u), arm.coriolis(q, u), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(rp_robot.gravity(q), arm.gravity(q), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(
            rp_robot.coriolis_jacobian(q, u), arm.coriolis_jacobian(q, u), rtol=1e-10, atol=1e-10
        )


def test_rp_sigma_max_and_the_printed_125(rp_robot):
    """sigma_max(C_m) from (124); the printed (125) is sqrt(2) times it (a missing 1/2)."""
    arm = RPArm()
    for q, u in random_rp_states(20, seed=1):
        s = np.linalg.svd(rp_robot.coriolis_jacobian(q, u), compute_uv=False)[0]
        assert arm.coriolis_jacobian_norm(q, u) == pytest.approx(s, rel=1e-10)
        assert arm.coriolis_jacobian_norm_as_printed(q, u) == pytest.approx(np.sqrt(2) * s, rel=1e-10)


def test_rp_urdf_inertias_are_physically_valid():
    import xml.etree.ElementTree as ET

    for inertia in ET.parse(RP_URDF).getroot().iter("inertia"):
        I = sorted(float(inertia.get(k)) for k in ("ixx", "iyy", "izz"))
        assert I[0] > 0 and I[2] <= I[0] + I[1]


def test_rp_arm_falls_under_gravity_as_118_says(rp_robot):
    """ABA with zero force: u_dot = -M^-1 (C + G), from (3)."""
    arm = RPArm()
    for q, u in random_rp_states(10, seed=2):
        expected = -np.linalg.solve(arm.mass_matrix(q), arm.coriolis(q, u) + arm.gravity(q))
        np.testing.assert_allclose(rp_robot.forward_dynamics(q, u, np.zeros(2)), expected, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", ["ur5", "panda", "double_pendulum_continuous"])
def test_coriolis_jacobian_matches_finite_differences(name):
    locked = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0} if name == "panda" else None
    robot = load_urdf(robots_loader.ROBOTS[name]().df_path, locked)
    rng = np.random.default_rng(5)
    q = robot.configuration(rng.uniform(-1, 1, robot.nv))
    u = rng.normal(size=robot.nv)
    h = 1e-6
    fd = np.column_stack(
        [(robot.coriolis(q, u + h * e) - robot.coriolis(q, u - h * e)) / (2 * h) for e in np.eye(robot.nv)]
    )
    np.testing.assert_allclose(robot.coriolis_jacobian(q, u), 0.5 * fd, atol=1e-6)
    M = robot.mass_matrix(q)
    np.testing.assert_allclose(M, M.T)
    assert np.linalg.eigvalsh(M)[0] > 0


def test_continuous_joints_work_in_the_tangent_space():
    robot = load_urdf(robots_loader.ROBOTS["double_pendulum_continuous"]().df_path)
    assert (robot.nq, robot.nv) == (4, 2)
    x = np.array([3.0, -3.0])
    q = robot.configuration(x)
    np.testing.assert_allclose(robot.coordinates(q), x)
    q_r = robot.configuration([-3.0, 3.0])
    # the error goes the short way round the circle: 3 - (-3) = 6 = -0.283 mod 2 pi
    np.testing.assert_allclose(robot.difference(q_r, q), [6 - 2 * np.pi, -(6 - 2 * np.pi)], atol=1e-12)


def test_locked_joints_and_gravity(rp_robot):
    locked = load_urdf(RP_URDF, locked_joints={"d": 2.0})
    assert locked.joint_names == ["theta"]
    M = locked.mass_matrix(locked.configuration([0.3]))
    assert M[0, 0] == pytest.approx(10.5 + 30 + 15 + 7 * 2.0**2)
    flat = load_urdf(RP_URDF, gravity=[0, 0, 0])
    assert np.all(flat.gravity(flat.configuration([0.3, 2.0])) == 0)
    with pytest.raises(JointNotFound, match="valid joints: theta, d"):
        load_urdf(RP_URDF, locked_joints={"elbow": 0.0})


# --------------------------------------------------------- refused URDFs
def write(tmp_path, text, name="bad.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return p


def rp_text(**replace):
    text = RP_URDF.read_text()
    for old, new in replace.items():
        text = text.replace(old, new)
    return text


def test_missing_file(tmp_path):
    with pytest.raises(URDFError, match="no such file"):
        load_urdf(tmp_path / "nope.urdf")


def test_malformed_xml(tmp_path):
    with pytest.raises(URDFError, match="not well-formed XML"):
        load_urdf(write(tmp_path, "<robot name='x'><link name='a'></robot>"))


def test_non_numeric_mass_names_the_link(tmp_path):
    p = write(tmp_path, rp_text(**{'<mass value="7"/>': '<mass value="heavy"/>'}))
    with pytest.raises(URDFError, match="link 'arm2'.*mass"):
        load_urdf(p)


def test_zero_mass_link_is_refused(tmp_path):
    text = rp_text(**{'<mass value="7"/>': '<mass value="0"/>'})
    text = text.replace(
        'ixx="0.5" ixy="0" ixz="0" iyy="15" iyz="0" izz="15"', 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'
    )
    with pytest.raises(URDFError, match="not positive definite.*joint 'd' moves no mass"):
        load_urdf(write(tmp_path, text))


def test_floating_base_is_refused(tmp_path):
    text = rp_text(**{'<joint name="theta" type="revolute">': '<joint name="theta" type="floating">'})
    with pytest.raises(URDFError, match="joint 'theta' is a floating base"):
        load_urdf(write(tmp_path, text))


def test_a_joint_to_a_missing_link_is_refused_before_pinocchio(tmp_path):
    text = rp_text(**{'<parent link="world"/>': '<parent link="nowhere"/>'})
    with pytest.raises(URDFError, match="joint 'theta': its parent 'nowhere' is not a link"):
        load_urdf(write(tmp_path, text))


def test_wrong_vector_size(rp_robot):
    from gid_pin.errors import DimensionError

    with pytest.raises(DimensionError, match="expected 2 values"):
        rp_robot.configuration([1.0, 2.0, 3.0])
