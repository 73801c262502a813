"""The paper's RP arm written out by hand, (116)-(118), (124) and (125).

Used to check Pinocchio's model of ``urdf/rp.urdf`` and by the design procedure.
q = (theta [rad], d [m]), u = (theta_dot [rad/s], d_dot [m/s]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RPArm:
    """Constants of section 12: l1 [m], m1, m2 [kg], Izz1, Izz2 [kg m^2], g [m/s^2]."""

    l1: float = 1.0
    m1: float = 10.5
    m2: float = 7.0
    Izz1: float = 30.0
    Izz2: float = 15.0
    g: float = 9.81

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) of (116)."""
        return np.diag([self.m1 * self.l1**2 + self.Izz1 + self.Izz2 + self.m2 * q[1] ** 2, self.m2])

    def coriolis(self, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """C(q, u) of (117)."""
        return np.array([2 * self.m2 * q[1] * u[0] * u[1], -self.m2 * q[1] * u[0] ** 2])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q) of (118)."""
        return np.array(
            [(self.m1 * self.l1 + self.m2 * q[1]) * self.g * math.cos(q[0]), self.m2 * self.g * math.sin(q[0])]
        )

    def coriolis_jacobian(self, q: np.ndarray, u_r: np.ndarray) -> np.ndarray:
        """C_m(q, u_r) = 1/2 dC/du of (124)."""
        return self.m2 * q[1] * np.array([[u_r[1], u_r[0]], [-u_r[0], 0.0]])

    def coriolis_jacobian_norm(self, q: np.ndarray, u_r: np.ndarray) -> float:
        """sigma_max(C_m(q, u_r)), derived from (124).

        C_m^T C_m = (m2 q2)^2 [[u2^2 + u1^2, u1 u2], [u1 u2, u1^2]], so
        sigma_max = m2 |q2| sqrt((2 u1^2 + u2^2 + sqrt(u2^4 + 4 u1^2 u2^2)) / 2).
        """
        return self.coriolis_jacobian_norm_as_printed(q, u_r) / math.sqrt(2.0)

    def coriolis_jacobian_norm_as_printed(self, q: np.ndarray, u_r: np.ndarray) -> float:
        """(125) exactly as printed: m2 |q2| sqrt(2 u1^2 + u2^2 + sqrt(u2^4 + 4 u1^2 u2^2)).

        It lacks the factor 1/2 under the outer root, so it is sqrt(2) times sigma_max(C_m).
        """
        a, b = u_r[0] ** 2, u_r[1] ** 2
        return self.m2 * abs(q[1]) * math.sqrt(2 * a + b + math.sqrt(b * b + 4 * a * b))
