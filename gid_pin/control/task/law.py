"""The task-space law's objects, one function each: the paper's construction (6)-(13) with e_q replaced by a frame's
position error e_x = x(q) - x_r(t) and the norm weighted by W.

Take the deviation norm measure and its rate (the task-space (6) and (8))

    phi = e_x^T W e_x,      phi_dot = 2 e_x^T W e_x_dot,      e_x_dot = J u - x_r_dot,

W symmetric positive definite, J the frame's linear Jacobian (:mod:`gid_pin.dynamics.frames`).  With
the paper's controls tau, F = M tau (4), the arm's acceleration is u_dot = tau - M^-1 (C + G), and
x_ddot = J u_dot + J_dot u, so

    phi_ddot = 2 e_x_dot^T W e_x_dot + 2 e_x^T W (J tau - J M^-1 (C + G) + J_dot u - x_r_ddot).

The servo-constraint (10), phi_ddot + a1 phi_dot + a2 phi = 0, is then linear in tau, A tau = B (11), with

    A = 2 e_x^T W J                                                               (12, task)
    B = -2 e_x_dot^T W e_x_dot - 2 e_x^T W (J_dot u - J M^-1 (C + G) - x_r_ddot)
        - 2 a1 e_x^T W e_x_dot - a2 phi                                           (13, task)

A is a row of n numbers, as in joint space: the one constraint leaves n - 1 directions of tau to the
null-control, the paper's P y.  (In the force F, A_F = 2 e_x^T W J M^-1: the issue's form.)

The ``feedforward`` guard's task-space form.  In joint space the guard takes w = M^-1 (C + G) +
q_r_ddot out of the servo-constraint.  Here w = M^-1 (C + G) + J_# (x_r_ddot - J_dot u), with J_# =
M^-1 J^T (J M^-1 J^T)^-1 the dynamically consistent inverse of J; tau = w + tau' gives

    x_ddot = J tau' + x_r_ddot,   i.e.   e_x_ddot = J tau',

and (10) reads A tau' = B' with B' = -2 e_x_dot^T W e_x_dot - 2 a1 e_x^T W e_x_dot - a2 phi: B without its
feedforward term, which vanishes at the goal (e_x, e_x_dot) = (0, 0) as the joint-space B' does.  The
DSGI (22) with the floor rho_0 then keeps A_s^+ B' bounded at e_x = 0.  Where J loses rank (a
singular pose), (J M^-1 J^T)^-1 is damped: (J M^-1 J^T + lambda I)^-1.

The null-control.  tau' = A_s^+ B' + P y with P = I - A^+ A (16): A P = 0, so y never reaches phi_ddot
(where the DSGI realises (10): A A_s^+ = 1).  P leaves n - 1 directions; y is built of two parts:

- the task's own damping, y_x = -J_# D_x e_x_dot: the constraint on the scalar phi leaves the task
  error's motion across e_x undamped (phi_ddot does not see a velocity orthogonal to W e_x), and
  J y_x = -D_x e_x_dot damps it; P removes its part along e_x, where (10) rules.
- the secondary objectives in the null space of the whole task.  A potential's descent -k grad V
  is projected by the orthogonal N_k = I - J^+ J (:func:`kinematic_nullprojector`), which is
  symmetric, so grad V^T N_k grad V >= 0: the projected step never climbs V.  (The dynamically
  consistent N = I - J_# J is not symmetric, and -N grad V can climb: the manipulability objective
  projected by N lowered sqrt(det J J^T) by 2 % on the Panda circle; and M^-1 grad V, which N does
  project into a descent, makes a stiff barrier on a light joint: the Panda's wrist at 1 kHz went
  past the watchdog.)  The self-motion's damping -d u is projected by N
  (:func:`task_nullprojector`): N is M-orthogonal (M N = N^T M N), so it lowers the self-motion's
  kinetic energy, u^T M N u >= 0, and keeps the internal motion bounded.  Both have J N = J N_k =
  0, so they do not move the frame (to first order), and A N = A N_k = 0, so P leaves them as
  they are and they do not reach phi_ddot.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

#: the damping of (J M^-1 J^T + lambda I)^-1 near a singular pose [m^2/(kg m^2) ...: the units of J M^-1 J^T]
DEFAULT_DAMPING = 1e-8


def task_deviation(e_x: np.ndarray, W: np.ndarray) -> float:
    """phi = e_x^T W e_x, the task-space deviation norm measure (6)."""
    return float(e_x @ W @ e_x)


def task_deviation_rate(e_x: np.ndarray, e_xd: np.ndarray, W: np.ndarray) -> float:
    """phi_dot = 2 e_x^T W e_x_dot (8)."""
    return float(2.0 * e_x @ W @ e_xd)


def task_controls_coefficient(e_x: np.ndarray, W: np.ndarray, J: np.ndarray) -> np.ndarray:
    """A = 2 e_x^T W J, the task-space controls coefficient (12): a row of nv numbers."""
    return 2.0 * (W @ e_x) @ J


def task_controls_load(e_x: np.ndarray, e_xd: np.ndarray, W: np.ndarray, J: np.ndarray, drift_q: np.ndarray,
                       Jdot_u: np.ndarray, xdd_r: np.ndarray, a1: float, a2: float) -> float:  # fmt: skip
    """B of (13) in task space: -2 e_x_dot^T W e_x_dot - 2 e_x^T W (J_dot u - J M^-1 (C + G) - x_r_ddot)
    - 2 a1 e_x^T W e_x_dot - a2 phi.

    Args:
        drift_q: M^-1 (C(q, u) + G(q)), the joint-space drift.
        Jdot_u: J_dot u, the frame origin's acceleration at u_dot = 0.
    """
    We = W @ e_x
    return float(-2.0 * e_xd @ W @ e_xd - 2.0 * We @ (Jdot_u - J @ drift_q - xdd_r) - 2.0 * a1 * We @ e_xd
                 - a2 * e_x @ We)  # fmt: skip


def task_error_controls_load(e_x: np.ndarray, e_xd: np.ndarray, W: np.ndarray, a1: float, a2: float) -> float:
    """B' of the ``feedforward`` guard in task space (e_x_ddot = J tau'): B without its feedforward term."""
    We = W @ e_x
    return float(-2.0 * e_xd @ W @ e_xd - 2.0 * a1 * We @ e_xd - a2 * e_x @ We)


def dynamically_consistent_inverse(J: np.ndarray, Minv: np.ndarray, damping: float = DEFAULT_DAMPING) -> np.ndarray:
    """J_# = M^-1 J^T (J M^-1 J^T + lambda I)^-1 (nv x 3): J J_# = I where J has full rank (to lambda)."""
    MJt = Minv @ J.T
    Lam_inv = J @ MJt
    return MJt @ np.linalg.inv(Lam_inv + damping * np.eye(J.shape[0]))


def task_nullprojector(J: np.ndarray, J_sharp: np.ndarray) -> np.ndarray:
    """N = I - J_# J: the joint accelerations that do not move the frame (J N = 0), so A N = 0 too."""
    return np.eye(J.shape[1]) - J_sharp @ J


def kinematic_nullprojector(J: np.ndarray, damping: float = DEFAULT_DAMPING) -> np.ndarray:
    """N_k = I - J^+ J, J^+ = J^T (J J^T + lambda I)^-1: the orthogonal projector on J's null space (J N_k = 0, so
    A N_k = 0), symmetric, so that grad V^T N_k grad V >= 0: a potential's descent -k grad V stays a descent."""
    J_pinv = J.T @ np.linalg.inv(J @ J.T + damping * np.eye(J.shape[0]))
    return np.eye(J.shape[1]) - J_pinv @ J


def task_feedforward(drift_q: np.ndarray, J_sharp: np.ndarray, Jdot_u: np.ndarray, xdd_r: np.ndarray) -> np.ndarray:
    """w = M^-1 (C + G) + J_# (x_r_ddot - J_dot u): the controls that keep the frame on x_r (the guard's w)."""
    return drift_q + J_sharp @ (xdd_r - Jdot_u)


def orientation_error(R: np.ndarray, R_r: np.ndarray) -> np.ndarray:
    """e_o = log3(R R_r^T) [rad]: the rotation from the held orientation R_r to R, in the world's axes (the pose
    task's orientation half; the position half is e_x)."""
    return np.array(pin.log3(R @ R_r.T))


def orientation_error_jacobian(R_e: np.ndarray) -> np.ndarray:
    """L = Jlog3(R_e) R_e^T, with e_o_dot = L omega for a held R_r (omega the frame's angular velocity in the world).

    R_e = R R_r^T moves as R_e(t + h) = exp(omega h) R_e = R_e exp(R_e^T omega h), and Jlog3 is the derivative of
    log3 along the local (right) increment."""
    return np.array(pin.Jlog3(R_e)) @ R_e.T


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _jlog_coefficients(t: float) -> tuple[float, float]:
    """c(t) and c'(t) / t of Jlog3(exp(theta)) = I + S(theta)/2 + c(|theta|) S(theta)^2 (S the cross-product
    matrix), c = 1/t^2 - (1 + cos t) / (2 t sin t); their series below t = 1e-2 (error of order t^6)."""
    if t < 1e-2:
        t2 = t * t
        return 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0, 1.0 / 360.0 + t2 / 7560.0
    s, c = np.sin(t), np.cos(t)
    coef = 1.0 / (t * t) - (1.0 + c) / (2.0 * t * s)
    num = -2.0 * t * s * s - 2.0 * (1.0 + c) * (s + t * c)  # d/dt of (1 + cos t) / (2 t sin t), times 4 t^2 sin^2 t
    dcoef = -2.0 / t**3 - num / (4.0 * t * t * s * s)
    return coef, dcoef / t


def orientation_error_drift(R_e: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """L_dot omega, the part of e_o_ddot = L omega_dot + L_dot omega that the controls do not reach.

    L_dot = (d/dt Jlog3(R_e)) R_e^T + Jlog3(R_e) d/dt(R_e^T), and d/dt(R_e^T) omega = -R_e^T S(omega) omega = 0
    (S the cross-product matrix), so L_dot omega = (d/dt Jlog3) w, w = R_e^T omega.  With theta = log3(R_e),
    Jlog3 = I + S(theta)/2 + c S(theta)^2 and theta_dot = Jlog3 w:  d/dt Jlog3 = S(theta_dot)/2
    + (c'/t) (theta . theta_dot) S(theta)^2 + c (S(theta_dot) S(theta) + S(theta) S(theta_dot)).  (Pinocchio's
    Hlog3 is the same derivative, but NaN at R_e = I, where a held orientation starts; here the series of c
    carries it through.)"""
    theta = np.array(pin.log3(R_e))
    w = R_e.T @ omega
    c, g = _jlog_coefficients(float(np.linalg.norm(theta)))
    S = _skew(theta)
    theta_dot = w + 0.5 * S @ w + c * S @ (S @ w)
    S_dot = _skew(theta_dot)
    return 0.5 * S_dot @ w + g * float(theta @ theta_dot) * (S @ (S @ w)) + c * (S_dot @ (S @ w) + S @ (S_dot @ w))


__all__ = ["DEFAULT_DAMPING", "dynamically_consistent_inverse", "kinematic_nullprojector", "orientation_error",
           "orientation_error_drift", "orientation_error_jacobian", "task_controls_coefficient", "task_controls_load",
           "task_deviation", "task_deviation_rate", "task_error_controls_load", "task_feedforward",
           "task_nullprojector"]  # fmt: skip
