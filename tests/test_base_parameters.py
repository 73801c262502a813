"""The base parameters of the joint torque model (gid_pin/dynamics/base_parameters.py): W theta = W_b theta_b at
states the choice never saw, the counts of the literature (the Panda's 43 base inertial parameters, Gaz et al.
2019), the choice independent of the samples, the armatures and friction kept as base columns."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import RP_URDF

import gid_pin as gp
from gid_pin.dynamics import base_parameters as bp

PANDA_LOCKED = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def _robot(name):
    if name == "rp":
        return gp.load_urdf(RP_URDF)
    return gp.load_urdf(gp.find_robot(name).urdf, PANDA_LOCKED if name == "panda" else None)


def _regressors(robot, samples, seed):
    model = bp.rigid_body_model(robot)
    data = model.createData()
    rng = np.random.default_rng(seed)
    n = robot.nv
    return np.vstack([bp.regressor(robot, model, data, rng.uniform(-3, 3, n), 2 * rng.standard_normal(n),
                                   2 * rng.standard_normal(n)) for _ in range(samples)])  # fmt: skip


@pytest.mark.parametrize("name", ["rp", "ur5", "panda"])
def test_the_base_parameters_give_the_same_torque_at_any_state(name):
    """For random theta, W theta = W[:, base] theta_b at 40 states drawn outside the sampling (q in +-3 rad, larger
    velocities and accelerations), to rounding; and expand() gives back a theta of the same theta_b."""
    robot = _robot(name)
    b = bp.base_parameters(robot)
    W = _regressors(robot, 40, seed=11)
    rng = np.random.default_rng(2)
    for _ in range(5):
        theta = rng.standard_normal(len(b.names))
        tau = W @ theta
        assert np.max(np.abs(W[:, b.base] @ b.reduce(theta) - tau)) < 1e-10 * np.max(np.abs(tau))
        back = b.expand(b.reduce(theta), rng.standard_normal(b.dependent.size))
        np.testing.assert_allclose(b.reduce(back), b.reduce(theta), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name, inertial", [("ur5", 36), ("panda", 43)])
def test_the_counts_are_the_literatures_and_the_joints_columns_are_kept(name, inertial):
    """The UR5 has 36 base inertial parameters, the Panda 43 (Gaz et al. 2019 find 43 for it); with each joint's
    armature, viscous and Coulomb friction, whose columns come first, the first two joints' armature absorb their
    bodies' moments about the axis, so the rank is 36 + 18 - 2 and 43 + 21 - 2. The rank of W's bodies' columns alone
    (an SVD, not the QR of the module) says the same. Another draw of states chooses the same columns."""
    robot = _robot(name)
    n = robot.nv
    b = bp.base_parameters(robot)
    assert b.rank == inertial + 3 * n - 2
    assert set(range(10 * n, 13 * n)) <= set(b.base.tolist())  # every armature, viscous and Coulomb column
    W = _regressors(robot, 80, seed=5)[:, : 10 * n]
    norms = np.linalg.norm(W, axis=0)
    keep = norms > 1e-8 * norms.max()
    s = np.linalg.svd(W[:, keep] / norms[keep], compute_uv=False)
    assert int((s > 1e-8 * s[0]).sum()) == inertial
    other = bp.base_parameters(robot, samples=120, seed=7)
    assert np.array_equal(other.base, b.base)
    np.testing.assert_allclose(other.beta, b.beta, atol=1e-9)


def test_an_expression_names_the_joint_and_the_bodies_it_absorbs():
    """The UR5's first base parameter is its first joint's armature plus the moments about that axis."""
    b = bp.base_parameters(_robot("ur5"))
    first = b.expressions()[0]
    assert first.startswith("armature(shoulder_pan_joint) + I_zz(shoulder_link)"), first
