"""The GID law in task space: a frame of the URDF tracks x_r(t), secondary objectives in the null-control.

tau = w + A_s^+ B' + P y (guard ``feedforward``, the default) or tau = A_s^+ B + P y (guard ``none``,
the construction as printed), F = M tau (4), with the objects of :mod:`gid_pin.control.task.law`:

    A = 2 e_x^T W J (12),  B, B' (13),  A_s^+ = A^T / (|A|^2 + s + rho) (22),  P = I - A^+ A (16),
    y = -J_# D_x e_x_dot + N_k sum(a_potentials) + N a_damping,   N_k = I - J^+ J,  N = I - J_# J.

y never reaches phi_ddot, whatever the objectives ask: P is the exact projector of (16), A P = 0.  What fades
where |A|^2 does not dominate s + rho_0 (s = |e_x_dot|_p^p, the floor rho_0 keeping the law bounded at e_x = 0) is
the particular part: A tau' - B' = (A A_s^+ - 1) B'.  N and N_k hold to the Jacobian damping lambda (J N = 0 for
lambda = 0); see docs/task_space.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ... import arguments
from ...dynamics.frames import check_moves_in_3d, frame_id, frame_pose_state, frame_state
from ...dynamics.model import RobotModel
from ...errors import GIDError, ParameterError
from ...reference.task import OrientationHold, TaskReference
from .. import law as joint_law
from ..guards import servo_bandwidth
from ..watchdog import DEFAULT_WATCHDOG, Watchdog
from . import law
from .objectives import Damping, JointLimits, ObjectiveContext, Posture

TASK_GUARDS = ("feedforward", "none")


@dataclass(frozen=True)
class TaskParameters:
    """The task-space law's parameters.

    Attributes:
        a1, a2: the servo-constraint (10) on phi [1/s, 1/s^2].
        W: the task's weight, 3 x 3 symmetric positive definite (phi = e_x^T W e_x) [1]; a pose task's is 6 x 6
            (position, then orientation [m^2/rad^2]), or 3 x 3 for its position with I for the orientation.
        p: the p-norm of the DSGI's scaling (22), on e_x_dot.
        scaling: ``p_power`` (default: |e_x_dot|_p^p added, as (22)) or ``none`` (A^T / (|A|^2 + rho_0), so that
            (10) is realised to rho_0 / |A|^2).  Chosen by the matrix: after the 20 N push on the Panda (the end of
            the push while the observer still holds it) ``none`` demands |A_s^+ B'| ~ |e_x_dot|^2 / |e_x| with
            |e_x| = 4e-5 m, 2.5e3 N m, and the watchdog stops the run; the dynamic scaling bounds it, and every other
            case tracks as with ``none`` (nominal 4.9e-6 m, masses x1.2 3.6e-5).  Its cost: A A_s^+ stays below
            0.999 while the task moves, so the particular part realises (10) only in part there
            (docs/task_space.md).
        rho_0: the DSGI's floor [m^2, the units of |A|^2 with W = I and J in m/rad], which keeps it bounded at e_x = 0.
            Chosen by the matrix with ``p_power``: 1e-10 (the default before) stops the realisation of (10) at
            |e_x| ~ sqrt(rho_0) / (2 |J|), a few um, and left the Panda's tail at 4.9e-6 m, 3.5 x OSC's; 1e-14
            gives 1.1e-6 (OSC 1.4e-6) and every case of the matrix stays bounded.
        task_damping: D_x [1/s], the damping of the task error's motion across e_x (None: 2 omega).
        guard: ``feedforward`` (w = M^-1 (C + G) + J_# (x_r_ddot - J_dot u) outside (10)) or ``none``.
        jacobian_damping: lambda of (J M^-1 J^T + lambda I)^-1.
    """

    a1: float = 30.0
    a2: float = 200.0
    W: np.ndarray = None  # type: ignore[assignment]
    p: float = 4.0
    scaling: str = "p_power"
    rho_0: float = 1e-14
    task_damping: float | None = None
    guard: str = "feedforward"
    jacobian_damping: float = law.DEFAULT_DAMPING

    def __post_init__(self) -> None:
        for name in ("a1", "a2", "rho_0"):
            object.__setattr__(self, name, arguments.number(name, getattr(self, name), positive=True))
        object.__setattr__(self, "p", arguments.number("p", self.p, at_least=1.0))
        object.__setattr__(self, "jacobian_damping", arguments.number("jacobian_damping", self.jacobian_damping,
                                                                      nonneg=True))  # fmt: skip
        arguments.choice("scaling", self.scaling, ("p_power", "none"))
        arguments.choice("guard", self.guard, TASK_GUARDS)
        W = np.eye(3) if self.W is None else self.W
        object.__setattr__(self, "W", arguments.spd_matrix("W", W))
        if self.W.shape not in ((3, 3), (6, 6)):
            raise ParameterError(f"W: expected a 3x3 matrix (or 6x6 for a pose task), got shape {self.W.shape}")
        D = 2.0 * servo_bandwidth(self.a1, self.a2) if self.task_damping is None else self.task_damping
        object.__setattr__(self, "task_damping", arguments.number("task_damping", D, positive=True, unit="[1/s]"))


class TaskStep(NamedTuple):
    """Everything the task-space law computed at one state."""

    tau: np.ndarray  #: the controls tau [rad/s^2 or m/s^2]
    F: np.ndarray  #: F = M tau (4) [N m or N]
    x: np.ndarray  #: the frame's position [m]
    x_r: np.ndarray  #: the reference [m]
    xd_r: np.ndarray  #: its velocity [m/s]
    e_x: np.ndarray  #: x - x_r [m]
    e_xd: np.ndarray  #: J u - x_r_dot [m/s]
    phi: float  #: (6)
    phi_dot: float  #: (8)
    A: np.ndarray  #: (12)
    A_s: np.ndarray  #: the DSGI (22)
    B: float  #: (13), or B' under the feedforward guard
    y: np.ndarray  #: the null-control before P
    objectives: dict  #: each objective's measure at this state
    qd_r: np.ndarray  #: J_# x_r_dot: the joint velocity the task asks (what a compensation reads as q_r_dot)

    @property
    def e_q(self) -> np.ndarray:
        """The tracking error a wrapper's watchdog checks: here e_x [m]."""
        return self.e_x

    @property
    def realisation(self) -> float:
        """A A_s^+ (96): 1 where (10) is realised exactly."""
        return float(self.A @ self.A_s)


class TaskController:
    """What every task controller shares: the frame and the reference, ``reset``'s checks, and ``step``: the law at
    (t, q, u) (``__call__``, a :class:`TaskStep`), its forces checked (finite, and the watchdog's bounds on F and
    |e_x|), kept in ``last``."""

    #: what the step's error messages call the law
    what = "the task-space law"

    def __init__(self, robot: RobotModel, frame: str, reference: TaskReference,
                 watchdog: Watchdog | None = DEFAULT_WATCHDOG):  # fmt: skip
        if not isinstance(robot, RobotModel):
            raise ParameterError.invalid("robot", "a RobotModel (gid_pin.load_urdf)", type(robot).__name__)
        if not isinstance(frame, str):
            raise ParameterError.invalid("frame", "a link name of the URDF", type(frame).__name__)
        if not isinstance(reference, TaskReference):
            raise ParameterError.invalid("reference", "a task path (gid_pin.Circle, Hold, Waypoints, ...; a joint "
                                         "reference is for GIDController)", type(reference).__name__)  # fmt: skip
        if watchdog is not None and not isinstance(watchdog, Watchdog):
            raise ParameterError.invalid("watchdog", "a Watchdog or None", type(watchdog).__name__)
        self.robot, self.reference, self.frame = robot, reference, frame
        self.fid = frame_id(robot, frame)
        self.watchdog = watchdog
        self._effort = robot.effort_limits()
        self._started = False
        self.last: TaskStep | None = None

    def reset(self, t0: float, q0: np.ndarray, u0: np.ndarray) -> None:
        arguments.number("t0", t0, unit="[s]")
        self.robot.check_vector(q0, self.robot.nq, "q0", finite=True)
        self.robot.check_vector(u0, self.robot.nv, "u0", finite=True)
        check_moves_in_3d(self.robot, self.fid, np.asarray(q0, dtype=float), "frame")
        self._started = True
        self.last = None

    def elapse(self, h: float) -> None:
        """A late tick (:meth:`gid_pin.control.controller.GIDController.elapse`): the task law integrates nothing."""
        arguments.number("h", h, unit="[s]")

    def step(self, t: float, q: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One control tick: the forces F [N m or N] at (t, q, u) (nothing of the law is integrated in time)."""
        if not self._started:
            raise ParameterError("call reset(t0, q0, u0) before step()")
        arguments.tick(t, dt)
        out = self(t, q, u)
        if not np.isfinite(out.F).all():
            raise GIDError(f"{self.what} gave non-finite forces at t = {t:.6g} s; the loop has diverged")
        wd = self.watchdog
        if wd is not None:
            bound = wd.bound(self._effort)
            if not ((np.abs(out.F) <= bound).all() and np.linalg.norm(out.e_x) <= wd.error_bound):
                wd.check(t, out.F, out.e_x, self._effort, self.robot.joint_names, bound)
        self.last = out
        return out.F


class TaskSpaceGIDController(TaskController):
    """GID on a frame's deviation norm phi = e_x^T W e_x, with secondary objectives in the null-control.

    ``reset(t0, q0, u0)`` then ``step(t, q, u, dt)`` once per tick (the forces F), as every controller of
    gid_pin; ``__call__(t, q, u)`` evaluates the law at a state without advancing anything.  The
    potentials' accelerations are summed and projected by N_k = I - J^+ J, the damping's by N = I - J_# J
    (:mod:`gid_pin.control.task.law` says why); a :class:`Damping` of the self-motion is
    always among them (added with d = 2 sqrt(k) of the strongest potential's weight, at least 2, if the
    list has none).
    """

    name = "gid"

    def __init__(self, robot: RobotModel, frame: str, reference: TaskReference, params: TaskParameters | None = None,
                 objectives=(), watchdog: Watchdog | None = DEFAULT_WATCHDOG,
                 implementation: str = "fast"):  # fmt: skip
        super().__init__(robot, frame, reference, watchdog)
        if params is not None and not isinstance(params, TaskParameters):
            raise ParameterError.invalid("params", "TaskParameters or None", type(params).__name__)
        self.params = TaskParameters() if params is None else params
        try:
            objectives = list(objectives)
        except TypeError:
            raise ParameterError.invalid("objectives", "a list of objectives (Posture, JointLimits, ...)",
                                         type(objectives).__name__) from None  # fmt: skip
        for o in objectives:
            if not (hasattr(o, "acceleration") and hasattr(o, "value") and isinstance(getattr(o, "name", None), str)):
                raise ParameterError.invalid("objectives", "objectives with name, value and acceleration (Posture, "
                                             "JointLimits, Manipulability, GravityTorque, Damping)", type(o).__name__)
            if hasattr(o, "check"):
                o.check(robot)  # sizes against the model's joints
        if not any(isinstance(o, Damping) for o in objectives):
            k = max((getattr(o, "weight", 0.0) for o in objectives if hasattr(o, "gradient")), default=1.0)
            objectives.append(Damping(max(2.0, 2.0 * math.sqrt(k))))
        self.objectives = tuple(objectives)
        arguments.choice("implementation", implementation, ("fast", "python"))
        #: a pose task (an :class:`OrientationHold` reference): the 6-D error (x - x_r, log3(R R_r^T))
        self.pose = isinstance(reference, OrientationHold)
        W = self.params.W
        if self.pose and W.shape == (3, 3):
            W = np.block([[W, np.zeros((3, 3))], [np.zeros((3, 3)), np.eye(3)]])
        elif not self.pose and W.shape != (3, 3):
            raise ParameterError(f"W: expected a 3x3 matrix for a position task, got shape {W.shape}")
        self.W = W  #: the weight of phi = e^T W e (6 x 6 for a pose task)
        from . import native_task

        #: the compiled core of the law (:mod:`.native_task`), or None: the Python law (and for a pose task)
        self.core = None
        if implementation == "fast" and not self.pose and native_task.supported(self.objectives):
            self.core = native_task.task_core(robot, self.fid, self.params, self.objectives)
            self._cxx_path = native_task.set_path(self.core, reference)  # the path sampled in C++ where it can be
            self._out = np.empty(7 * robot.nv + 15)
            self._slots = [{Posture: 5, JointLimits: 6, Damping: 7}[type(o)] for o in self.objectives]
            self._names = [o.name for o in self.objectives]
            self._no_sample = np.zeros(0)
            self._inf = np.full(robot.nv, math.inf)

    def context(self, q: np.ndarray, u: np.ndarray, J: np.ndarray, M: np.ndarray) -> ObjectiveContext:
        return ObjectiveContext(self.robot, self.fid, q, self.robot.coordinates(q), u, J, M)

    def __call__(self, t: float, q: np.ndarray, u: np.ndarray, _state=None) -> TaskStep:
        """The law at time t [s], configuration q and velocity u."""
        if self.core is not None:
            return self._compiled(t, q, u)[0]
        robot, prm = self.robot, self.params
        q = robot.check_vector(q, robot.nq, "q", finite=True)
        u = robot.check_vector(u, robot.nv, "u", finite=True)
        M = robot.mass_matrix(q)
        Minv = np.linalg.inv(M)
        drift = Minv @ (robot.coriolis(q, u) + robot.gravity(q))
        ref = self.reference(t)
        if self.pose:  # e = (x - x_r, log3(R R_r^T)), e_dot = J_e u - (x_r_dot, 0), e_ddot = J_e u_dot + d
            ps = frame_pose_state(robot, self.fid, q, u)
            R_e = ps.R @ self.reference.rotation.T
            L = law.orientation_error_jacobian(R_e)
            omega = ps.J[3:] @ u
            x, J_lin = ps.x, ps.J[:3]
            J = np.vstack([J_lin, L @ ps.J[3:]])
            e_x = np.concatenate([x - ref.x, law.orientation_error(ps.R, self.reference.rotation)])
            e_xd = np.concatenate([J_lin @ u - ref.xd, L @ omega])
            jdot_u = np.concatenate([ps.drift[:3], L @ ps.drift[3:] + law.orientation_error_drift(R_e, omega)])
            xdd_r, xd_r = np.concatenate([ref.xdd, np.zeros(3)]), np.concatenate([ref.xd, np.zeros(3)])
        else:
            fs = frame_state(robot, self.fid, q, u)
            x, J_lin = fs.x, fs.J
            e_x, e_xd, J, jdot_u, xdd_r, xd_r = fs.x - ref.x, fs.x_dot - ref.xd, fs.J, fs.drift, ref.xdd, ref.xd
        W = self.W
        A = law.task_controls_coefficient(e_x, W, J)
        J_sharp = law.dynamically_consistent_inverse(J, Minv, prm.jacobian_damping)
        if prm.guard == "feedforward":
            w = law.task_feedforward(drift, J_sharp, jdot_u, xdd_r)
            B = law.task_error_controls_load(e_x, e_xd, W, prm.a1, prm.a2)
            rho = prm.rho_0
        else:
            w = np.zeros(robot.nv)
            B = law.task_controls_load(e_x, e_xd, W, J, drift, jdot_u, xdd_r, prm.a1, prm.a2)
            rho = 0.0
        A_s = joint_law.dsgi(A, e_xd, prm.p, prm.scaling, rho)
        P = joint_law.nullprojector(A)
        ctx = self.context(q, u, J_lin, M)
        a_pot, a_damp = np.zeros(robot.nv), np.zeros(robot.nv)
        values = {}
        for o in self.objectives:
            if isinstance(o, Damping):
                a_damp = a_damp + o.acceleration(ctx)
            else:
                a_pot = a_pot + o.acceleration(ctx)
            values[o.name] = o.value(ctx)
        y = -J_sharp @ (prm.task_damping * e_xd) + law.task_nullprojector(J, J_sharp) @ a_damp
        if self.objectives and a_pot.any():
            y = y + law.kinematic_nullprojector(J, prm.jacobian_damping) @ a_pot
        tau = w + A_s * B + P @ y
        return TaskStep(tau, M @ tau, x, ref.x, ref.xd, e_x, e_xd, law.task_deviation(e_x, W),
                        law.task_deviation_rate(e_x, e_xd, W), A, A_s, B, y, values, J_sharp @ xd_r)  # fmt: skip

    def step(self, t: float, q: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One control tick: the forces F at (t, q, u); on the compiled core, the law and the checks in one call."""
        if self.core is None:
            return super().step(t, q, u, dt)
        if not self._started:
            raise ParameterError("call reset(t0, q0, u0) before step()")
        arguments.tick(t, dt)
        wd = self.watchdog
        bound, error_bound = (wd.bound(self._effort), wd.error_bound) if wd is not None else (self._inf, math.inf)
        out, code = self._compiled(t, q, u, bound, error_bound)
        if code == 1:
            raise GIDError(f"{self.what} gave non-finite forces at t = {t:.6g} s; the loop has diverged")
        if code:  # the watchdog's own check raises, with its message
            wd.check(t, out.F, out.e_x, self._effort, self.robot.joint_names, bound)
        self.last = out
        return out.F

    def _compiled(self, t: float, q: np.ndarray, u: np.ndarray, bound=None, error_bound: float = math.inf):
        """The same law on the compiled core (:mod:`.native_task`): (the TaskStep, the checks' code)."""
        robot = self.robot
        n = robot.nv
        if not (type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (robot.model.nq,)):
            q = robot.check_vector(q, robot.nq, "q")
        if not (type(u) is np.ndarray and u.dtype == np.float64 and u.shape == (n,)):
            u = robot.check_vector(u, n, "u")
        if self._cxx_path:
            sample, ref = self._no_sample, None
        else:
            ref = self.reference(t)
            sample = np.concatenate((ref.x, ref.xd, ref.xdd))
        r = self.core.step(t, q, u, sample, self._inf if bound is None else bound, error_bound, self._out)
        if r[0]:
            if r[0] == 3:
                robot.check_vector(q, robot.nq, "q", finite=True)
                robot.check_vector(u, n, "u", finite=True)
            raise GIDError(f"{self.what}: M(q) is not positive definite at t = {t:.6g} s")
        o = self._out.copy()
        values = {name: r[k] for name, k in zip(self._names, self._slots, strict=True)}
        m = 7 * n
        step = TaskStep(o[:n], o[n : 2 * n], o[m : m + 3], o[m + 9 : m + 12], o[m + 12 :], o[m + 3 : m + 6],
                        o[m + 6 : m + 9], r[3], r[4], o[2 * n : 3 * n], o[3 * n : 4 * n], r[2], o[4 * n : 5 * n],
                        values, o[5 * n : 6 * n])  # fmt: skip
        return step, r[1]


__all__ = ["TASK_GUARDS", "TaskController", "TaskParameters", "TaskSpaceGIDController", "TaskStep"]
