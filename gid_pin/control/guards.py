"""Guards: remedies for the law's singularity at its own target, e_q = 0.

Why a guard is needed (the paper's terms).  With A = 2 e_q^T (12), A^+ = e_q / (2 |e_q|^2)
and the particular part of (111) is

    A^+ B = e^ [ e^T w - |e_qd|^2 / |e_q| - a1 e^T e_qd - a2 |e_q| / 2 ],   e^ = e_q / |e_q|,

with w = M^-1 (C + G) + qdd_r the acceleration the arm needs to stay on the reference.  It
keeps a size of order |w| along a direction e^ that is undefined at e_q = 0, and the DSGI's
scaling |e_u|_p^p (22) does not help once e_u = u - u_r has decayed (it does, long before
e_q).  A sampled loop cannot follow e^ once it turns by radians per tick.

The guards (``controller.guard``), each derived in its function's docstring:

- ``none``: the law as printed.
- ``floor`` (b): a constant floor rho_0 in the DSGI's denominator.
- ``error_damping`` (a): a floor that grows with the error, kappa |A|.
- ``feedforward`` (c): w outside the servo-constraint, F = M (qdd_r + tau') + C + G, and the
  GID law on the error dynamics e_q'' = tau' (with the floor rho_0, so it is defined at 0).
- ``handoff`` (d): ``feedforward``, blended smoothly into the linear error feedback
  tau' = -K_d e_qd - K_p e_q inside |e_q| < epsilon.
"""

from __future__ import annotations

import math

import numpy as np

from . import law

GUARDS = ("none", "floor", "error_damping", "feedforward", "handoff")
#: the guards that take w = M^-1 (C + G) + qdd_r out of the servo-constraint
FEEDFORWARD = ("feedforward", "handoff")


def servo_bandwidth(a1: float, a2: float) -> float:
    """omega [1/s]: the magnitude of the slowest root of s^2 + a1 s + a2 (the servo-constraint (10))."""
    disc = a1 * a1 - 4.0 * a2
    if disc < 0:  # complex roots: both have magnitude sqrt(a2)
        return math.sqrt(a2)
    return (a1 - math.sqrt(disc)) / 2.0


def regularisation(guard: str, A: np.ndarray, rho_0: float, kappa: float) -> float:
    """The guard's term rho added to the DSGI's denominator: A_s^+ = A^T / (|A|^2 + s(e_u) + rho).

    - ``floor``: rho = rho_0 [rad^2].  |A_s^+ B| <= |A| |B| / (|A|^2 + rho_0) <= |B| / (2 sqrt(rho_0)),
      bounded everywhere; as e_q -> 0 it vanishes like |e_q| |B| / rho_0, so the law is continuous at
      e_q = 0.  The realisation factor A A_s^+ = |A|^2 / (|A|^2 + rho_0) (96) is 1/2 at |e_q| =
      sqrt(rho_0) / 2: outside that radius (10) is realised almost exactly, inside it fades.  The
      price: A_s^+ B also carries the feedforward e^T w, which fades with it, so the error can only be
      ultimately bounded, at a radius that grows with |w| (gravity) and rho_0.
    - ``error_damping``: rho = kappa |A| [rad^2, kappa in rad].  Then A_s^+ B -> e^ B / kappa as
      e_q -> 0, with B -> 0 at the goal (e_q, e_qd) = (0, 0): bounded (|B| / kappa) and continuous at
      the goal.  Realised where |A| >> kappa; inside, the same fading of the feedforward as ``floor``.
    - ``feedforward`` and ``handoff``: rho = rho_0, on the error-dynamics law (there, B' has no
      feedforward term, so the fading costs nothing but the servo-constraint's own rate inside
      |e_q| ~ sqrt(rho_0) / 2).
    - ``none``: 0.
    """
    if guard == "none":
        return 0.0
    if guard == "error_damping":
        return kappa * float(np.sqrt(A @ A))
    return rho_0


def regularised_nullprojector(A: np.ndarray, rho: float) -> np.ndarray:
    """P_rho = I - A^T A / (|A|^2 + rho), the projector of the auxiliary part under ``floor`` and ``error_damping``.

    The CCNP P = I - A^T A / |A|^2 (16) is discontinuous at A = 0 (its direction is e_q / |e_q|),
    so P X u with u -> qd_r != 0 keeps an O(|X| |qd_r|) jump there, guard or not.  P_rho -> I as
    A -> 0 and P_rho -> P where |A|^2 >> rho; A P_rho = A rho / (|A|^2 + rho), the same leak into
    (10) as the DSGI's 1 - A A_s^+.  (The feedforward guards keep P: their auxiliary part acts on
    e_qd, which vanishes at the goal, so P X e_qd is continuous there.)
    """
    nrm2 = float(A @ A)
    if nrm2 + rho <= law.A_ZERO:
        return np.eye(A.size)
    return np.eye(A.size) - law._outer(A, A) / (nrm2 + rho)


def error_controls_load(e_q: np.ndarray, e_qd: np.ndarray, a1: float, a2: float) -> float:
    """B' of the error dynamics e_q'' = tau' (guard ``feedforward``): (13) without its feedforward term.

    With F = M (qdd_r + tau') + C + G the closed loop on the model is e_q'' = tau' exactly, and (10)
    reads A tau' = B' with B' = -2 |e_qd|^2 - 2 a1 e_q^T e_qd - a2 |e_q|^2 = B - 2 e_q^T w (13).
    B' = O(|e_q| |e_qd|, |e_qd|^2): it vanishes at the goal, so A_s^+ B' does too.
    """
    return float(-2.0 * e_qd @ e_qd - 2.0 * a1 * e_q @ e_qd - a2 * e_q @ e_q)


def handoff_weight(e_norm: float, epsilon: float) -> float:
    """sigma(|e_q|) in [0, 1]: 0 inside |e_q| <= epsilon, 1 outside 2 epsilon, a C^1 smoothstep between.

    sigma(x) = 3 s^2 - 2 s^3 with s = (x - epsilon) / epsilon clipped to [0, 1].
    """
    s = min(max((e_norm - epsilon) / epsilon, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def handoff(tau_gid: np.ndarray, e_q: np.ndarray, e_qd: np.ndarray, epsilon: float, kp: float, kd: float) -> np.ndarray:
    """Guard ``handoff`` (d): tau' = sigma tau'_GID + (1 - sigma) (-K_d e_qd - K_p e_q).

    With the feedforward outside the servo-constraint, tau' is the commanded error acceleration.
    Inside |e_q| < epsilon it is the linear feedback e'' + K_d e' + K_p e = 0 (K_p = omega^2, K_d =
    2 omega, omega of :func:`servo_bandwidth`): on the model, the goal is then exponentially stable,
    and in a sampled loop the law near the goal is computed torque, with its known sampled-data
    behaviour.  Outside 2 epsilon it is the GID error law; between, a C^1 blend, so tau' is
    continuous everywhere and smooth in e_q.  What it guarantees: asymptotic tracking on the model
    from wherever the GID law brings |e_q| below epsilon (the paper's domain of attraction).
    """
    sigma = handoff_weight(float(np.sqrt(e_q @ e_q)), epsilon)
    if sigma == 1.0:
        return tau_gid
    linear = -kd * e_qd - kp * e_q
    return sigma * tau_gid + (1.0 - sigma) * linear


__all__ = ["FEEDFORWARD", "GUARDS", "error_controls_load", "handoff", "handoff_weight", "regularisation",
           "regularised_nullprojector", "servo_bandwidth"]  # fmt: skip
