"""Physical consistency of a body's ten inertial parameters (Wensing, Kim and Slotine 2017): a mass distribution
with these parameters exists if and only if the pseudo-inertia matrix

    J = [[ Sigma, h ], [ h^T, m ]],   Sigma = tr(I)/2 * 1 - I,   h = m c,

(I the rotational inertia about the body frame's origin, Pinocchio's ``toDynamicParameters`` order m, mc_x, mc_y,
mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz) is positive semi-definite; positive definite for a body that is not
flat, a line or a point.  It contains m > 0, the inertia about the centre of mass positive definite and its
triangle inequalities.  An identified body whose J has a negative eigenvalue is no body at all.

The log-Cholesky parameters (Rucker and Wensing 2022) make every body of a fit one: J = U U^T with U upper
triangular, its diagonal exp(z_1..z_4) and its six entries above z_5..z_10, ten unconstrained numbers whose every
value is a physically consistent body (J positive definite) and every such body one value.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

#: a body lighter than this [kg] is massless (a fit along a direction the torque does not see can drive a mass to
#: exactly 0, its log-Cholesky exponent to -inf): :func:`inertia` drops its first moments, which its consistency
#: bounds by sqrt(m), instead of dividing them by m
MASSLESS = 1e-9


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


def inertia(params: np.ndarray) -> pin.Inertia:
    """Pinocchio's inertia of the ten parameters (``Inertia.FromDynamicParameters``: c = h / m, the rotational
    inertia moved to the centre of mass), and of a massless body (m <= :data:`MASSLESS`) its rotational inertia about
    the origin with m = 0 and c = 0, where the division would give NaN (m = 0) or an arbitrary c."""
    p = np.asarray(params, dtype=float)
    if p[0] > MASSLESS:
        return pin.Inertia.FromDynamicParameters(p)
    ixx, ixy, iyy, ixz, iyz, izz = p[4:]
    return pin.Inertia(0.0, np.zeros(3), np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))


#: a margin at least -TOL counts as consistent (rounding: a fit at the cone's edge ends at -1e-16)
TOL = 1e-12


def physically_consistent(params: np.ndarray, tol: float = TOL) -> bool:
    """True where J is positive semi-definite (to ``tol`` of its largest eigenvalue)."""
    return consistency_margin(params) >= -tol


#: U's entries above the diagonal, in the order of z_5..z_10
_UPPER = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))


def parameters_of_pseudo_inertia(J: np.ndarray) -> np.ndarray:
    """The ten parameters of a pseudo-inertia J (the inverse of :func:`pseudo_inertia`: I = tr(Sigma) 1 - Sigma)."""
    sigma = J[:3, :3]
    inertia = np.trace(sigma) * np.eye(3) - sigma
    return np.array([J[3, 3], J[0, 3], J[1, 3], J[2, 3], inertia[0, 0], inertia[0, 1], inertia[1, 1], inertia[0, 2],
                     inertia[1, 2], inertia[2, 2]])  # fmt: skip


def _upper(z: np.ndarray) -> np.ndarray:
    U = np.diag(np.exp(z[:4]))
    for (i, j), v in zip(_UPPER, z[4:], strict=True):
        U[i, j] = v
    return U


#: U's entry that each z_k sets: the diagonal's (k, k), then _UPPER's
_ENTRY_ROW = np.array([0, 1, 2, 3, *(i for i, _ in _UPPER)])
_ENTRY_COL = np.array([0, 1, 2, 3, *(j for _, j in _UPPER)])
#: parameters_of_pseudo_inertia as the linear map it is (10 x 16, on J's entries row by row)
_PARAMETERS_OF_J = np.column_stack([parameters_of_pseudo_inertia(np.eye(16)[k].reshape(4, 4)) for k in range(16)])


def from_log_cholesky(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ten parameters of the body whose log-Cholesky parameters are ``z`` (size 10), and their Jacobian in z
    (10 x 10): dJ = dU U^T + U dU^T, linear in each entry of U.  For U's entry (a, b), dU = d E_ab (d = U_aa on the
    diagonal, where U_aa = exp(z), else 1), so dJ holds d U[:, b] as its row a plus d U[:, b] as its column a."""
    z = np.asarray(z, dtype=float)
    U = _upper(z)
    scale = np.ones(10)
    scale[:4] = np.diag(U)
    dJ = np.zeros((10, 4, 4))
    k = np.arange(10)
    cols = U[:, _ENTRY_COL].T * scale[:, None]  # row k: d_k U[:, b_k]
    dJ[k, _ENTRY_ROW, :] += cols
    dJ[k, :, _ENTRY_ROW] += cols
    return _PARAMETERS_OF_J @ (U @ U.T).ravel(), _PARAMETERS_OF_J @ dJ.reshape(10, 16).T


def log_cholesky(params: np.ndarray, floor: float = 1e-6) -> np.ndarray:
    """z of a body (the inverse of :func:`from_log_cholesky`); a body whose J is only semi-definite (a point mass, a
    rod) or not at all is first moved to the nearest definite one with eigenvalues at least ``floor`` of the largest."""
    J = pseudo_inertia(params)
    w, V = np.linalg.eigh(J)
    J = (V * np.maximum(w, floor * max(abs(w[-1]), 1e-300))) @ V.T
    flip = np.eye(4)[::-1]
    U = flip @ np.linalg.cholesky(flip @ J @ flip) @ flip  # J = U U^T, U upper triangular
    return np.concatenate([np.log(np.diag(U)), [U[i, j] for i, j in _UPPER]])


__all__ = ["MASSLESS", "TOL", "consistency_margin", "from_log_cholesky", "inertia", "log_cholesky",
           "parameters_of_pseudo_inertia", "physically_consistent", "pseudo_inertia"]
