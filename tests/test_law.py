"""The paper's identities for the law's objects: (15)-(16), the DSGI properties of section 6,
(24)-(26), (109), P_dot against finite differences, and the gain (56)/(70)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from gid_pin.control import law
from gid_pin.errors import SingularGainError

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)


def vectors(n_min=2, n_max=8):
    return st.integers(n_min, n_max).flatmap(lambda n: arrays(float, n, elements=finite))


def nonzero(A):
    return float(A @ A) > 1e-6


# ---------------------------------------------------------------- (15), (16)
@given(vectors())
def test_ccgi_is_the_moore_penrose_inverse(A):
    Ap = law.ccgi(A)
    if not nonzero(A):
        return
    np.testing.assert_allclose(Ap, np.linalg.pinv(A[None, :])[:, 0], atol=1e-9, rtol=1e-9)


def test_ccgi_is_zero_at_zero():
    assert np.all(law.ccgi(np.zeros(3)) == 0)
    np.testing.assert_array_equal(law.nullprojector(np.zeros(3)), np.eye(3))


@given(vectors())
def test_nullprojector_is_symmetric_idempotent_and_annihilates_A(A):
    P = law.nullprojector(A)
    np.testing.assert_allclose(P, P.T, atol=1e-12)
    np.testing.assert_allclose(P @ P, P, atol=1e-12)
    np.testing.assert_allclose(A @ P, 0, atol=1e-12 * max(1, np.abs(A).max()))


# ------------------------------------------------------- DSGI, section 6
@settings(max_examples=200)
@given(vectors(2, 6), st.floats(1, 6), st.sampled_from(["p_power", "squared"]), st.data())
def test_dsgi_properties_1_to_3(A, p, scaling, data):
    e_u = data.draw(arrays(float, A.size, elements=finite))
    As, Ap = law.dsgi(A, e_u, p, scaling), law.ccgi(A)
    if not nonzero(A):
        return
    tol = dict(atol=1e-12, rtol=1e-9)
    np.testing.assert_allclose(As * float(A @ Ap), As, **tol)  # 1. As A A+ = As
    np.testing.assert_allclose(Ap * float(A @ As), As, **tol)  # 2. A+ A As = As
    S = np.outer(As, A)
    np.testing.assert_allclose(S, S.T, **tol)  # 3. (As A)^T = As A


def test_dsgi_property_4_limit_is_the_ccgi():
    A = np.array([0.3, -1.2, 0.5])
    direction = np.array([1.0, -2.0, 0.5])
    errs = [np.abs(law.dsgi(A, eps * direction, 4) - law.ccgi(A)).max() for eps in (1e-1, 1e-2, 1e-3)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-10  # |e_u|_4^4 ~ 1e-12 * 17.3


def test_dsgi_scalings_differ_as_printed():
    A, e_u = np.array([1.0, 0.0]), np.array([0.5, 0.5])
    sum4 = 2 * 0.5**4
    assert law.dsgi(A, e_u, 4, "p_power")[0] == pytest.approx(1 / (1 + sum4))  # (22)
    assert law.dsgi(A, e_u, 4, "squared")[0] == pytest.approx(1 / (1 + sum4**0.5))  # (96)
    assert law.dsgi(A, e_u, 4, "none")[0] == pytest.approx(1.0)


def test_dsgi_denominator_zero_gives_zero():
    assert np.all(law.dsgi(np.zeros(2), np.zeros(2), 4) == 0)


# ------------------------------------------------------ PCCN, (24)-(26)
@given(vectors(), st.floats(-0.9, 0.9).filter(lambda d: abs(d) > 1e-3))
def test_perturbed_nullprojector_identities_25_26(A, delta):
    if not nonzero(A):
        return
    h = law.h_of_delta(delta)
    P, Pt = law.nullprojector(A), law.perturbed_nullprojector(A, h)
    assert np.linalg.matrix_rank(Pt) == A.size  # full rank for delta != 0
    np.testing.assert_allclose(Pt @ P, P, atol=1e-10)  # (25)
    np.testing.assert_allclose(P @ Pt, P, atol=1e-10)
    Pti = np.linalg.inv(Pt)
    np.testing.assert_allclose(Pti @ P, P, atol=1e-8)  # (26)
    np.testing.assert_allclose(P @ Pti, P, atol=1e-8)


def test_h_of_delta():
    assert law.h_of_delta(0.0) == 1.0
    assert law.h_of_delta(0.1) == pytest.approx(0.9)


# ------------------------------------------------------------- (109)
def test_damped_nullprojector_branches():
    beta = 0.6
    A_far, A_near = np.array([0.8, 0.1]), np.array([0.2, -0.1])
    np.testing.assert_array_equal(law.damped_nullprojector(A_far, beta), law.nullprojector(A_far))
    np.testing.assert_allclose(law.damped_nullprojector(A_near, beta), np.eye(2) - np.outer(A_near, A_near) / beta**2)
    # (110): P_d -> I as e_q -> 0
    np.testing.assert_allclose(law.damped_nullprojector(1e-8 * A_near, beta), np.eye(2), atol=1e-15)


# ---------------------------------------------- P_dot vs finite differences
@pytest.mark.parametrize("damped", [False, True])
def test_nullprojector_rate_matches_finite_differences(damped):
    rng = np.random.default_rng(1)
    beta = 10.0 if damped else 1e-3  # every |A| below is inside / outside the damped region
    for _ in range(20):
        n = int(rng.integers(2, 7))
        A0, Ad = rng.normal(size=n), rng.normal(size=n)
        if damped:
            A0 *= 0.5
        Pd = law.damped_nullprojector
        h = 1e-6
        fd = (Pd(A0 + h * Ad, beta) - Pd(A0 - h * Ad, beta)) / (2 * h)
        np.testing.assert_allclose(law.damped_nullprojector_rate(A0, Ad, beta), fd, atol=1e-7)


def test_nullprojector_rate_is_not_2_P_Pdot():
    """(66) claims P_dot = 2 P P_dot; from P^2 = P it is P_dot = P_dot P + P P_dot instead."""
    A, Ad = np.array([1.0, 0.5, -0.3]), np.array([0.2, -1.0, 0.7])
    P, Pdot = law.nullprojector(A), law.nullprojector_rate(A, Ad)
    np.testing.assert_allclose(Pdot, Pdot @ P + P @ Pdot, atol=1e-12)
    assert np.abs(Pdot - 2 * P @ Pdot).max() > 0.1


# ----------------------------------------------- gain (56)/(70), closed form
@pytest.mark.parametrize("n", range(2, 31))
def test_closed_form_gain_equals_kronecker_solve(n):
    rng = np.random.default_rng(n)
    for c in (0.9, 0.3, -0.5, 1.5):  # h = 0.9 and damped values h |A|^2/beta^2; negative and > 1 too
        A = rng.normal(size=n)
        R = rng.normal(size=(n, n))
        Pt = np.eye(n) - c * np.outer(A, A) / (A @ A)
        X_kron = law.nullprojected_gain_kronecker(Pt, R)
        X_closed = law.nullprojected_gain(A, c, R)
        rel = np.abs(X_closed - X_kron).max() / np.abs(X_kron).max()
        assert rel < 1e-10, (n, c, rel)


@given(vectors(2, 8), st.floats(-3, 3).filter(lambda c: abs(c - 1) > 0.05 and abs(c - 2) > 0.05), st.data())
def test_closed_form_gain_solves_the_lyapunov_equation(A, c, data):
    n = A.size
    R = data.draw(arrays(float, (n, n), elements=finite))
    if not nonzero(A):
        return
    X = law.nullprojected_gain(A, c, R)
    Pt = np.eye(n) - c * np.outer(A, A) / (A @ A)
    scale = max(1.0, np.abs(R).max())
    np.testing.assert_allclose(Pt @ X + X @ Pt, -R, atol=1e-9 * scale / min(abs(1 - c), abs(2 - c)))


def test_gain_at_A_zero_is_minus_half_R():
    R = np.arange(9.0).reshape(3, 3)
    np.testing.assert_array_equal(law.nullprojected_gain(np.zeros(3), 0.9, R), -R / 2)


@pytest.mark.parametrize("c", [1.0, 2.0])
def test_gain_singular_h_is_refused(c):
    A, R = np.array([1.0, 2.0]), np.eye(2)
    with pytest.raises(SingularGainError):
        law.nullprojected_gain(A, c, R)
    with pytest.raises(SingularGainError):
        law.nullprojected_gain_kronecker(np.eye(2) - c * np.outer(A, A) / (A @ A), R)


# ------------------------------------------------------------ (111), (4)
def test_projected_law_never_acts_on_the_servo_constraint():
    rng = np.random.default_rng(3)
    A = rng.normal(size=4)
    X, u = rng.normal(size=(4, 4)), rng.normal(size=4)
    P = law.nullprojector(A)
    As = law.dsgi(A, rng.normal(size=4), 4)
    tau = law.control_law(As, 2.5, P, X, u, projected=True)
    assert float(A @ tau) == pytest.approx(float(A @ As) * 2.5, rel=1e-12)  # (95)
    tau_lit = law.control_law(As, 2.5, P, X, u, projected=False)
    assert abs(float(A @ tau_lit) - float(A @ As) * 2.5) > 1e-3


def test_controls_load_realises_10():
    """With tau = A^+ B, the phi_ddot of (9) plus a1 phi_dot + a2 phi is zero."""
    rng = np.random.default_rng(4)
    e_q, e_qd, drift, qdd_r = (rng.normal(size=3) for _ in range(4))
    a1, a2 = 7.0, 4.0
    A = law.controls_coefficient(e_q)
    B = law.controls_load(e_q, e_qd, drift, qdd_r, a1, a2)
    tau = law.ccgi(A) * B
    phi_dd = 2 * e_qd @ e_qd + 2 * e_q @ (tau - drift - qdd_r)  # (9)
    phi_d = law.deviation_rate(e_q, e_qd)
    assert phi_dd + a1 * phi_d + a2 * law.deviation(e_q) == pytest.approx(0, abs=1e-12)


def test_forces_are_M_tau():
    M = np.array([[2.0, 0.1], [0.1, 1.0]])
    np.testing.assert_allclose(law.forces(M, np.array([1.0, -1.0])), [1.9, -0.9])
