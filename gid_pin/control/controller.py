"""The asymptotic GID controller: the law (111) with the gain (56) and the reference internal dynamics (41).

The readings of the paper that are ambiguous are options of :class:`GIDParameters`;
the defaults are the issue's default readings (see docs/readings.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import arguments
from ..dynamics.model import RobotModel
from ..errors import GIDError, ParameterError
from ..reference.trajectories import Reference
from . import fastlaw, guards, law, native
from .control_step import ControlStep
from .watchdog import DEFAULT_WATCHDOG, Watchdog

#: the options that select a reading of the paper, with their allowed values (first = default)
READINGS: dict[str, tuple[str, ...]] = {
    "reference_velocity": ("integrated", "desired"),
    "reference_inverse": ("ccgi", "dsgi"),
    "scaling": ("p_power", "squared", "none"),
    "nullspace_gain": ("projected", "literal"),
    "sylvester": ("closed_form", "kronecker"),
}


@dataclass(frozen=True)
class GIDParameters:
    """Controller parameters.

    Attributes:
        a1: servo-constraint coefficient a1 of (10) [1/s], > 0.
        a2: servo-constraint coefficient a2 of (10) [1/s^2], > 0.
        Q: nullprojected Lyapunov matrix of (68), symmetric positive definite (n x n).
        gamma: the scalar of (71)/(83); not used by the law itself, only by the design checks.
        p: the vector p-norm of the DSGI (22).
        beta: damping threshold of (109) on |A| [rad or m]; 0 switches the damped form off.
        delta: perturbation of (24); h(delta) = 1 - delta must not be 1 (or 2).
        reference_velocity: ``integrated`` (u_r integrated from (41), u_r(t0) = q_r_dot(t0))
            or ``desired`` (u_r = q_r_dot(t)).
        reference_inverse: generalized inverse in (41): ``ccgi`` (A^+, as printed) or ``dsgi``.
        scaling: DSGI denominator: ``p_power`` |e_u|_p^p (22), ``squared`` |e_u|_p^2 (96),
            ``none`` (exact CCGI, no scaling).
        nullspace_gain: ``projected`` tau_s = A_s^+ B + P X u, or ``literal`` tau_s = A_s^+ B + X u.
        sylvester: solve of (56): ``closed_form`` or ``kronecker`` (70) as printed.
        guard: what keeps the law bounded at e_q = 0 (:mod:`gid_pin.control.guards`): ``feedforward``
            (default, chosen by the robustness matrix), ``handoff``, ``floor``, ``error_damping``, or
            ``none`` (the law as printed, singular at e_q = 0).
        rho_0: the floor of ``floor``, ``feedforward`` and ``handoff`` [rad^2, the units of |A|^2], > 0.
        kappa: the error-proportional floor kappa |A| of ``error_damping`` [rad or m], > 0.
        epsilon: the |e_q| below which ``handoff`` is the linear error feedback [rad or m], > 0.
    """

    Q: np.ndarray
    a1: float = 7.0
    a2: float = 4.0
    gamma: float = 100.0
    p: float = 4.0
    beta: float = 0.6
    delta: float = 0.1
    reference_velocity: str = "integrated"
    reference_inverse: str = "ccgi"
    scaling: str = "p_power"
    nullspace_gain: str = "projected"
    sylvester: str = "closed_form"
    guard: str = "feedforward"
    rho_0: float = 1e-6
    kappa: float = 1e-3
    epsilon: float = 1e-3
    h: float = field(init=False)

    def __post_init__(self) -> None:
        for key, allowed in READINGS.items():
            arguments.choice(key, getattr(self, key), allowed)
        arguments.choice("guard", self.guard, guards.GUARDS)
        for name in ("a1", "a2", "gamma", "rho_0", "kappa", "epsilon"):
            object.__setattr__(self, name, arguments.number(name, getattr(self, name), positive=True))
        object.__setattr__(self, "p", arguments.number("p", self.p, at_least=1.0))
        object.__setattr__(self, "beta", arguments.number("beta", self.beta, nonneg=True))
        delta = arguments.number("delta", self.delta)
        if abs(delta) < 1e-12 or abs(delta + 1.0) < 1e-12:  # h(delta) = 1 - delta in {1, 2}: (69) is singular
            raise ParameterError.invalid("delta", "delta != 0 and != -1 (h(delta) = 1 - delta not 1 or 2)", delta)
        object.__setattr__(self, "delta", delta)
        object.__setattr__(self, "Q", arguments.spd_matrix("Q", self.Q))
        object.__setattr__(self, "h", law.h_of_delta(self.delta))


#: how the law is evaluated: ``fast`` (the compiled core of :mod:`gid_pin.control.native` where it is in use, else
#: numba), ``numba`` (the kernel of :mod:`gid_pin.control.fastlaw`, always), or ``reference`` (one function per paper
#: object)
IMPLEMENTATIONS = ("fast", "numba", "reference")


def null_control_gain(
    prm: GIDParameters, A: np.ndarray, A_dot: np.ndarray, Minv_Cm: np.ndarray, P: np.ndarray | None = None
) -> tuple[np.ndarray, bool]:
    """Nullprojected gain X = P K of (56), in the damped form (109) where |A| < beta; and whether it was damped.

    A is the controls coefficient (11), A_dot its rate, Minv_Cm the M^-1 C_m of (68)'s load (zero for a
    feedforward guard's error dynamics); P, the CCNP (16) of A, may be passed when the caller has it already.
    """
    damped = law.in_damped_region(A, prm.beta)
    if damped:
        P_L = law.damped_nullprojector(A, prm.beta)
        P_dot = law.damped_nullprojector_rate(A, A_dot, prm.beta)
        c = prm.h * float(A @ A) / prm.beta**2
    else:
        P_L = law.nullprojector(A) if P is None else P
        P_dot = law.nullprojector_rate(A, A_dot)
        c = prm.h
    R = law.lyapunov_load(P_L, P_dot, prm.Q, Minv_Cm)
    if prm.sylvester == "kronecker":
        Pt = law.damped_perturbed_nullprojector(A, prm.h, prm.beta)
        return law.nullprojected_gain_kronecker(Pt, R), damped
    return law.nullprojected_gain(A, c, R), damped


class GIDController:
    """tau_s(q, u, t) of (111) on a :class:`RobotModel`, tracking a :class:`Reference`.

    ``implementation="fast"`` (default) evaluates the law with two Pinocchio calls and one
    Cholesky solve: in C++ (:mod:`gid_pin.control.native`), or with the numba kernel of
    :mod:`gid_pin.control.fastlaw` where the compiled core is missing or ``GID_PIN_NATIVE=0``
    (``"numba"`` asks for the numba kernel always); ``"reference"`` composes the functions of
    :mod:`gid_pin.control.law` one paper object at a time.  They agree to about 1e-12 (a test checks
    1e-10 on every benchmark model); the Kronecker reading of (56) always uses the reference.
    """

    def __init__(self, robot: RobotModel, reference: Reference, params: GIDParameters, implementation: str = "fast",
                 watchdog: Watchdog | None = DEFAULT_WATCHDOG):  # fmt: skip
        n = robot.nv
        if reference.n != n:
            raise ParameterError(f"reference has {reference.n} joints, the model {n}")
        if params.Q.shape != (n, n):
            raise ParameterError(f"Q: expected a {n}x{n} matrix, got shape {params.Q.shape}")
        if implementation not in IMPLEMENTATIONS:
            allowed = ", ".join(IMPLEMENTATIONS)
            raise ParameterError(f"implementation: expected one of {allowed}, got {implementation!r}")
        self.robot, self.reference, self.params = robot, reference, params
        self.implementation = implementation
        self._fast = implementation in ("fast", "numba") and params.sylvester == "closed_form"
        w = guards.servo_bandwidth(params.a1, params.a2)
        self._handoff_gains = (w * w, 2.0 * w)  #: (K_p, K_d) of the handoff guard
        self._zeros = np.zeros(n)
        self._rhs = np.empty((n, n + 2), order="F")  # [C+G at u, C+G at u_r, C_m] for one Cholesky solve
        self._Q = params.Q
        self._desired = params.reference_velocity == "desired"
        self._kernel_params = fastlaw.kernel_parameters(params)
        self._u_r: np.ndarray | None = None
        self.last: ControlStep | None = None  #: what the last :meth:`step` computed
        self.watchdog = watchdog  #: checks the forces of :meth:`step` (None: no check)
        self._effort = robot.effort_limits()
        self._inf = np.full(n, np.inf)  #: the force bound without a watchdog
        #: the compiled core (:mod:`gid_pin.control.native`) on the fast path, when it is in use
        self._core = self._native_core()

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_core"] = None  # a C++ object: rebuilt where the controller is unpickled
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._core = self._native_core()

    def _native_core(self):
        """The C++ law where ``implementation`` is ``fast`` and the compiled core is in use, else None."""
        if self.implementation == "fast" and self._fast and native.available():
            return native.core(self)
        return None

    # ------------------------------------------------ stateful use, in someone else's loop
    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        """Start a run at time t0 [s] from configuration q0 (size nq) and velocity u0 (size nv).

        The reference velocity state starts at u_r(t0) = q_r_dot(t0), as in :func:`gid_pin.sim.continuous`.
        """
        arguments.number("t0", t0, unit="[s]")
        self.robot.check_vector(q0, self.robot.nq, "q0", finite=True)
        self.robot.check_vector(u0, self.robot.nv, "u0", finite=True)
        self._u_r = self.initial_reference_velocity(t0)
        self.last = None

    @property
    def reference_velocity(self) -> np.ndarray:
        """The controller's own u_r state (after :meth:`reset`)."""
        if self._u_r is None:
            raise ParameterError("call reset(t0, q0, u0) before using the controller's state")
        return self._u_r.copy()

    def step(self, t: float, q: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One control tick: the forces F (4) [N or N m] at (t, q, u); then u_r advances to t + dt.

        u_r follows the reference internal dynamics (41) by one explicit Euler step of dt [s]
        (the tick period), so a loop at 1 kHz integrates u_r with dt = 1e-3.  What the law
        computed is kept in :attr:`last`.

        Raises:
            GIDError: the law gave non-finite forces (the loop diverged); nothing is updated.
            WatchdogError: F exceeds the watchdog's multiple of the effort limits, or |e_q| its bound.
        """
        if self._u_r is None:
            raise ParameterError("call reset(t0, q0, u0) before step()")
        arguments.tick(t, dt)
        robot = self.robot
        if not (type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (robot.model.nq,)):
            q = robot.check_vector(q, robot.nq, "q")
        if not (type(u) is np.ndarray and u.dtype == np.float64 and u.shape == (robot.model.nv,)):
            u = robot.check_vector(u, robot.nv, "u")
        wd = self.watchdog
        bound, error_bound = (wd.bound(self._effort), wd.error_bound) if wd is not None else (self._inf, math.inf)
        if self._core is not None:  # the law and the checks in one C++ call
            out, code, u_r_next = native.tick(self, t, q, u, self._u_r, dt, bound, error_bound)
        else:
            out = self(t, q, u, self._u_r)
            u_r_next = np.empty(robot.model.nv)
            code = fastlaw.tick(out.F, out.u_r_dot, out.e_q, bound, error_bound, self._u_r, dt, u_r_next)
        if code == 1:
            raise GIDError(
                f"the law gave non-finite forces at t = {t:.6g} s (|e_q| = {np.linalg.norm(out.e_q):.3g}); "
                "the loop has diverged"
            )
        if code:  # the watchdog's own check raises, with its message
            wd.check(t, out.F, out.e_q, self._effort, robot.joint_names, bound)
            u_r_next = self._u_r + dt * out.u_r_dot  # (only if it found the values within bounds after all)
        self._u_r = u_r_next
        self.last = out
        return out.F

    def elapse(self, h: float) -> None:
        """A late tick: the last :meth:`step` was told dt, but the robot's next state came h [s] later still (lost
        periods, the command held).  u_r goes on along the same explicit Euler step of (41), u_r += h u_r_dot, so
        that over the run it integrates the time that really passed."""
        h = arguments.number("h", h, unit="[s]")
        if h > 0.0 and self.last is not None and self._u_r is not None:
            self._u_r = self._u_r + h * self.last.u_r_dot

    def initial_reference_velocity(self, t0: float = 0.0) -> np.ndarray:
        """u_r(t0) = q_r_dot(t0)."""
        return self.reference(t0).qd.copy()

    def gain(
        self, A: np.ndarray, A_dot: np.ndarray, Minv_Cm: np.ndarray, P: np.ndarray | None = None
    ) -> tuple[np.ndarray, bool]:
        """Nullprojected gain X = P K of (56) at this controller's parameters: :func:`null_control_gain`."""
        return null_control_gain(self.params, A, A_dot, Minv_Cm, P)

    def _guarded_tau(self, A_s, B, P, X, u, e_q, e_qd, w, projected) -> np.ndarray:
        """tau of (111), or with a feedforward guard w + tau' with tau' the law on the error dynamics."""
        prm = self.params
        if prm.guard not in guards.FEEDFORWARD:
            return law.control_law(A_s, B, P, X, u, projected)
        tau_e = law.control_law(A_s, B, P, X, e_qd, projected)  # y = K e_qd on the error dynamics
        if prm.guard == "handoff":
            tau_e = guards.handoff(tau_e, e_q, e_qd, prm.epsilon, *self._handoff_gains)
        return w + tau_e

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, u_r_state: np.ndarray) -> ControlStep:
        """Evaluate the law at time t [s], configuration q, velocity u and reference velocity state u_r."""
        if self._core is not None:
            return native.step(self, t, q, u, u_r_state)
        if self._fast:
            return fastlaw.step(self, t, q, u, u_r_state)
        return self.reference_step(t, q, u, u_r_state)

    def reference_step(self, t: float, q: np.ndarray, u: np.ndarray, u_r_state: np.ndarray) -> ControlStep:
        """The law composed of the functions of :mod:`gid_pin.control.law`, one paper object at a time."""
        robot, prm = self.robot, self.params
        arguments.finite_state(q=q, u=u, u_r=u_r_state)
        ref = self.reference(t)
        e_q = robot.difference(robot.configuration(ref.q), q)
        e_qd = u - ref.qd
        u_r = ref.qd if prm.reference_velocity == "desired" else u_r_state
        e_u = u - u_r

        M = robot.mass_matrix(q)
        G = robot.gravity(q)
        C_u = robot.coriolis(q, u, G)
        C_r = robot.coriolis(q, u_r, G)
        Cm = robot.coriolis_jacobian(q, u_r)
        Minv = robot.mass_matrix_inverse(q)
        drift_u, drift_r, Minv_Cm = Minv @ (C_u + G), Minv @ (C_r + G), Minv @ Cm

        A = law.controls_coefficient(e_q)
        guard = prm.guard
        ff = guard in guards.FEEDFORWARD
        rho = guards.regularisation(guard, A, prm.rho_0, prm.kappa)
        w = drift_u + ref.qdd  # the acceleration that keeps the arm on the reference
        B = guards.error_controls_load(e_q, e_qd, prm.a1, prm.a2) if ff else law.controls_load(
            e_q, e_qd, drift_u, ref.qdd, prm.a1, prm.a2)  # fmt: skip
        A_s = law.dsgi(A, e_u, prm.p, prm.scaling, rho)
        P = law.nullprojector(A)
        # on the error dynamics e_q'' = tau' (guards feedforward, handoff) the drift and its C_m are gone
        X, damped = self.gain(A, 2.0 * e_qd, np.zeros_like(Minv_Cm) if ff else Minv_Cm, P)
        projected = prm.nullspace_gain == "projected"
        # the auxiliary part's projector: P (16), or P_rho under floor / error_damping (continuous at A = 0)
        P_aux = guards.regularised_nullprojector(A, rho) if guard in ("floor", "error_damping") else P
        tau = self._guarded_tau(A_s, B, P_aux, X, u, e_q, e_qd, w, projected)

        if prm.reference_velocity == "desired":
            u_r_dot = ref.qdd
        else:  # (41): the reference internal dynamics, the same law at u_r with y_r = K u_r (40)
            # the reference inverse: A^+ as printed, or the guard's A^T / (|A|^2 + rho) when guarded
            if prm.reference_inverse == "ccgi":
                A_inv = law.ccgi(A) if guard == "none" else law.dsgi(A, e_u, prm.p, "none", rho)
            else:
                A_inv = A_s
            e_r = u_r - ref.qd
            if ff:
                B_r = guards.error_controls_load(e_q, e_r, prm.a1, prm.a2)
                drift_r_ff = drift_r + ref.qdd
                u_r_dot = -drift_r + self._guarded_tau(A_inv, B_r, P_aux, X, u_r, e_q, e_r, drift_r_ff, projected)
            else:
                B_r = law.controls_load(e_q, e_r, drift_r, ref.qdd, prm.a1, prm.a2)
                u_r_dot = -drift_r + law.control_law(A_inv, B_r, P_aux, X, u_r, projected)

        return ControlStep(
            tau=tau,
            F=law.forces(M, tau),
            u_r=u_r,
            u_r_dot=u_r_dot,
            e_q=e_q,
            e_u=e_u,
            phi=law.deviation(e_q),
            phi_dot=law.deviation_rate(e_q, e_qd),
            A=A,
            A_s=A_s,
            B=B,
            X=X,
            damped=damped,
            q_r=ref.q,
            qd_r=ref.qd,
        )
