"""The paper's objects, one small function each, named after them.

Equation numbers refer to the paper listed in the README's and docs/symbols.md's references (Bajodah,
"Asymptotic robot manipulator generalized inverse dynamics").  The controls
coefficient A is a row vector (12); it is stored here as a 1-D array of size n.
Column vectors (A^T, A^+, A_s^+) are 1-D arrays too.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, SingularGainError

#: below this |A| the controls coefficient counts as exactly zero
A_ZERO = 1e-300
#: a factor 1 - c or 2 - c closer to 0 than this is a singular Lyapunov equation
SINGULAR_TOL = 1e-12


def _outer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, None] * b[None, :]


def deviation(e_q: np.ndarray) -> float:
    """Kinematic deviation norm measure phi = |e_q|^2 (6)."""
    return float(e_q @ e_q)


def deviation_rate(e_q: np.ndarray, e_qd: np.ndarray) -> float:
    """phi_dot = 2 e_q^T (u - q_r_dot) (8)."""
    return float(2.0 * e_q @ e_qd)


def controls_coefficient(e_q: np.ndarray) -> np.ndarray:
    """Controls coefficient A = 2 e_q^T (12)."""
    return 2.0 * np.asarray(e_q, dtype=float)


def controls_load(
    e_q: np.ndarray,
    e_qd: np.ndarray,
    drift: np.ndarray,
    qdd_r: np.ndarray,
    a1: float,
    a2: float,
) -> float:
    """Controls load B (13).

    B = -2 |u - q_r_dot|^2 + 2 e_q^T [M^-1 (C + G) + q_r_ddot] - 2 a1 e_q^T (u - q_r_dot) - a2 |e_q|^2

    Args:
        e_q: position error q - q_r (5).
        e_qd: velocity error u - q_r_dot.
        drift: M^-1 (C(q, u) + G(q)).
        qdd_r: reference acceleration q_r_ddot.
        a1: servo-constraint coefficient a1 of (10) [1/s].
        a2: servo-constraint coefficient a2 of (10) [1/s^2].
    """
    return float(-2.0 * e_qd @ e_qd + 2.0 * e_q @ (drift + qdd_r) - 2.0 * a1 * e_q @ e_qd - a2 * e_q @ e_q)


def ccgi(A: np.ndarray) -> np.ndarray:
    """Controls coefficient Moore-Penrose generalized inverse A^+ (15): A^T/|A|^2, 0 at A = 0."""
    nrm2 = float(A @ A)
    if nrm2 <= A_ZERO:
        return np.zeros_like(A)
    return A / nrm2


def nullprojector(A: np.ndarray) -> np.ndarray:
    """Controls coefficient nullprojector P = I - A^+ A (16)."""
    return np.eye(A.size) - _outer(ccgi(A), A)


def dsgi(A: np.ndarray, e_u: np.ndarray, p: float, scaling: str = "p_power", rho: float = 0.0) -> np.ndarray:
    """Dynamically scaled generalized inverse A_s^+ (22).

    A_s^+ = A^T / (A A^T + s + rho),  with rho >= 0 a guard's term (:mod:`gid_pin.control.guards`, 0 as
    printed) and the dynamic scaling

    * ``p_power``: s = |e_u|_p^p, as printed in (22) (default);
    * ``squared``: s = |e_u|_p^2, as printed in (96);
    * ``none``: s = 0, i.e. the exact CCGI A^+ (15).

    e_u = u - u_r (23).  Returns 0 where the denominator is 0 (A = 0 and e_u = 0).
    """
    if scaling == "none" and rho == 0.0:
        return ccgi(A)
    if scaling == "none":
        return A / (float(A @ A) + rho)
    sum_p = float(np.sum(np.abs(e_u) ** p))  # |e_u|_p^p
    if scaling == "p_power":
        s = sum_p
    elif scaling == "squared":
        s = sum_p ** (2.0 / p)
    else:
        raise ParameterError(f"scaling: expected one of p_power, squared, none, got {scaling!r}")
    den = float(A @ A) + s + rho
    if den <= A_ZERO:
        return np.zeros_like(A)
    return A / den


def h_of_delta(delta: float) -> float:
    """Perturbation function h(delta) = 1 - delta of (24); h = 1 iff delta = 0."""
    return 1.0 - delta


def perturbed_nullprojector(A: np.ndarray, h: float) -> np.ndarray:
    """Perturbed CCNP P~ = I - h A^+ A (24)."""
    return np.eye(A.size) - h * _outer(ccgi(A), A)


def in_damped_region(A: np.ndarray, beta: float) -> bool:
    """True where |A| < beta, the lower branch of (109)."""
    return float(np.sqrt(A @ A)) < beta


def damped_nullprojector(A: np.ndarray, beta: float) -> np.ndarray:
    """Damped CCNP P_d (109): P where |A| >= beta, I - A^T A / beta^2 where |A| < beta."""
    if in_damped_region(A, beta):
        return np.eye(A.size) - _outer(A, A) / beta**2
    return nullprojector(A)


def damped_perturbed_nullprojector(A: np.ndarray, h: float, beta: float) -> np.ndarray:
    """P~_d = I - h A^T A / beta^2 where |A| < beta, P~ (24) elsewhere (the default reading)."""
    if in_damped_region(A, beta):
        return np.eye(A.size) - h * _outer(A, A) / beta**2
    return perturbed_nullprojector(A, h)


def nullprojector_rate(A: np.ndarray, A_dot: np.ndarray) -> np.ndarray:
    """P_dot, the time derivative of (16) along the trajectory.

    With P = I - A^T A / (A A^T):
    P_dot = -(A_dot^T A + A^T A_dot)/|A|^2 + 2 (A A_dot^T) A^T A / |A|^4.
    A_dot = 2 (u - q_r_dot)^T follows from (12) and (2).  Returns 0 at A = 0, where P is not
    differentiable.
    """
    nrm2 = float(A @ A)
    if nrm2 <= A_ZERO:
        return np.zeros((A.size, A.size))
    sym = _outer(A_dot, A) + _outer(A, A_dot)
    return -sym / nrm2 + 2.0 * float(A @ A_dot) * _outer(A, A) / nrm2**2


def damped_nullprojector_rate(A: np.ndarray, A_dot: np.ndarray, beta: float) -> np.ndarray:
    """Time derivative of P_d (109): -(A_dot^T A + A^T A_dot)/beta^2 where |A| < beta, P_dot elsewhere."""
    if in_damped_region(A, beta):
        return -(_outer(A_dot, A) + _outer(A, A_dot)) / beta**2
    return nullprojector_rate(A, A_dot)


def lyapunov_load(P: np.ndarray, P_dot: np.ndarray, Q: np.ndarray, Minv_Cm: np.ndarray) -> np.ndarray:
    """R = P_dot + P Q - 4 P M^-1 C_m(q, u_r), the matrix vectorized in (56)/(70)."""
    return P_dot + P @ Q - 4.0 * P @ Minv_Cm


def nullprojected_gain_kronecker(Pt: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Nullprojected gain PK = -vec^-1{ [I (x) P~ + P~ (x) I]^-1 vec R } exactly as printed in (70).

    vec stacks columns; P~ is symmetric, so the Kronecker sum is the operator X -> P~ X + X P~.
    """
    n = Pt.shape[0]
    lam = np.linalg.eigvalsh(Pt)  # the Kronecker sum's eigenvalues are lam_i + lam_j
    sums = np.abs(lam[:, None] + lam[None, :])
    if sums.min() < SINGULAR_TOL * max(1.0, sums.max()):
        raise SingularGainError("the Kronecker sum P~ (+) P~ of (70) is singular (h(delta) = 1 or 2)")
    eye = np.eye(n)
    ksum = np.kron(eye, Pt) + np.kron(Pt, eye)
    x = np.linalg.solve(ksum, R.reshape(-1, order="F"))
    return -x.reshape((n, n), order="F")


def nullprojected_gain(A: np.ndarray, c: float, R: np.ndarray) -> np.ndarray:
    """Closed-form solution X of P~ X + X P~ = -R with P~ = I - c Pi, Pi = A^T A / |A|^2.

    P~ is 1 on the range of Pi_bar = I - Pi and 1 - c on the range of Pi, so block by block

        X = -[ Pi_bar R Pi_bar / 2 + (Pi R Pi_bar + Pi_bar R Pi)/(2 - c) + Pi R Pi / (2 (1 - c)) ].

    c = h for the perturbed CCNP (24); c = h |A|^2 / beta^2 for its damped form.  At A = 0,
    P~ = I and X = -R/2.  This is the same X as (70), in O(n^2) instead of O(n^6).

    Raises:
        SingularGainError: c = 1 or c = 2, where the equation has no unique solution.
    """
    nrm2 = float(A @ A)
    if nrm2 <= A_ZERO:
        return -0.5 * R
    if abs(1.0 - c) < SINGULAR_TOL or abs(2.0 - c) < SINGULAR_TOL:
        raise SingularGainError(
            f"P~ = I - {c:g} A^T A/|A|^2 makes the Lyapunov equation (69) singular (c must not be 1 or 2)"
        )
    a = A / np.sqrt(nrm2)
    aR = a @ R  # Pi R = a (a^T R)
    Ra = R @ a  # R Pi = (R a) a^T
    aRa = float(a @ Ra)  # Pi R Pi = (a^T R a) a a^T
    # Pi_bar R Pi_bar = R - Pi R - R Pi + Pi R Pi and the mixed blocks Pi R + R Pi - 2 Pi R Pi
    mixed = 1.0 / (2.0 - c)
    inner = 1.0 / (2.0 * (1.0 - c))
    return -(
        0.5 * R + (mixed - 0.5) * (_outer(a, aR) + _outer(Ra, a)) + (0.5 - 2.0 * mixed + inner) * aRa * _outer(a, a)
    )


def control_law(A_s: np.ndarray, B: float, P: np.ndarray, X: np.ndarray, u: np.ndarray, projected: bool) -> np.ndarray:
    """Control law tau_s (111): A_s^+ B + P K u.

    ``projected`` (default reading): the auxiliary part is P y with y = X u, i.e. P X u, so
    it never acts on the servo-constraint (A P = 0).  ``literal``: X u, as (111) reads when
    X is taken for the product P K.
    """
    aux = X @ u
    if projected:
        aux = P @ aux
    return A_s * B + aux


def forces(M: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Generalized control forces F = M tau (4) [N, N m]."""
    return M @ tau
