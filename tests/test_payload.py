"""A payload in the controller's model (gid_pin/dynamics/payload.py, robot.payload): for a point mass m at a
point p of a link, M(q) gains m J_p^T J_p and G(q) gains -m J_p^T g (J_p the point's linear Jacobian), exactly;
a body's own inertia adds J_w^T I J_w; on a Franka its centre of mass goes to libfranka in the flange frame."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.dynamics.payload import BodyPayload, with_payload
from gid_pin.errors import GIDError, ParameterError


@pytest.fixture(scope="module")
def fr3():
    return load_model(gp.find_robot("fr3").urdf, load_config(ROOT / "configs" / "fr3.yaml"))


def _point_jacobian(robot, q, link, com):
    """The linear and angular Jacobians (world frame) of the point ``com`` of ``link``."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    f = model.getFrameId(link)
    pin.computeJointJacobians(model, data, q)
    J = pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)  # at the frame's origin
    r = data.oMf[f].rotation @ np.asarray(com)
    Jv = J[:3] - pin.skew(r) @ J[3:]  # the point's velocity: v_o + w x r
    return Jv, J[3:], data.oMf[f].rotation


@pytest.mark.parametrize("link", ["fr3_hand", "fr3_link5"])
def test_a_point_mass_adds_m_jt_j_to_m_and_its_weight_to_g(fr3, link):
    m, com = 1.3, (0.02, -0.01, 0.05)
    carried = with_payload(fr3, BodyPayload(link, m, com))
    rng = np.random.default_rng(0)
    lo, hi = fr3.position_bounds()
    for _ in range(5):
        q = fr3.configuration(rng.uniform(lo + 0.2, hi - 0.2))
        Jv, _, _ = _point_jacobian(fr3, q, link, com)
        g = fr3.model.gravity.linear
        assert np.allclose(carried.mass_matrix(q) - fr3.mass_matrix(q), m * Jv.T @ Jv, atol=1e-10)
        assert np.allclose(carried.gravity(q) - fr3.gravity(q), -m * Jv.T @ g, atol=1e-9)


def test_a_bodys_own_inertia_adds_jw_t_i_jw(fr3):
    I_c = np.diag([0.01, 0.02, 0.03])
    body = BodyPayload("fr3_hand", 0.5, (0.0, 0.0, 0.04), ((0.01, 0, 0), (0, 0.02, 0), (0, 0, 0.03)))
    carried = with_payload(fr3, body)
    q = fr3.neutral
    Jv, Jw, R = _point_jacobian(fr3, q, "fr3_hand", (0.0, 0.0, 0.04))
    expected = 0.5 * Jv.T @ Jv + Jw.T @ (R @ I_c @ R.T) @ Jw
    assert np.allclose(carried.mass_matrix(q) - fr3.mass_matrix(q), expected, atol=1e-10)


def test_on_a_franka_the_centre_of_mass_goes_in_the_flange_frame(fr3):
    from gid_pin.sim.plants.franka import flange_load

    mass, com, inertia = flange_load(fr3, BodyPayload("fr3_link8", 1.0, (0.01, 0.02, 0.03)))
    assert mass == 1.0 and com == pytest.approx([0.01, 0.02, 0.03]) and inertia == pytest.approx([0.0] * 9)
    _, com7, _ = flange_load(fr3, BodyPayload("fr3_link7", 1.0, (0.0, 0.0, 0.2)))
    assert com7 == pytest.approx([0.0, 0.0, 0.2 - 0.107], abs=1e-9)  # link8 is 0.107 m along link7's z


def test_the_config_gives_the_model_its_payload_and_a_bad_one_is_one_line(fr3):
    cfg = load_config(ROOT / "configs" / "fr3.yaml", ["robot.payload={mass: 1.0, com: [0, 0, 0.05], link: fr3_hand}"])
    carried = load_model(gp.find_robot("fr3").urdf, cfg)
    assert carried.payload.mass == 1.0 and not np.allclose(carried.gravity(fr3.neutral), fr3.gravity(fr3.neutral))
    default = load_model(gp.find_robot("fr3").urdf, load_config(ROOT / "configs" / "fr3.yaml",
                                                                ["robot.payload={mass: 1.0}"]))  # fmt: skip
    assert default.payload.link == "fr3_link7"  # the link the last joint moves
    for bad, key in (("robot.payload={mass: -1}", "at mass"), ("robot.payload={mass: 1, link: nope}", "at link"),
                     ("robot.payload={com: [0, 0, 1]}", "with mass"),
                     ("robot.payload={mass: 1, inertia: [[1, 2, 3], [2, 1, 0], [3, 0, 1]]}", "at inertia")):
        with pytest.raises(GIDError, match=key):
            load_model(gp.find_robot("fr3").urdf, load_config(ROOT / "configs" / "fr3.yaml", [bad]))
    with pytest.raises(ParameterError, match="payload.mass"):
        BodyPayload("fr3_hand", float("nan"))
