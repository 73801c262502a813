"""The wrapper that adds a compensation to any controller of the family, and the mechanisms' protocol."""

from __future__ import annotations

from typing import Protocol

import numpy as np
import pinocchio as pin

from ...dynamics.model import RobotModel
from ...errors import GIDError
from ..control_step import ControlStep
from .friction import ModelFriction

_empty = np.empty
_new = tuple.__new__


class ModelTerms:
    """M(q), C(q, u), G(q) and C u + G of the controller's model at one tick, each computed once, when first asked
    for."""

    def __init__(self, robot: RobotModel, q: np.ndarray, u: np.ndarray):
        self.robot, self.q, self.u = robot, q, u
        self._M = self._C = self._G = self._nle = None

    @property
    def M(self) -> np.ndarray:
        """The inertia matrix of (1), CRBA [kg m^2]."""
        if self._M is None:
            self._M = self.robot.mass_matrix(self.q)
        return self._M

    @property
    def C(self) -> np.ndarray:
        """The Coriolis matrix C(q, u) with C u the Coriolis and centrifugal forces of (1) and M_dot = C + C^T
        (Pinocchio's ``computeCoriolisMatrix``)."""
        if self._C is None:
            r = self.robot
            self._C = np.array(pin.computeCoriolisMatrix(r.model, r.data, self.q, self.u))
        return self._C

    @property
    def nle(self) -> np.ndarray:
        """The nonlinear effects n = C(q, u) u + G(q) of (1): RNEA at zero acceleration (``nonLinearEffects``)."""
        if self._nle is None:
            r = self.robot
            self._nle = np.array(pin.nonLinearEffects(r.model, r.data, self.q, self.u))
        return self._nle

    @property
    def G(self) -> np.ndarray:
        """Gravity G(q) of (1) [N m]."""
        if self._G is None:
            self._G = self.robot.gravity(self.q)
        return self._G


class Mechanism(Protocol):
    """One estimator of what the model misses, run once per tick by :class:`Compensated`.

    ``correction`` returns the torque [N m or N] it adds to the controller's F at this tick; ``sent``
    is told the rigid-body torque that was then commanded (the total minus the model friction, and
    minus the corrections of mechanisms whose ``model`` attribute is true: a learnt friction), which
    an estimator of the plant's input needs; ``current`` is its correction as last computed.
    """

    name: str

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None: ...

    def correction(self, t: float, terms: ModelTerms, step: ControlStep, dt: float) -> np.ndarray: ...

    def sent(self, tau: np.ndarray) -> None: ...

    def current(self) -> np.ndarray: ...

    def elapse(self, h: float) -> None:
        """The last tick lasted h [s] more than its dt (a robot's late tick, the command held)."""


class Compensated:
    """A controller of the family, with the URDF's friction and the mechanisms' corrections added to its F.

    F = F_controller(t, q, u) + f(u, q_r_dot) + sum of the mechanisms' corrections, with f the
    :class:`ModelFriction` (or none).  ``reset``, ``step``, ``__call__``, ``last`` and
    ``reference_velocity`` are the wrapped controller's, so the sampled loop, the plots and the
    robustness matrix use it as they use the controller.  A compensation is a discrete-time
    estimator, run once per tick: it belongs to the sampled mode (``__call__`` evaluates the law
    with the mechanisms' current corrections, without advancing them).
    """

    def __init__(self, controller, mechanisms=(), friction: ModelFriction | None = None, implementation: str = "fast"):
        self.inner = controller
        self.robot, self.reference = controller.robot, controller.reference
        self.mechanisms = tuple(mechanisms)
        self.friction = friction
        self.watchdog = getattr(controller, "watchdog", None)
        self._effort = self.robot.effort_limits()
        self._bound = self.watchdog.bound(self._effort) if self.watchdog is not None else None
        self._inf = np.full(self.robot.nv, np.inf)
        self._last: ControlStep | None = None
        self._parts: tuple | None = None
        #: the friction, the observer and the learnt Coulomb friction in one C++ call (gid_pin._native.Observer),
        #: where that is all there is and the compiled core is in use; ``implementation="python"`` keeps the
        #: mechanisms' own code
        self._core = self._native_core() if implementation == "fast" else None

    def _native_core(self):
        from .. import native
        from .coulomb import ReversalCoulomb
        from .observer import MomentumObserver

        ms = self.mechanisms
        if not (native.available() and ms and type(ms[0]) is MomentumObserver):
            return None
        learnt = ms[1] if len(ms) == 2 and type(ms[1]) is ReversalCoulomb and ms[1].observer is ms[0] else None
        if len(ms) != 1 + (learnt is not None):
            return None
        if not hasattr(native.module().Observer, "set_coulomb_on_reference"):  # a core built before these were compiled
            return None
        obs, n = ms[0], self.robot.nv
        f = self.friction
        viscous, coulomb = (f.viscous, f.coulomb) if f is not None else (np.zeros(n), np.zeros(n))
        # the tanh's velocity: the declared friction's, else the learnt one's (the same key)
        cv = f.coulomb_velocity if f is not None else (learnt.coulomb_velocity if learnt is not None else 1.0)
        core = native.module().Observer(native.model_text(self.robot), obs.gain, obs.filter or 0.0,
                                        np.asarray(viscous, dtype=float), np.asarray(coulomb, dtype=float), cv)
        if f is not None and f.on == "reference":
            core.set_coulomb_on_reference(True)
        if learnt is not None:
            if f is not None and f.coulomb_velocity != learnt.coulomb_velocity:
                return None
            core.learn_coulomb(learnt._limit, learnt.window, learnt.gap_velocity, learnt.z)
        core.set_bound(self._bound if self._bound is not None else self._inf)
        return core

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_core"] = None if self._core is None else True  # a C++ object: rebuilt where it is unpickled
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._core = self._native_core() if state["_core"] else None

    @property
    def last(self) -> ControlStep | None:
        """What the last :meth:`step` computed, with F the compensated force."""
        if self._last is None and self._parts is not None:
            step, total = self._parts
            self._last = _new(type(step), (step[0], total, *step[2:]))  # step._replace(F=total), for less
        return self._last

    @last.setter
    def last(self, value) -> None:
        self._last, self._parts = value, None

    @property
    def name(self) -> str:
        parts = [m.name for m in self.mechanisms] + (["friction"] if self.friction is not None else [])
        return f"{getattr(self.inner, 'name', 'GID')} + {' + '.join(parts) or 'nothing'}"

    @property
    def reference_velocity(self) -> np.ndarray:
        return self.inner.reference_velocity

    def initial_reference_velocity(self, t0: float = 0.0) -> np.ndarray:
        return self.inner.initial_reference_velocity(t0)

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        self.inner.reset(t0, q0, u0)  # checks t0, q0, u0
        q0, u0 = np.asarray(q0, dtype=float), np.asarray(u0, dtype=float)
        for m in self.mechanisms:
            m.reset(t0, q0, u0)
        if self._core is not None:
            self._core.reset(q0, u0)
        self.last = None

    def step(self, t: float, q: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One tick: the controller's F (its checks and watchdog first), plus friction and the corrections."""
        inner = self.inner
        F = inner.step(t, q, u, dt)
        if type(q) is not np.ndarray or q.dtype != np.float64:
            q = np.asarray(q, dtype=float)
        if type(u) is not np.ndarray or u.dtype != np.float64:
            u = np.asarray(u, dtype=float)
        step = inner.last
        core = self._core
        if core is not None:  # the friction, the observer, the learnt friction and the force bound in C++
            total = _empty(F.shape[0])
            code = core.step(t, q, u, step.qd_r, dt, F, total)
            if code == 1:
                raise GIDError(f"the compensation gave non-finite forces at t = {t:.6g} s; the loop has diverged")
            if code == 2:
                self.watchdog.check(t, total, step.e_q, self._effort, lambda: self.robot.joint_names, self._bound)
            self._last, self._parts = None, (step, total)  # the step with F = total, built when asked (``last``)
            return total
        terms = ModelTerms(self.robot, q, u)
        f = self.friction(u, step.qd_r) if self.friction is not None else None
        total = F if f is None else F + f
        modelled = f  # the friction the model adds (declared, or learnt): not a rigid-body torque
        for m in self.mechanisms:
            c = m.correction(t, terms, step, dt)
            total = total + c
            if getattr(m, "model", False):
                modelled = c if modelled is None else modelled + c
        if not np.isfinite(total).all():
            raise GIDError(f"the compensation gave non-finite forces at t = {t:.6g} s; the loop has diverged")
        if self._bound is not None and not (np.abs(total) <= self._bound).all():
            self.watchdog.check(t, total, step.e_q, self._effort, lambda: self.robot.joint_names, self._bound)
        rigid = total if modelled is None else total - modelled
        for m in self.mechanisms:
            m.sent(rigid)
        self.last = step._replace(F=total)
        return total

    def elapse(self, h: float) -> None:
        """A late tick: the wrapped controller and every mechanism integrate over h [s] more, the command held
        (:meth:`gid_pin.control.controller.GIDController.elapse`)."""
        self.inner.elapse(h)
        if h <= 0.0:
            return
        if self._core is not None:
            self._core.elapse(float(h))
        else:
            for m in self.mechanisms:
                m.elapse(h)

    @property
    def residual(self) -> np.ndarray | None:
        """The momentum observer's residual at the last tick, its estimate of the torque the model does not explain
        (a contact's included) [N m or N], through its output filter where it has one (``observer_filter``: the
        sensors' noise, amplified by K_O M, cut); None without an observer."""
        if self._core is not None:
            return self._core.r_f
        for m in self.mechanisms:
            if type(m).__name__ == "MomentumObserver":
                return m.r_f
        return None

    def report(self) -> dict:
        """What the mechanisms estimated, for the run's summary (``{}`` where none reports anything)."""
        out = {m.name: m.report() for m in self.mechanisms if hasattr(m, "report")}
        if self._core is not None and "coulomb" in out:  # what the compiled core learnt
            out["coulomb"]["coulomb"] = self._core.coulomb.tolist()
        return out

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, u_r_state) -> ControlStep:
        s = self.inner(t, q, u, u_r_state)
        F = s.F if self.friction is None else s.F + self.friction(np.asarray(u, dtype=float), s.qd_r)
        if self._core is not None:
            return s._replace(F=F - self._core.r_f + self._core.feedforward)
        for m in self.mechanisms:
            F = F + m.current()
        return s._replace(F=F)


__all__ = ["Compensated", "Mechanism", "ModelTerms"]
