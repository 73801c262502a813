"""A body's physical consistency (gid_pin/dynamics/consistency.py): the pseudo-inertia of a point mass is
m [c c^T, c; c^T, 1] (rank one, semi-definite), a body's from the URDF is definite, and a negative mass or an inertia
that breaks a triangle inequality about the centre of mass is refused; the log-Cholesky parameters give every body
and only bodies."""

from __future__ import annotations

import numpy as np
import pytest

import gid_pin as gp
from gid_pin.dynamics.consistency import (
    consistency_margin,
    from_log_cholesky,
    inertia,
    log_cholesky,
    physically_consistent,
    pseudo_inertia,
)


def _params(m, c, inertia_com):
    """The ten parameters about the frame's origin of a body of mass m, centre c and inertia about it."""
    c = np.asarray(c, dtype=float)
    inertia = np.asarray(inertia_com, dtype=float) + m * (c @ c * np.eye(3) - np.outer(c, c))
    return np.array([m, *(m * c), inertia[0, 0], inertia[0, 1], inertia[1, 1], inertia[0, 2], inertia[1, 2],
                     inertia[2, 2]])  # fmt: skip


def test_a_point_mass_is_a_rank_one_pseudo_inertia():
    c = np.array([0.1, -0.2, 0.3])
    J = pseudo_inertia(_params(2.0, c, np.zeros((3, 3))))
    np.testing.assert_allclose(J, 2.0 * np.block([[np.outer(c, c), c[:, None]], [c[None, :], np.ones((1, 1))]]),
                               atol=1e-15)  # fmt: skip
    assert np.linalg.matrix_rank(J, tol=1e-12) == 1 and physically_consistent(_params(2.0, c, np.zeros((3, 3))))


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_the_urdfs_bodies_are_consistent(name):
    robot = gp.load_urdf(gp.find_robot(name).urdf, {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
                         if name == "panda" else None)  # fmt: skip
    for i in range(1, robot.model.njoints):
        assert consistency_margin(robot.model.inertias[i].toDynamicParameters()) > 0


def test_a_negative_mass_or_a_broken_triangle_inequality_is_no_body():
    box = np.diag([0.02, 0.03, 0.04])  # a box's inertia: each moment below the sum of the other two
    assert physically_consistent(_params(1.0, [0.1, 0.0, 0.0], box))
    assert not physically_consistent(_params(-1.0, [0.1, 0.0, 0.0], box))
    assert not physically_consistent(_params(1.0, [0.1, 0.0, 0.0], np.diag([0.08, 0.03, 0.04])))  # 0.08 > 0.07
    assert not physically_consistent(_params(1.0, [0.0, 0.0, 0.0], np.diag([0.02, -0.01, 0.03])))


def test_log_cholesky_parameters_are_every_body_and_only_bodies():
    """Every z gives a consistent body (J = U U^T), the URDF's bodies come back from their z to rounding, and the
    Jacobian of the ten parameters in z matches central differences."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        assert consistency_margin(from_log_cholesky(rng.normal(scale=2.0, size=10))[0]) > -1e-15
    robot = gp.load_urdf(gp.find_robot("ur5").urdf)
    for i in range(1, robot.model.njoints):
        p = robot.model.inertias[i].toDynamicParameters()
        z = log_cholesky(p)
        back, jac = from_log_cholesky(z)
        np.testing.assert_allclose(back, p, rtol=0, atol=1e-14 * np.abs(p).max())
        h = 1e-6
        num = np.column_stack([(from_log_cholesky(z + h * e)[0] - from_log_cholesky(z - h * e)[0]) / (2 * h)
                               for e in np.eye(10)])  # fmt: skip
        np.testing.assert_allclose(jac, num, rtol=0, atol=1e-8 * np.abs(jac).max())


def test_a_point_mass_is_moved_to_the_nearest_definite_body():
    """log_cholesky of a semi-definite J (a point mass) is the body with J's eigenvalues floored at 1e-6 of its
    largest: a body within that of the point mass."""
    p = _params(2.0, [0.1, -0.2, 0.3], np.zeros((3, 3)))
    back = from_log_cholesky(log_cholesky(p))[0]
    assert consistency_margin(back) == pytest.approx(1e-6, rel=1e-6)
    np.testing.assert_allclose(back, p, atol=1e-5 * np.abs(p).max())


def test_a_massless_bodys_inertia_is_finite_and_a_bodys_is_pinocchios():
    """A fit can drive a body's mass to exactly 0 (the UR5's wrist 3 under masses x0.8: its exponent to -inf), its
    first moments left at 1e-14; Pinocchio's c = h / m is then NaN.  inertia() keeps the rotational inertia about
    the origin, m = 0 and c = 0; a body with mass is Pinocchio's to the last bit."""
    import pinocchio as pin

    body = _params(2.0, [0.1, -0.05, 0.2], np.diag([0.02, 0.03, 0.04]))
    assert np.array_equal(inertia(body).toDynamicParameters(), pin.Inertia.FromDynamicParameters(body)
                          .toDynamicParameters())  # fmt: skip
    massless = np.array([0.0, 5.6e-14, -9.6e-14, 1.2e-15, 1.4e-3, 2.9e-8, 1.37e-2, -1.1e-7, -3.2e-8, 1.47e-2])
    assert not np.all(np.isfinite(pin.Inertia.FromDynamicParameters(massless).toDynamicParameters()))
    got = inertia(massless).toDynamicParameters()
    assert np.all(np.isfinite(got)) and got[0] == 0 and np.array_equal(got[1:4], np.zeros(3))
    assert np.allclose(got[4:], massless[4:], rtol=0, atol=1e-18)
