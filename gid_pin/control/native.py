"""The compiled core: the law (111) in C++ against Pinocchio's C++ API (``gid_pin._native``).

The extension (``src/native``, built by ``pip install``) evaluates the same numbers as
:mod:`gid_pin.control.fastlaw` from the same two Pinocchio calls, in one C++ call: the error (5),
``nonLinearEffects`` and ``computeRNEADerivatives``, a Cholesky solve of M, the closed-form gain
(56) and the law (111) with every guard and reading.  It also runs the closed loops around the
law (:func:`gid_pin.sim.continuous` with RK4, :func:`gid_pin.sim.loop.simulate_sampled` with the
Pinocchio plant) without coming back to Python between steps.

The numba kernel stays the fallback: when the extension is missing (``available()`` is False,
``reason()`` says why) or disabled with ``GID_PIN_NATIVE=0`` in the environment (read at import).
The model crosses from Python to C++ as Pinocchio's own serialization (``Model.saveToString``),
so every joint type Pinocchio has is supported, locked joints and perturbed inertias included.
"""

from __future__ import annotations

import os

import numpy as np

from .. import arguments
from ..errors import SingularGainError
from ..reference.trajectories import PaperRPReference, Sinusoid
from .control_step import ControlStep
from .fastlaw import NOT_POSITIVE_DEFINITE, SINGULAR_GAIN

_new = tuple.__new__
_empty = np.empty


class _PerSize(dict):
    """Arrays of one size, made once: the unused arguments of the law alone (``step_at`` with dt = 0)."""

    def __init__(self, make):
        super().__init__()
        self._make = make

    def __missing__(self, n):
        self[n] = a = self._make(n)
        return a


_NO_BOUND = _PerSize(lambda n: np.full(n, np.inf))
_UR = _PerSize(np.empty)

if os.environ.get("GID_PIN_NATIVE", "1").strip() == "0":
    _native = None
    _why = "disabled by GID_PIN_NATIVE=0"
else:
    try:
        import pinocchio as _pin

        from .. import _native  # type: ignore[attr-defined]

        _why = ""
        if _native.PINOCCHIO_VERSION != _pin.__version__:  # built against another libpinocchio: its models differ
            _why = f"gid_pin._native was built against Pinocchio {_native.PINOCCHIO_VERSION}, not {_pin.__version__}"
            _native = None
    except ImportError as exc:  # no compiler at install time, or a build that does not load
        _native = None
        _why = f"gid_pin._native does not import ({exc})"



def available() -> bool:
    """Is the compiled core in use (built, importable, and not disabled)?"""
    return _native is not None


def reason() -> str:
    """Why the compiled core is not in use ('' when it is)."""
    return _why


def module():
    """The extension module ``gid_pin._native`` (RuntimeError when it is not in use)."""
    if _native is None:
        raise RuntimeError(f"the compiled core is not in use: {_why}")
    return _native


def model_text(robot) -> str:
    """The robot's Pinocchio model, serialized (cached on the robot: the model is not changed after loading)."""
    text = getattr(robot, "_native_text", None)
    if text is None:
        text = robot.model.saveToString()
        robot._native_text = text
    return text


def core(ctrl):
    """The C++ law of a :class:`~gid_pin.control.controller.GIDController` (its model, parameters and Q).

    Where the reference is a :class:`Sinusoid` or the paper's :class:`PaperRPReference` (exactly those
    classes: a subclass may change ``__call__``), the core samples it too, with the same arithmetic.
    """
    c = module().Core(model_text(ctrl.robot), bool(ctrl.robot.flat), ctrl._kernel_params,
                      np.asarray(ctrl._Q, dtype=float))  # fmt: skip
    ref = ctrl.reference
    if type(ref) is Sinusoid:
        c.set_reference(1, ref._table, 1.0)
    elif type(ref) is PaperRPReference:
        c.set_reference(2, np.zeros((0, 0)), ref.l)
    return c


#: the law's status for a state argument that is not finite (the C++ core checks q, u, u_r before anything else)
NONFINITE = {3: "q", 4: "u", 5: "u_r"}


def raise_for(status: int, sizes: dict[str, int] | None = None) -> None:
    """The exception the numba path raises for a law status (1: singular gain, 2: M not positive definite,
    3, 4, 5: q, u, u_r not finite, a :class:`ParameterError` naming it; ``sizes`` their sizes)."""
    if status in NONFINITE:
        key = NONFINITE[status]
        raise arguments.not_finite(key, (sizes or {}).get(key, 0))
    if status == 1:
        raise SingularGainError(SINGULAR_GAIN)
    if status == 2:
        raise np.linalg.LinAlgError(NOT_POSITIVE_DEFINITE)


def _sizes(ctrl) -> dict[str, int]:
    model = ctrl.robot.model
    return {"q": model.nq, "u": model.nv, "u_r": model.nv}


def step(ctrl, t: float, q: np.ndarray, u: np.ndarray, u_r_state: np.ndarray) -> ControlStep:
    """Evaluate the law at (t, q, u, u_r) in C++: the same :class:`ControlStep` as :func:`fastlaw.step`."""
    core = ctrl._core
    n = ctrl.robot.nv
    if core.has_reference:  # the reference sampled in C++ too
        out, X = _empty((10, n)), _empty((n, n))
        B, damped, status, phi, phi_dot, _ = core.step_at(t, q, u, u_r_state, 0.0, _NO_BOUND[n], 0.0, out, X, _UR[n])
        if status:
            raise_for(status, _sizes(ctrl))
        tau, F, u_r_dot, A, A_s, e_u, e_q, q_r, qd_r, _ = out
        u_r = qd_r if ctrl._desired else u_r_state
        return _new(ControlStep, (tau, F, u_r, u_r_dot, e_q, e_u, phi, phi_dot, A, A_s, B, X, damped, q_r, qd_r))
    ref = ctrl.reference(t)
    out, X = _empty((7, n)), _empty((n, n))  # fresh each call: the ControlStep owns them (a log may keep them)
    B, damped, status, phi, phi_dot = ctrl._core.law(q, u, u_r_state, ref.q, ref.qd, ref.qdd, out, X)
    if status:
        raise_for(status, _sizes(ctrl))
    tau, F, u_r_dot, A, A_s, e_u, e_q = out
    u_r = ref.qd if ctrl._desired else u_r_state
    return _new(ControlStep, (tau, F, u_r, u_r_dot, e_q, e_u, phi, phi_dot, A, A_s, B, X, damped, ref.q, ref.qd))


def tick(ctrl, t: float, q: np.ndarray, u: np.ndarray, u_r: np.ndarray, dt: float, bound: np.ndarray,
         error_bound: float):  # fmt: skip
    """The law and the checks of one ``step()`` (:func:`fastlaw.tick`) in one C++ call.

    Returns (ControlStep, code, u_r_next): code 0 with u_r_next = u_r + dt u_r_dot; 1 where F or
    u_r_dot is not finite, 2 where |F_i| > bound_i, 3 where |e_q| > error_bound (the caller words it).
    """
    n = ctrl.robot.nv
    core = ctrl._core
    if core.has_reference:
        out, X, u_r_next = _empty((10, n)), _empty((n, n)), _empty(n)
        B, damped, status, phi, phi_dot, code = core.step_at(t, q, u, u_r, dt, bound, error_bound, out, X, u_r_next)
        if status:
            raise_for(status, _sizes(ctrl))
        tau, F, u_r_dot, A, A_s, e_u, e_q, q_r, qd_r, _ = out
        u_r_used = qd_r if ctrl._desired else u_r
        s = _new(ControlStep, (tau, F, u_r_used, u_r_dot, e_q, e_u, phi, phi_dot, A, A_s, B, X, damped, q_r, qd_r))
        return s, code, u_r_next
    ref = ctrl.reference(t)
    out, X, u_r_next = _empty((7, n)), _empty((n, n)), _empty(n)
    B, damped, status, phi, phi_dot, code = ctrl._core.step(q, u, u_r, ref.q, ref.qd, ref.qdd, dt, bound, error_bound,
                                                            out, X, u_r_next)  # fmt: skip
    if status:
        raise_for(status, _sizes(ctrl))
    tau, F, u_r_dot, A, A_s, e_u, e_q = out
    u_r_used = ref.qd if ctrl._desired else u_r
    s = _new(ControlStep, (tau, F, u_r_used, u_r_dot, e_q, e_u, phi, phi_dot, A, A_s, B, X, damped, ref.q, ref.qd))
    return s, code, u_r_next


__all__ = ["available", "core", "model_text", "module", "raise_for", "reason", "step", "tick"]
