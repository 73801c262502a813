"""Gains a sampled loop can realise: the bounds of the design procedure's rate check, and the refusal a robot run
applies before the arm moves.

A law designed in continuous time runs on a robot once a period dt = 1 / control_rate, the torque held between
ticks.  Three of its gains have a bound at that rate, each derived where it is defined:

- the servo bandwidth omega of (10) (the slowest root of s^2 + a1 s + a2; for computed torque the slowest of
  s^2 + k_d s + k_p, joint by joint; for the operational-space peers the same of their K_d, K_p):
  :func:`bandwidth_for_rate`, the 45 deg phase margin the zero-order hold and the loop's delay leave;
- the nullspace gain of the GID, y = K u with K from (56): :func:`sampled_data_index`, dt lambda_max(Q) / 2 <=
  :data:`SAMPLED_INDEX_MAX`;
- the momentum observer's K_O dt <= :data:`OBSERVER_INDEX_MAX` (its forward-Euler residual,
  :mod:`gid_pin.control.compensation.observer`).

``gid-sim design`` reports them (:mod:`gid_pin.studies.design`); on a simulated plant a run past them is allowed
(it rings, and the run says so); on a robot the sampled loop refuses it before connecting
(:func:`unrealisable`).  The Cartesian impedance peer (a stiffness in N/m, no bandwidth without the frame's
inertia) and PD + gravity are not judged.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .guards import servo_bandwidth

#: the largest dt lambda_max(Q) / 2 the design accepts for a sampled loop (see :func:`sampled_data_index`)
SAMPLED_INDEX_MAX = 0.25
#: the phase margin [deg] the rate bound of the servo bandwidth keeps (see :func:`bandwidth_for_rate`)
PHASE_MARGIN_DEG = 45.0
#: the largest K_O dt the observer's forward-Euler residual accepts without ringing (see the observer's docstring)
OBSERVER_INDEX_MAX = 1.0


def sampled_data_index(Q: np.ndarray, control_rate: float) -> float:
    """dt lambda_max(Q) / 2, dt = 1 / control_rate: the discrete-time size of the nullspace gain.

    Near the goal the nullprojected gain is X = -R/2 with R ~ P Q (the closed form of (56) at
    c -> 0), a velocity damping of rate up to lambda_max(Q)/2 [1/s].  Held over a period dt, a
    damping u_dot = -k u_k gives u_k+1 = (1 - k dt) u_k: stable for k dt < 2, free of tick-to-tick
    sign flips for k dt < 1.  One tick of delay, u_k+1 = u_k - k dt u_k-1, is stable only for
    k dt < 1, and its roots are real (no oscillation) for k dt <= 1/4.  So the design asks
    dt lambda_max(Q) / 2 <= 1/4 (:data:`SAMPLED_INDEX_MAX`), i.e. lambda_max(Q) <= control_rate / 2.
    """
    return float(np.linalg.eigvalsh(Q)[-1]) / (2.0 * control_rate)


def bandwidth_for_rate(control_rate: float, delay: int = 0) -> float:
    """The largest servo bandwidth omega [1/s] a sampled loop at ``control_rate`` [Hz] with ``delay`` ticks allows.

    Near the goal every controller of the family acts as e'' = -omega^2 e - 2 omega e' (computed torque
    exactly; GID under the feedforward guard with a2/2 = omega^2 along e_q).  Its open loop
    (2 omega s + omega^2) / s^2 crosses over at omega_c = omega sqrt(2 + sqrt 5) with a phase margin of
    atan(2 omega_c / omega) = 76.3 deg.  The zero-order hold and the delay add a dead time
    tau = (delay + 1/2) dt, which takes omega_c tau [rad] off that margin.  Keeping
    :data:`PHASE_MARGIN_DEG`: omega <= (76.3 deg - 45 deg) / (sqrt(2 + sqrt 5) tau).
    """
    dt = 1.0 / control_rate
    tau = (delay + 0.5) * dt
    k = math.sqrt(2.0 + math.sqrt(5.0))
    margin0 = math.atan(2.0 * k)
    return (margin0 - math.radians(PHASE_MARGIN_DEG)) / (k * tau)


def servo_gains(controller) -> tuple[float, str] | None:
    """(omega [1/s], the config key that sets it) of a controller of the family (inside a compensation too), or None
    where it has no servo bandwidth of its own (the Cartesian impedance, PD + gravity)."""
    inner = getattr(controller, "inner", controller)
    prm = getattr(inner, "params", None)
    if prm is not None and hasattr(prm, "a1") and hasattr(prm, "a2"):  # the GID, joint or task space
        return servo_bandwidth(prm.a1, prm.a2), "controller.a2"
    name = getattr(inner, "name", "")
    if name == "computed torque" and hasattr(inner, "kp"):
        w = max(servo_bandwidth(float(d), float(p)) for p, d in zip(inner.kp, inner.kd, strict=True))
        return w, "controller.kp"
    if name in ("operational_space", "task_qp") and hasattr(inner, "K"):
        return servo_bandwidth(float(inner.D), float(inner.K)), "controller.kp"
    if hasattr(inner, "a1") and hasattr(inner, "a2"):  # pink + GID
        return servo_bandwidth(inner.a1, inner.a2), "controller.a2"
    return None


def observer_gain(controller) -> float | None:
    """K_O [1/s] of a compensation's momentum observer, or None."""
    for m in getattr(controller, "mechanisms", ()):
        if type(m).__name__ == "MomentumObserver":
            return float(m.gain)
    return None


class Beyond(NamedTuple):
    """A gain past its bound: the config key it comes from, the bound as an expectation, and its value."""

    key: str
    expected: str
    got: str

    def __str__(self) -> str:
        return f"{self.key}: expected {self.expected}, got {self.got}"


def unrealisable(controller, control_rate: float, delay: int = 0) -> list[Beyond]:
    """What of the controller's gains a sampled loop at ``control_rate`` [Hz] with ``delay`` ticks cannot realise,
    one :class:`Beyond` a gain (empty where all are within)."""
    out = []
    servo = servo_gains(controller)
    if servo is not None:
        w, key = servo
        bound = bandwidth_for_rate(control_rate, delay)
        if not w <= bound:
            out.append(Beyond(key, f"a servo bandwidth <= {bound:.4g} 1/s, what a {control_rate:g} Hz loop with "
                              f"{delay} tick(s) of delay realises ({PHASE_MARGIN_DEG:g} deg of phase margin)",
                              f"{w:.4g} 1/s"))  # fmt: skip
    prm = getattr(getattr(controller, "inner", controller), "params", None)
    Q = getattr(prm, "Q", None)
    if Q is not None and np.ndim(Q) == 2:
        index = sampled_data_index(np.asarray(Q, dtype=float), control_rate)
        if not index <= SAMPLED_INDEX_MAX:
            out.append(Beyond("controller.Q", f"lambda_max(Q) <= {2 * SAMPLED_INDEX_MAX * control_rate:.4g} at "
                              f"{control_rate:g} Hz (dt lambda_max(Q) / 2 <= {SAMPLED_INDEX_MAX:g}: else the nullspace "
                              "gain rings)", f"{2 * index * control_rate:.4g}"))  # fmt: skip
    k_o = observer_gain(controller)
    if k_o is not None and not k_o / control_rate <= OBSERVER_INDEX_MAX:
        out.append(Beyond("controller.observer_gain", f"K_O <= {OBSERVER_INDEX_MAX * control_rate:.4g} 1/s at "
                          f"{control_rate:g} Hz (K_O dt <= {OBSERVER_INDEX_MAX:g}: else the residual rings, past 2 it "
                          "diverges)", f"{k_o:.4g} 1/s"))  # fmt: skip
    return out


__all__ = ["Beyond", "OBSERVER_INDEX_MAX", "PHASE_MARGIN_DEG", "SAMPLED_INDEX_MAX", "bandwidth_for_rate",
           "observer_gain",
           "sampled_data_index", "servo_gains", "unrealisable"]
