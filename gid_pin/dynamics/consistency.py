"""Physical consistency of a body's ten inertial parameters (Wensing, Kim and Slotine 2017): a mass distribution
with these parameters exists if and only if the pseudo-inertia matrix

    J = [[ Sigma, h ], [ h^T, m ]],   Sigma = tr(I)/2 * 1 - I,   h = m c,

(I the rotational inertia about the body frame's origin, Pinocchio's ``toDynamicParameters`` order m, mc_x, mc_y,
mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz) is positive semi-definite; positive definite for a body that is not
flat, a line or a point.  It contains m > 0, the inertia about the centre of mass positive definite and its
triangle inequalities.  An identified body whose J has a negative eigenvalue is no body at all.
"""

from __future__ import annotations

import numpy as np


def pseudo_inertia(params: np.ndarray) -> np.ndarray:
    """J (4 x 4) of the ten parameters m, mc_x, mc_y, mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz (kg, kg m, kg m^2)."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = np.asarray(params, dtype=float)
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    out = np.empty((4, 4))
    out[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    out[:3, 3] = out[3, :3] = (hx, hy, hz)
    out[3, 3] = m
    return out


def consistency_margin(params: np.ndarray) -> float:
    """The smallest eigenvalue of J over its largest [-]: >= 0 for a physically consistent body, < 0 for none."""
    eig = np.linalg.eigvalsh(pseudo_inertia(params))
    return float(eig[0] / max(abs(eig[-1]), 1e-300))


def physically_consistent(params: np.ndarray, tol: float = 1e-12) -> bool:
    """True where J is positive semi-definite (to ``tol`` of its largest eigenvalue)."""
    return consistency_margin(params) >= -tol


__all__ = ["consistency_margin", "physically_consistent", "pseudo_inertia"]
