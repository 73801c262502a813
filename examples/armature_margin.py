"""Why the GID's margin to unmodelled rotor inertia is smaller than computed torque's: the kinetic term of (13).

A two-joint arm with a constant inertia M (one heavy mode, one light, their axes turned off the joints'), the
plant M + s * 0.2175 kg m^2 on each joint (the robustness matrix's ``armature`` case on the Panda's first joints
is s = 1), sampled at 1 kHz with the force held; the model's M is all the controller knows, and a disturbance
observer (K_O = 150 1/s, then a low pass of 300 1/s on its residual, the Panda config's until 2026-12-24)
estimates the torque the model misses and subtracts it, as ``compensation: [observer]`` does.  Three laws on the
error dynamics e'' = tau' (the ``feedforward`` guard, F = M (qdd_r + tau') - r_hat):

* ``gid``: the GID of the Panda's candidate reading (a1 = 30, a2 = 200, Q = 50, beta = 0.6,
  delta = 0.1, p = 4 ``p_power`` scaling, rho_0 = 1e-12), composed of :mod:`gid_pin.control.law`'s functions:
  tau' = A_s^+ B' + P X e_qd with B' = -2 |e_qd|^2 - 2 a1 e_q^T e_qd - a2 |e_q|^2;
* ``gid_no_kinetic``: the same without B''s kinetic term -2 |e_qd|^2.  Through A_s^+ that term is the
  acceleration -e_q |e_qd|^2 / |e_q|^2 (what makes phi = |e_q|^2 follow (10) exactly): a gain that grows
  without bound as the error passes near zero with speed.  Without it the law's radial part is a PD,
  -a1 n n^T e_qd - a2/2 e_q, and (10) is no longer realised;
* ``computed_torque``: K_p = omega^2, K_d = 2 omega (omega = 10 1/s), the robustness matrix's.

Run ``python examples/armature_margin.py``: the largest |e_q| of the last 10 s of 20 s [rad] for each s, or
the time the error passed 3 rad.  docs/robustness.md gives the numbers and the Panda's runs beside them.
"""

from __future__ import annotations

import numpy as np

from gid_pin.control import guards, law
from gid_pin.control.controller import GIDParameters, null_control_gain

#: the Panda's candidate reading (docs/robustness.md, "The Panda's reading ..."): ``desired``, a low floor, Q = 50
PARAMS = GIDParameters(Q=50.0 * np.eye(2), a1=30.0, a2=200.0, p=4.0, beta=0.6, delta=0.1, rho_0=1e-12,
                       reference_velocity="desired")  # fmt: skip
OMEGA = 10.0
#: the armature per unit of s [kg m^2]: 2.5e-3 kg m^2 per N m of an effort limit of 87 N m
ARMATURE = 0.2175


def gid(e: np.ndarray, ed: np.ndarray, kinetic: bool = True) -> np.ndarray:
    """tau' of the feedforward guard (guards.error_controls_load, (22), and the gain (56)/(109) as
    the controller computes it, null_control_gain); without B''s -2|e_qd|^2."""
    prm = PARAMS
    A = law.controls_coefficient(e)
    B = guards.error_controls_load(e, ed, prm.a1, prm.a2)
    if not kinetic:
        B += 2.0 * float(ed @ ed)
    A_s = law.dsgi(A, ed, prm.p, prm.scaling, prm.rho_0)  # e_u = e_qd: the desired reading
    P = law.nullprojector(A)
    X, _ = null_control_gain(prm, A, 2.0 * ed, np.zeros((e.size, e.size)), P)
    return law.control_law(A_s, B, P, X, ed, True)


def computed_torque(e: np.ndarray, ed: np.ndarray) -> np.ndarray:
    return -(OMEGA**2) * e - 2.0 * OMEGA * ed


LAWS = {"gid": gid, "gid_no_kinetic": lambda e, ed: gid(e, ed, kinetic=False), "computed_torque": computed_torque}


def inertia(light: float = 0.05, angle: float = 0.7) -> np.ndarray:
    """The model's M [kg m^2]: eigenvalues 1 and ``light``, the eigenvectors turned by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([1.0, light]) @ R.T


def track(law_, s: float, duration: float = 20.0, e0: tuple = (0.05, -0.05), window: float = 10.0,
          rate: float = 1000.0, observer_gain: float = 150.0,
          observer_filter: float = 300.0) -> tuple[float, float]:  # fmt: skip
    """(the largest |e_q| of the last ``window`` s, or inf; the time of the end) of ``law_`` on the plant
    M + s * ARMATURE, from q(0) = q_r(0) + e0 [rad] (|e0| = 0.071 rad by default) and u(0) = qd_r(0).

    The reference is 0.5 sin(0.2 pi t), 0.4 sin(0.2 pi t) [rad]; the plant integrates exactly under a held force;
    the observer's residual M qdd - F (qdd the tick's mean acceleration) through K_O / (s + K_O) and the filter.
    """
    M = inertia()
    Mp_inv = np.linalg.inv(M + s * ARMATURE * np.eye(2))
    amp, w0, dt = np.array([0.5, 0.4]), 0.2 * np.pi, 1.0 / rate
    q, u = np.array(e0, dtype=float), amp * w0
    r1, r2, u_prev, F_prev, tail = np.zeros(2), np.zeros(2), u.copy(), np.zeros(2), 0.0
    for k in range(int(round(duration * rate))):
        t = k * dt
        if k > 0:
            residual = M @ ((u - u_prev) / dt) - F_prev
            r1 = r1 + observer_gain * dt * (residual - r1)
            r2 = r2 + observer_filter * dt * (r1 - r2)
        q_r, qd_r, qdd_r = amp * np.sin(w0 * t), amp * w0 * np.cos(w0 * t), -amp * w0**2 * np.sin(w0 * t)
        e = q - q_r
        if not np.all(np.isfinite(e)) or float(np.abs(e).max()) > 3.0:
            return float("inf"), t
        if t >= duration - window:
            tail = max(tail, float(np.linalg.norm(e)))
        F = M @ (qdd_r + law_(e, u - qd_r)) - r2
        a = Mp_inv @ F
        u_prev, F_prev = u.copy(), F
        q, u = q + dt * u + 0.5 * dt * dt * a, u + dt * a
    return tail, duration


STARTS = {"from 0.071 rad": (0.05, -0.05), "on the reference": (0.0, 0.0)}


def main(scales=(0.0, 1.0, 2.0, 2.5, 3.0, 4.0, 5.0), duration: float = 20.0) -> dict:
    """Print and return {start: {law: {s: tail [rad] or inf}}}."""
    out: dict = {}
    for start, e0 in STARTS.items():
        out[start] = {name: {} for name in LAWS}
        print(f"{'s (' + start + ')':<24}" + "".join(f"{name:>18}" for name in LAWS))
        for s in scales:
            cells = []
            for name, law_ in LAWS.items():
                tail, t_end = track(law_, s, duration, e0)
                out[start][name][s] = tail
                cells.append(f"{tail:18.3g}" if np.isfinite(tail) else f"{f'off at {t_end:.1f} s':>18}")
            print(f"{s:<24g}" + "".join(cells), flush=True)
    return out


if __name__ == "__main__":
    main()
