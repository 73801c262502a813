"""The paper's control system design procedure (section 11) as numbers.

Step 2: the roots of s^2 + a1 s + a2 (overdamped or not).
Step 4, (83): gamma_min = 2 sup sigma_max(C_m(q, u_r)) over the admissible set.
Step 5, (71)/(81): inf lambda_min(M(q)) and whether lambda_min(Q) > 2 gamma / lambda_min(M).
Step 7, (84)-(85): |e_u(t0)| against the estimate |e_u_gamma| of the domain of attraction.

The admissible set is a box: q within the joint limits (or the config's bounds), u_r
within velocity bounds (the config's, or by default the reference's own max |q_r_dot|
over the run).  Suprema and infima are found by sampling plus local refinement with
scipy (L-BFGS-B within the box), so they are lower (resp. upper) estimates of the true
sup (inf), never above (below) it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..control.controller import GIDController
from ..control.realisable import (
    OBSERVER_INDEX_MAX,
    PHASE_MARGIN_DEG,
    SAMPLED_INDEX_MAX,
    bandwidth_for_rate,
    sampled_data_index,
)
from ..dynamics.model import RobotModel
from ..reference.trajectories import Reference

#: coordinates used for a joint without finite limits [rad]
UNBOUNDED_ANGLE = math.pi


@dataclass(frozen=True)
class Box:
    """lower <= x <= upper, componentwise."""

    lower: np.ndarray
    upper: np.ndarray

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(self.lower, self.upper, size=(n, self.lower.size))

    def corners(self) -> np.ndarray:
        k = self.lower.size
        if k > 12:
            return np.zeros((0, k))
        idx = (np.arange(2**k)[:, None] >> np.arange(k)) & 1
        return np.where(idx == 1, self.upper, self.lower)


@dataclass(frozen=True)
class Extremum:
    """An estimated sup or inf: its value and where it was found."""

    value: float
    q: list[float]
    u_r: list[float] | None = None


def servo_constraint_roots(a1: float, a2: float) -> tuple[np.ndarray, bool]:
    """Roots of s^2 + a1 s + a2 (step 2) and whether (10) is overdamped (a1^2 > 4 a2, real distinct roots)."""
    roots = np.roots([1.0, a1, a2])
    return roots, a1 * a1 > 4.0 * a2


def position_box(robot: RobotModel, lower=None, upper=None) -> Box:
    """q bounds: the config's where given, else the URDF joint limits; unlimited joints get [-pi, pi]."""
    lo, hi = robot.position_bounds()
    lo = np.where(np.isfinite(lo), lo, -UNBOUNDED_ANGLE)
    hi = np.where(np.isfinite(hi), hi, UNBOUNDED_ANGLE)
    if lower is not None:
        lo = np.asarray(lower, dtype=float)
    if upper is not None:
        hi = np.asarray(upper, dtype=float)
    return Box(lo, hi)


def reference_velocity_bound(reference: Reference, duration: float, dt: float = 1e-3) -> np.ndarray:
    """max over t in [0, duration] of |q_r_dot(t)|, per joint, on a grid of step dt [rad/s or m/s]."""
    ts = np.arange(0.0, duration + dt / 2, dt)
    return np.max(np.abs(np.array([reference(t).qd for t in ts])), axis=0)


def _refine(fun, x0s: np.ndarray, box: Box) -> tuple[float, np.ndarray]:
    """Minimize fun from each start within the box; the best value and point."""
    best_val, best_x = math.inf, None
    bounds = list(zip(box.lower, box.upper, strict=True))
    for x0 in x0s:
        res = minimize(fun, x0, method="L-BFGS-B", bounds=bounds)
        x = np.clip(res.x, box.lower, box.upper)
        val = float(fun(x))
        if val < best_val:
            best_val, best_x = val, x
    return best_val, best_x


def sup_coriolis_jacobian_norm(
    robot: RobotModel, q_box: Box, u_box: Box, samples: int = 2000, seed: int = 0, starts: int = 5
) -> Extremum:
    """sup over q in q_box, u_r in u_box of sigma_max(C_m(q, u_r)) (the sup in (83) and (85))."""
    n = robot.nv
    joint = Box(np.r_[q_box.lower, u_box.lower], np.r_[q_box.upper, u_box.upper])

    def neg_sigma(x):
        Cm = robot.coriolis_jacobian(robot.configuration(x[:n]), x[n:])
        return -float(np.linalg.norm(Cm, 2))

    rng = np.random.default_rng(seed)
    pts = np.vstack([joint.sample(rng, samples), joint.corners()])
    vals = np.array([neg_sigma(x) for x in pts])
    order = np.argsort(vals)[:starts]
    val, x = _refine(neg_sigma, pts[order], joint)
    return Extremum(-val, x[:n].tolist(), x[n:].tolist())


def inf_mass_matrix_eigenvalue(robot: RobotModel, q_box: Box, samples: int = 2000, seed: int = 0, starts: int = 5):
    """inf over q in q_box of lambda_min(M(q)) (the bound in (71)/(81))."""

    def lam(x):
        return float(np.linalg.eigvalsh(robot.mass_matrix(robot.configuration(x)))[0])

    rng = np.random.default_rng(seed)
    pts = np.vstack([q_box.sample(rng, samples), q_box.corners()])
    vals = np.array([lam(x) for x in pts])
    order = np.argsort(vals)[:starts]
    val, x = _refine(lam, pts[order], q_box)
    return Extremum(val, x.tolist())


def domain_of_attraction_estimate(
    robot: RobotModel, q0: np.ndarray, u0: np.ndarray, u_r0: np.ndarray, sup_sigma: float
) -> tuple[float, float]:
    """(|e_u(t0)|, |e_u_gamma|) of (84)-(85).

    |e_u_gamma| = |C(q0, u0) - C(q0, u_r0) - 2 C_m(q0, u_r0) e_u(t0)| / (2 sup sigma_max(C_m)).
    """
    e_u0 = u0 - u_r0
    g = robot.coriolis(q0, u0) - robot.coriolis(q0, u_r0) - 2.0 * robot.coriolis_jacobian(q0, u_r0) @ e_u0
    return float(np.linalg.norm(e_u0)), float(np.linalg.norm(g) / (2.0 * sup_sigma))


def bandwidth_for_effort(robot: RobotModel, reference: Reference, q0: np.ndarray, u0: np.ndarray,
                         upper: float) -> float:  # fmt: skip
    """The largest omega <= upper [1/s] whose first command fits the URDF's effort limits.

    The command at t0 of the linear design, F = G(q0) + C(q0, u0) u0 + M(q0) (q_r_ddot - 2 omega e_qd - omega^2
    e_q), is what computed torque sends, and what GID sends too under the feedforward guard up to the
    servo-constraint's shaping; |F_j| <= effort_j for every joint is solved for omega by bisection (inf where
    no joint has a limit, 0 where even omega = 0 does not fit).
    """
    effort = robot.effort_limits()
    if not np.isfinite(effort).any():
        return math.inf
    ref = reference(0.0)
    e_q = robot.difference(robot.configuration(ref.q), q0)
    e_qd = u0 - ref.qd
    M = robot.mass_matrix(q0)
    G = robot.gravity(q0)
    nle = robot.coriolis(q0, u0, G) + G

    def fits(w: float) -> bool:
        F = nle + M @ (ref.qdd - 2.0 * w * e_qd - w * w * e_q)
        return bool(np.all(np.abs(F) <= effort))

    if not fits(0.0):
        return 0.0
    if fits(upper):
        return upper
    lo, hi = 0.0, upper
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fits(mid) else (lo, mid)
    return lo


@dataclass
class DesignReport:
    """Everything the design procedure computed; ``to_dict`` is design.json."""

    a1: float
    a2: float
    roots: list[complex]
    overdamped: bool
    q_lower: list[float]
    q_upper: list[float]
    u_r_bound: list[float]
    u_r_bound_source: str
    sup_sigma: Extremum
    gamma_min: float
    gamma: float
    gamma_ok: bool
    inf_lambda_M: Extremum
    lambda_min_Q: float
    Q_threshold: float
    Q_ok: bool
    Q_threshold_at_gamma_min: float
    e_u0_norm: float
    e_u_gamma_norm: float
    in_domain: bool
    control_rate: float = 1000.0  #: [Hz] the rate the sampled-data limit is computed for
    sampled_index: float = 0.0  #: dt lambda_max(Q) / 2 with dt = 1 / control_rate
    sampled_ok: bool = True  #: sampled_index <= SAMPLED_INDEX_MAX
    Q_max_for_rate: float = 0.0  #: the largest c of Q = c I that keeps sampled_index <= SAMPLED_INDEX_MAX
    guard: str = "feedforward"  #: the controller's guard: (81) and (83) are judged only where it applies them
    delay: int = 0  #: [ticks] the loop's delay the bandwidth is judged for
    omega: float = 0.0  #: the servo bandwidth of (10) [1/s] (the magnitude of its slowest root)
    omega_max_rate: float = 0.0  #: the largest omega the rate and the delay allow (:func:`bandwidth_for_rate`)
    omega_max_effort: float = 0.0  #: the largest omega whose first command fits the effort limits
    observer_gain: float | None = None  #: K_O [1/s] of the compensation's observer, if it has one
    observer_index: float | None = None  #: K_O dt

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["roots"] = [[float(np.real(r)), float(np.imag(r))] for r in self.roots]
        return d


def design_report(
    controller: GIDController,
    q0: np.ndarray,
    u0: np.ndarray,
    duration: float,
    q_lower=None,
    q_upper=None,
    velocity_bound=None,
    samples: int = 2000,
    seed: int = 0,
    control_rate: float = 1000.0,
    delay: int = 0,
    observer_gain: float | None = None,
) -> DesignReport:
    """Run steps 2, 4, 5 and 7 of section 11 for a controller and an initial state, the sampled-data limit of
    :func:`sampled_data_index` at ``control_rate`` [Hz], the servo bandwidths the rate, the ``delay`` [ticks] and
    the effort limits allow, and the observer's K_O dt where ``observer_gain`` is given."""
    from ..control.guards import servo_bandwidth

    controller = getattr(controller, "inner", controller)  # a compensation wraps the GID controller
    robot, prm = controller.robot, controller.params
    roots, overdamped = servo_constraint_roots(prm.a1, prm.a2)
    q_box = position_box(robot, q_lower, q_upper)
    if velocity_bound is None:
        vb = reference_velocity_bound(controller.reference, duration)
        source = f"max |q_r_dot| of the reference over [0, {duration:g}] s"
    else:
        vb = np.abs(np.asarray(velocity_bound, dtype=float))
        source = "config design.velocity_bound"
    u_box = Box(-vb, vb)
    sup = sup_coriolis_jacobian_norm(robot, q_box, u_box, samples, seed)
    gamma_min = 2.0 * sup.value
    lam_M = inf_mass_matrix_eigenvalue(robot, q_box, samples, seed)
    lam_Q = float(np.linalg.eigvalsh(prm.Q)[0])
    threshold = 2.0 * prm.gamma / lam_M.value
    u_r0 = controller.initial_reference_velocity(0.0)
    e_u0, e_ug = domain_of_attraction_estimate(robot, q0, u0, u_r0, sup.value)
    return DesignReport(
        a1=prm.a1,
        a2=prm.a2,
        roots=list(roots),
        overdamped=bool(overdamped),
        q_lower=q_box.lower.tolist(),
        q_upper=q_box.upper.tolist(),
        u_r_bound=vb.tolist(),
        u_r_bound_source=source,
        sup_sigma=sup,
        gamma_min=gamma_min,
        gamma=prm.gamma,
        gamma_ok=bool(prm.gamma > gamma_min),
        inf_lambda_M=lam_M,
        lambda_min_Q=lam_Q,
        Q_threshold=threshold,
        Q_ok=bool(lam_Q > threshold),
        Q_threshold_at_gamma_min=2.0 * gamma_min / lam_M.value,
        e_u0_norm=e_u0,
        e_u_gamma_norm=e_ug,
        in_domain=bool(e_u0 < e_ug),
        control_rate=float(control_rate),
        sampled_index=sampled_data_index(prm.Q, control_rate),
        sampled_ok=bool(sampled_data_index(prm.Q, control_rate) <= SAMPLED_INDEX_MAX),
        Q_max_for_rate=2.0 * SAMPLED_INDEX_MAX * control_rate,
        guard=prm.guard,
        delay=int(delay),
        omega=servo_bandwidth(prm.a1, prm.a2),
        omega_max_rate=(w_rate := bandwidth_for_rate(control_rate, delay)),
        omega_max_effort=bandwidth_for_effort(robot, controller.reference, q0, u0, w_rate),
        observer_gain=observer_gain,
        observer_index=None if observer_gain is None else observer_gain / control_rate,
    )


def format_report(r: DesignReport, joint_names: list[str]) -> str:
    """The human-readable report printed by ``gid-sim design``."""

    def vec(x):
        return "[" + ", ".join(f"{v:.4g}" for v in x) + "]"

    roots = ", ".join(
        f"{complex(z).real:.4g}{complex(z).imag:+.4g}j" if abs(complex(z).imag) > 0 else f"{complex(z).real:.4g}"
        for z in r.roots
    )
    # (81) and (83) bound the nullspace gain against C_m of the drift M^-1 (C + G): under the feedforward guards
    # the law acts on the error dynamics e_q'' = tau', which has no drift and no C_m (guards.py), so neither applies
    applies = r.guard not in ("feedforward", "handoff")
    why = (f"does not apply under guard {r.guard} (the law acts on the error dynamics, which have no C_m; "
           "docs/robustness.md)")  # fmt: skip
    lines = [
        f"step 2  servo-constraint (10): s^2 + {r.a1:g} s + {r.a2:g}, roots {roots}: "
        + ("overdamped" if r.overdamped else "WARNING: not overdamped (a1^2 <= 4 a2), phi may oscillate"),
        f"        admissible q in {vec(r.q_lower)} .. {vec(r.q_upper)} ({', '.join(joint_names)})",
        f"        admissible |u_r| <= {vec(r.u_r_bound)} ({r.u_r_bound_source})",
        f"step 4  (83): sup sigma_max(C_m) = {r.sup_sigma.value:.6g} "
        f"at q = {vec(r.sup_sigma.q)}, u_r = {vec(r.sup_sigma.u_r)}",
        f"        gamma_min = 2 sup = {r.gamma_min:.6g}; configured gamma = {r.gamma:g}: "
        + (("satisfies (83)" if r.gamma_ok else "does NOT satisfy (83)") if applies else why),
        f"step 5  inf lambda_min(M) = {r.inf_lambda_M.value:.6g} at q = {vec(r.inf_lambda_M.q)}",
        f"        (81): lambda_min(Q) = {r.lambda_min_Q:.6g} vs 2 gamma / lambda_min(M) = {r.Q_threshold:.6g}: "
        + (("satisfied" if r.Q_ok else f"NOT satisfied; Q = c I needs c > {r.Q_threshold:.6g}") if applies else why),
        *([f"        with gamma = gamma_min, Q = c I needs c > {r.Q_threshold_at_gamma_min:.6g}"] if applies else []),
        f"step 7  (84)-(85): |e_u(t0)| = {r.e_u0_norm:.4g}, |e_u_gamma| = {r.e_u_gamma_norm:.4g}: "
        + (("e_u(t0) is in D" if r.in_domain else "e_u(t0) is NOT in the estimated domain D") if applies else
           "the domain D of (84) rests on (81) and (83), so it " + why),  # fmt: skip
        f"rate    sampled loop at {r.control_rate:g} Hz: dt lambda_max(Q) / 2 = {r.sampled_index:.3g} "
        + (f"<= {SAMPLED_INDEX_MAX:g}: fine" if r.sampled_ok else
           f"> {SAMPLED_INDEX_MAX:g}: the nullspace gain rings or diverges at this rate; "
           f"use Q = c I with c <= {r.Q_max_for_rate:.4g}"),  # fmt: skip
        f"gains   servo bandwidth omega = {r.omega:.4g} 1/s; the rate with {r.delay} tick(s) of delay allows "
        f"omega <= {r.omega_max_rate:.4g} ({PHASE_MARGIN_DEG:g} deg of phase margin), the effort limits "
        f"omega <= {r.omega_max_effort:.4g} (the first command): "
        + ("fine" if r.omega <= min(r.omega_max_rate, r.omega_max_effort) else "WARNING: above the bound"),
    ]
    if r.observer_gain is not None:
        lines.append(f"        observer K_O dt = {r.observer_index:.3g}: "
                     + (f"<= {OBSERVER_INDEX_MAX:g}: fine" if r.observer_index <= OBSERVER_INDEX_MAX else
                        f"> {OBSERVER_INDEX_MAX:g}: the residual rings (> 2: diverges); lower "
                        "controller.observer_gain"))  # fmt: skip
    if applies and r.Q_threshold > r.Q_max_for_rate:
        lines.append(f"        (81) asks c > {r.Q_threshold:.4g} but the rate allows c <= {r.Q_max_for_rate:.4g}: "
                     "they cannot both hold; a sampled loop needs the rate's bound (see docs/design.md)")  # fmt: skip
    return "\n".join(lines)
