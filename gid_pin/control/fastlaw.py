"""The law (111) on the hot path: the same numbers as :meth:`GIDController.reference_step`, for less.

What the reference path does, and what this one does instead:

- Pinocchio: the reference path calls CRBA, gravity, RNEA at u, RNEA at u_r,
  ``computeRNEADerivatives`` and ``computeMinverse`` (six calls).  Here two calls are enough:
  ``nonLinearEffects(q, u)`` gives C(q, u) + G, and ``computeRNEADerivatives(q, u_r, 0)``
  gives C_m = 1/2 dtau/dv (57), M = dtau/da, and in ``data.tau`` the RNEA value C(q, u_r) + G.
- No dense inverse: one Cholesky factorization of M and triangular solves for
  M^-1 [C+G at u, C+G at u_r, C_m], written out as loops (the compiled core runs the same loops,
  so the two agree to rounding even where M is ill-conditioned).
- No n x n projector products: P = I - k A^T A, so P Y = Y - k A^T (A Y) and P X u = X u -
  A^T (A X u) / |A|^2; R of (56) is built from outer products, the gain from the closed
  form of :func:`gid_pin.control.law.nullprojected_gain`.  Apart from the Cholesky solve, O(n^2).
- The algebra runs in one numba-compiled kernel (:func:`_kernel`), so a small arm does not
  pay numpy's microsecond per array operation fifty times a step.  The first call in a
  process compiles it (a few seconds; numba caches the machine code on disk afterwards).

The Kronecker reading of (56) (``sylvester: kronecker``) always takes the reference path.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numba import njit

from .. import arguments
from ..errors import SingularGainError
from . import guards, law
from .control_step import ControlStep

_new = tuple.__new__
_empty = np.empty

SINGULAR_GAIN = "P~ of (24) makes the Lyapunov equation (69) singular (c = 1 or 2)"
NOT_POSITIVE_DEFINITE = "Matrix is not positive definite"
SCALINGS = {"p_power": 0, "squared": 1, "none": 2}
#: the guards of :mod:`gid_pin.control.guards`, numbered for the kernel (feedforward ones are >= 3)
GUARD_CODES = {"none": 0, "floor": 1, "error_damping": 2, "feedforward": 3, "handoff": 4}


def kernel_parameters(prm) -> np.ndarray:
    """The scalar parameters of :func:`_kernel`, packed once per controller (one argument, not seventeen)."""
    w = guards.servo_bandwidth(prm.a1, prm.a2)
    return np.array([prm.a1, prm.a2, prm.p, SCALINGS[prm.scaling], prm.beta, prm.h, prm.nullspace_gain == "projected",
                     prm.reference_velocity == "desired", prm.reference_inverse == "ccgi", law.A_ZERO,
                     law.SINGULAR_TOL, GUARD_CODES[prm.guard], prm.rho_0, prm.kappa, prm.epsilon, w * w, 2.0 * w],
                    dtype=float)  # fmt: skip


def step(ctrl, t: float, q: np.ndarray, u: np.ndarray, u_r_state: np.ndarray):
    """Evaluate the law at (t, q, u, u_r): a :class:`gid_pin.control.controller.ControlStep`."""
    robot = ctrl.robot
    model, data = robot.model, robot.data
    if not math.isfinite(q.sum() + u.sum() + u_r_state.sum()):  # one check; the error names the argument
        arguments.finite_state(q=q, u=u, u_r=u_r_state)
    ref = ctrl.reference(t)
    if robot.flat:  # revolute and prismatic joints only: configuration = coordinates
        e_q = q - ref.q
    else:
        e_q = pin.difference(model, pin.integrate(model, robot.neutral, ref.q), q)
    u_r = ref.qd if ctrl._desired else u_r_state
    # --- Pinocchio: two calls (see the module docstring)
    nle_u = pin.nonLinearEffects(model, data, q, u)  # C(q, u) + G(q)
    _, dtau_dv, M = pin.computeRNEADerivatives(model, data, q, u_r, ctrl._zeros)
    n = robot.nv
    out, X = _empty((6, n)), _empty((n, n))  # fresh each call: the ControlStep owns them (a log may keep them)
    B, damped, status, phi, phi_dot = _kernel(
        e_q, u, u_r, ref.qd, ref.qdd, nle_u, data.tau, dtau_dv, M, ctrl._Q, ctrl._kernel_params, out, X
    )
    if status == 2:
        raise np.linalg.LinAlgError(NOT_POSITIVE_DEFINITE)
    if status:
        raise SingularGainError(SINGULAR_GAIN)
    tau, F, u_r_dot, A, A_s, e_u = out
    return _new(ControlStep, (tau, F, u_r, u_r_dot, e_q, e_u, phi, phi_dot, A, A_s, B, X, damped, ref.q, ref.qd))


@njit(cache=True)
def tick(F, u_r_dot, e_q, bound, error_bound, u_r, dt, u_r_next):
    """The checks and the u_r update of one ``step()``, in one compiled call.

    Returns 0 when F and u_r_dot are finite, |F_i| <= bound_i and |e_q| <= error_bound, having
    written u_r + dt u_r_dot into ``u_r_next``; 1 when something is not finite; 2 when F is out
    of bound; 3 when |e_q| is (the caller builds the message).
    """
    n = F.shape[0]
    e2 = 0.0
    for i in range(n):
        if not (np.isfinite(F[i]) and np.isfinite(u_r_dot[i])):
            return 1
        if not abs(F[i]) <= bound[i]:
            return 2
        e2 += e_q[i] * e_q[i]
    if not np.sqrt(e2) <= error_bound:
        return 3
    for i in range(n):
        u_r_next[i] = u_r[i] + dt * u_r_dot[i]
    return 0


@njit(cache=True)
def _dot(a, b):
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc


@njit(cache=True)
def _matvec(X, v):
    n = v.shape[0]
    out = np.zeros(n)
    for i in range(n):
        for j in range(n):
            out[i] += X[i, j] * v[j]
    return out


@njit(cache=True)
def closed_form_gain(A, nrm2, c, R, a_zero, sing_tol):
    """X solving P~ X + X P~ = -R, P~ = I - c A^T A / |A|^2: :func:`gid_pin.control.law.nullprojected_gain`, compiled.

    Returns (X, status); status 1 where c = 1 or 2 (no unique solution).
    """
    n = A.shape[0]
    X = np.empty((n, n))
    if nrm2 <= a_zero:
        for i in range(n):
            for j in range(n):
                X[i, j] = -0.5 * R[i, j]
        return X, 0
    if abs(1.0 - c) < sing_tol or abs(2.0 - c) < sing_tol:
        X[:, :] = 0.0
        return X, 1
    a = A / math.sqrt(nrm2)
    aR = np.zeros(n)
    Ra = np.zeros(n)
    for i in range(n):
        for j in range(n):
            aR[j] += a[i] * R[i, j]
            Ra[i] += R[i, j] * a[j]
    aRa = _dot(a, Ra)
    mixed = 1.0 / (2.0 - c) - 0.5
    corner = (0.5 - 2.0 / (2.0 - c) + 1.0 / (2.0 * (1.0 - c))) * aRa
    for i in range(n):
        for j in range(n):
            X[i, j] = -(0.5 * R[i, j] + mixed * (a[i] * aR[j] + Ra[i] * a[j]) + corner * a[i] * a[j])
    return X, 0


@njit(cache=True)
def _cholesky(M, L):
    """M = L L^T into the lower triangle of L (Cholesky-Banachiewicz, row by row); False where M is not
    positive definite (a pivot <= 0 or not a number)."""
    n = M.shape[0]
    for i in range(n):
        for j in range(i + 1):
            acc = M[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            if i == j:
                if not acc > 0.0:
                    return False
                L[i, i] = math.sqrt(acc)
            else:
                L[i, j] = acc / L[j, j]
    return True


@njit(cache=True)
def _kernel(e_q, u, u_r, qd_r, qdd_r, nle_u, nle_r, dtau_dv, M, Q, prm, out, X):
    """The law's algebra given Pinocchio's terms; see :meth:`GIDController.reference_step` for the objects.

    prm = :func:`kernel_parameters`.  Writes tau, F, u_r_dot, A, A_s, e_u into the rows of out
    (6 x n) and the gain into X (n x n); returns the scalars (B, damped, status, phi, phi_dot), status 1 where the
    gain is singular, 2 where M is not positive definite.
    Outputs are written, not returned, because numba boxes each returned array at about 1 us.
    """
    a1, a2, p, scaling, beta, h = prm[0], prm[1], prm[2], int(prm[3]), prm[4], prm[5]
    projected, desired, ref_ccgi, a_zero, sing_tol = prm[6] != 0.0, prm[7] != 0.0, prm[8] != 0.0, prm[9], prm[10]
    guard, rho_0, kappa, epsilon, kp, kd = int(prm[11]), prm[12], prm[13], prm[14], prm[15], prm[16]
    ff = guard >= 3  # feedforward outside the servo-constraint (guards feedforward, handoff)
    n = e_q.shape[0]
    e_qd = u - qd_r
    e_u = u - u_r
    # M^-1 [C+G at u, C+G at u_r, C_m]: Cholesky M = L L^T, then two triangular solves per column.  The
    # loops are written out (not LAPACK's) so that the compiled core (src/native/law.cpp) sums in the same order
    L = np.zeros((n, n))
    if not _cholesky(M, L):
        return 0.0, False, 2, 0.0, 0.0
    S = np.empty((n, n + 2))
    for i in range(n):
        S[i, 0] = nle_u[i]
        S[i, 1] = nle_r[i]
        for j in range(n):
            S[i, 2 + j] = 0.5 * dtau_dv[i, j]  # C_m (57)
    # forward L y = b, then backward L^T x = y, a row at a time over every column (each element sees the
    # operations of a column-by-column solve, in the same order; the inner loop runs along a row)
    m = n + 2
    for i in range(n):
        for k in range(i):
            lik = L[i, k]
            for c in range(m):
                S[i, c] -= lik * S[k, c]
        d = L[i, i]
        for c in range(m):
            S[i, c] /= d
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            lki = L[k, i]
            for c in range(m):
                S[i, c] -= lki * S[k, c]
        d = L[i, i]
        for c in range(m):
            S[i, c] /= d

    A = 2.0 * e_q  # (12)
    nrm2 = _dot(A, A)
    ee = 0.25 * nrm2
    dq = np.empty(n)
    for i in range(n):
        dq[i] = S[i, 0] + qdd_r[i]
    if ff:  # B' of the error dynamics (guards.error_controls_load)
        B = -2.0 * _dot(e_qd, e_qd) - 2.0 * a1 * _dot(e_q, e_qd) - a2 * ee
    else:
        B = -2.0 * _dot(e_qd, e_qd) + 2.0 * _dot(e_q, dq) - 2.0 * a1 * _dot(e_q, e_qd) - a2 * ee  # (13)

    # the guard's term rho (guards.regularisation)
    if guard == 0:
        rho = 0.0
    elif guard == 2:
        rho = kappa * math.sqrt(nrm2)
    else:
        rho = rho_0
    # DSGI (22)
    if scaling == 2:
        den = nrm2 + rho if nrm2 + rho > a_zero else 0.0
    else:
        sum_p = 0.0
        for i in range(n):
            x = abs(e_u[i])
            sum_p += x * x * x * x if p == 4.0 else x**p
        den = nrm2 + (sum_p if scaling == 0 else sum_p ** (2.0 / p)) + rho
    A_s = A / den if den > a_zero else np.zeros(n)

    A_dot = 2.0 * e_qd
    zero = nrm2 <= a_zero
    damped = math.sqrt(nrm2) < beta
    if damped:  # (109)
        k = 1.0 / beta**2
        s = k
        r = 0.0
        c = h * nrm2 / beta**2
    elif zero:
        k = 0.0
        s = 0.0
        r = 0.0
        c = h
    else:
        k = 1.0 / nrm2
        s = k
        r = 2.0 * _dot(A, A_dot) / nrm2**2
        c = h

    # R = P_dot + P_L Q - 4 P_L M^-1 C_m, with P_L = I - k A^T A and P_dot = -s (A_dot^T A + A^T A_dot) + r A^T A
    Z = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            Z[i, j] = Q[i, j] if ff else Q[i, j] - 4.0 * S[i, 2 + j]  # no drift, no C_m on the error dynamics
    w = np.empty(n)
    for j in range(n):
        g = 0.0
        for i in range(n):
            g += A[i] * Z[i, j]
        w[j] = k * g - r * A[j] + s * A_dot[j]
    R = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            R[i, j] = Z[i, j] - A[i] * w[j] - s * A_dot[i] * A[j]

    Xg, status = closed_form_gain(A, nrm2, c, R, a_zero, sing_tol)
    X[:, :] = Xg

    inv_nrm2 = 0.0 if zero else 1.0 / nrm2
    inv_g = 1.0 / (nrm2 + rho) if nrm2 + rho > a_zero else 0.0  # the guard's A^T / (|A|^2 + rho)
    # the auxiliary part's projector: P (16), or P_rho = I - A^T A / (|A|^2 + rho) (guards.regularised_nullprojector)
    inv_p = inv_g if (guard == 1 or guard == 2) else inv_nrm2
    sigma = 1.0
    if guard == 4:  # guards.handoff_weight
        sh = min(max((math.sqrt(ee) - epsilon) / epsilon, 0.0), 1.0)
        sigma = sh * sh * (3.0 - 2.0 * sh)
    tau = np.empty(n)
    y = _matvec(X, e_qd if ff else u)  # y = K e_qd on the error dynamics, K u as printed
    proj = inv_p * _dot(A, y) if projected else 0.0
    BB = B
    for i in range(n):
        tau[i] = A_s[i] * BB + y[i] - A[i] * proj  # (111): A_s^+ B + P X u
        if guard == 4:
            tau[i] = sigma * tau[i] + (1.0 - sigma) * (-kd * e_qd[i] - kp * e_q[i])
        if ff:
            tau[i] += S[i, 0] + qdd_r[i]  # F = M (qdd_r + tau') + C + G
    F = np.empty(n)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += M[i, j] * tau[j]
        F[i] = acc  # (4)

    u_r_dot = np.empty(n)
    if desired:
        for i in range(n):
            u_r_dot[i] = qdd_r[i]
    else:  # (41)
        e_r = u_r - qd_r
        if ff:
            B_r = -2.0 * _dot(e_r, e_r) - 2.0 * a1 * _dot(e_q, e_r) - a2 * ee
            yr = _matvec(X, e_r)
        else:
            for i in range(n):
                dq[i] = S[i, 1] + qdd_r[i]
            B_r = -2.0 * _dot(e_r, e_r) + 2.0 * _dot(e_q, dq) - 2.0 * a1 * _dot(e_q, e_r) - a2 * ee
            yr = _matvec(X, u_r)
        proj_r = inv_p * _dot(A, yr) if projected else 0.0
        for i in range(n):
            if ref_ccgi:
                a_inv = A[i] * (inv_nrm2 if guard == 0 else inv_g)
            else:
                a_inv = A_s[i]
            if ff:
                t_r = a_inv * B_r + yr[i] - A[i] * proj_r
                if guard == 4:
                    t_r = sigma * t_r + (1.0 - sigma) * (-kd * e_r[i] - kp * e_q[i])
                u_r_dot[i] = qdd_r[i] + t_r
            else:  # summed in the order of the law as first written, so guard none is bit for bit the same
                u_r_dot[i] = -S[i, 1] + a_inv * B_r + yr[i] - A[i] * proj_r
    out[0, :] = tau
    out[1, :] = F
    out[2, :] = u_r_dot
    out[3, :] = A
    out[4, :] = A_s
    out[5, :] = e_u
    return B, damped, status, ee, 2.0 * _dot(e_q, e_qd)


__all__ = ["step"]
