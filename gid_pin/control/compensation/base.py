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
    is told the rigid-body torque that was then commanded (the total minus the model friction), which
    an estimator of the plant's input needs; ``estimate`` is what it reports (its state) for the log.
    """

    name: str

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None: ...

    def correction(self, t: float, terms: ModelTerms, step: ControlStep, dt: float) -> np.ndarray: ...

    def sent(self, tau: np.ndarray) -> None: ...

    def current(self) -> np.ndarray: ...


class Compensated:
    """A controller of the family, with the URDF's friction and the mechanisms' corrections added to its F.

    F = F_controller(t, q, u) + f(u) + sum of the mechanisms' corrections, with f the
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
        self.last: ControlStep | None = None
        #: the friction and the observer in one C++ call (gid_pin._native.Observer), where that is all there is and
        #: the compiled core is in use; ``implementation="python"`` keeps the mechanisms' own code
        self._core = self._native_core() if implementation == "fast" else None

    def _native_core(self):
        from .. import native
        from .observer import MomentumObserver

        if not (native.available() and len(self.mechanisms) == 1 and type(self.mechanisms[0]) is MomentumObserver):
            return None
        if not hasattr(native.module(), "Observer"):  # a core built before the observer was compiled in
            return None
        obs, n = self.mechanisms[0], self.robot.nv
        f = self.friction
        viscous, coulomb = (f.viscous, f.coulomb) if f is not None else (np.zeros(n), np.zeros(n))
        cv = f.coulomb_velocity if f is not None else 1.0
        return native.module().Observer(native.model_text(self.robot), obs.gain, obs.filter or 0.0,
                                        np.asarray(viscous, dtype=float), np.asarray(coulomb, dtype=float), cv)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_core"] = None if self._core is None else True  # a C++ object: rebuilt where it is unpickled
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._core = self._native_core() if state["_core"] else None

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
        F = self.inner.step(t, q, u, dt)
        q, u = np.asarray(q, dtype=float), np.asarray(u, dtype=float)
        step = self.inner.last
        if self._core is not None:  # the friction, the observer and the force bound in C++: the same numbers
            total = _empty(F.shape[0])
            code = self._core.step(q, u, dt, F, self._bound if self._bound is not None else self._inf, total)
            if code == 1:
                raise GIDError(f"the compensation gave non-finite forces at t = {t:.6g} s; the loop has diverged")
            if code == 2:
                self.watchdog.check(t, total, step.e_q, self._effort, lambda: self.robot.joint_names, self._bound)
            self.last = _new(ControlStep, (step[0], total, *step[2:]))  # step._replace(F=total), for less
            return total
        terms = ModelTerms(self.robot, q, u)
        f = self.friction(u) if self.friction is not None else None
        total = F if f is None else F + f
        for m in self.mechanisms:
            total = total + m.correction(t, terms, step, dt)
        if not np.isfinite(total).all():
            raise GIDError(f"the compensation gave non-finite forces at t = {t:.6g} s; the loop has diverged")
        if self._bound is not None and not (np.abs(total) <= self._bound).all():
            self.watchdog.check(t, total, step.e_q, self._effort, lambda: self.robot.joint_names, self._bound)
        rigid = total if f is None else total - f
        for m in self.mechanisms:
            m.sent(rigid)
        self.last = step._replace(F=total)
        return total

    def report(self) -> dict:
        """What the mechanisms estimated, for the run's summary (``{}`` where none reports anything)."""
        return {m.name: m.report() for m in self.mechanisms if hasattr(m, "report")}

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, u_r_state) -> ControlStep:
        s = self.inner(t, q, u, u_r_state)
        F = s.F if self.friction is None else s.F + self.friction(np.asarray(u, dtype=float))
        if self._core is not None:
            return s._replace(F=F - self._core.r_f)
        for m in self.mechanisms:
            F = F + m.current()
        return s._replace(F=F)


__all__ = ["Compensated", "Mechanism", "ModelTerms"]
