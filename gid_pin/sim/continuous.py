"""Closed-loop simulation on the augmented state (q, u, u_r).

q_dot = u (2), u_dot = ABA(q, u, F) of the plant (3)-(4), u_r_dot from (41).  Fixed-step
RK4 (the law evaluated at every stage) by default; an adaptive scipy integrator as an
option.  A run stops on a non-finite or runaway state, says when and why, and keeps
what it computed up to there.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from .. import arguments
from ..control.controller import ControlStep, GIDController
from ..dynamics.model import RobotModel
from ..errors import GIDError, ParameterError
from ..limits import MAX_DURATION, MAX_LOG_ROWS, MAX_STEPS, MIN_DT

INTEGRATORS = ("rk4", "adaptive")
#: simulation.mode: ``continuous`` (the law at every RK4 stage, on the controller's model) or
#: ``sampled`` (step() at control_rate, torque held, against a plant of gid_pin.sim.plants)
MODES = ("continuous", "sampled")


@dataclass(frozen=True)
class SimulationOptions:
    """duration [s], dt [s] (RK4 step), integrator, log_interval [s], divergence_threshold
    (largest |u|, |u_r| component accepted [rad/s or m/s]), rtol/atol/max_step [s] of the adaptive integrator;
    mode (``continuous`` or ``sampled``) and control_rate [Hz] of the sampled loop."""

    duration: float = 40.0
    dt: float = 1e-3
    integrator: str = "rk4"
    log_interval: float = 1e-2
    divergence_threshold: float = 1e6
    rtol: float = 1e-8
    atol: float = 1e-10
    max_step: float = 1e-2
    mode: str = "continuous"
    control_rate: float = 1000.0

    def __post_init__(self) -> None:
        """Every field checked, and the run's size bounded (:mod:`gid_pin.limits`): ParameterError names the field."""
        num = arguments.number
        set_ = object.__setattr__
        set_(self, "duration", num("duration", self.duration, positive=True, at_most=MAX_DURATION, unit="[s]"))
        for name in ("dt", "log_interval", "max_step"):
            set_(self, name, num(name, getattr(self, name), at_least=MIN_DT, unit="[s]"))
        for name in ("divergence_threshold", "rtol", "atol", "control_rate"):
            set_(self, name, num(name, getattr(self, name), positive=True))
        arguments.choice("integrator", self.integrator, INTEGRATORS)
        arguments.choice("mode", self.mode, MODES)
        rows = self.duration / self.log_interval
        if rows > MAX_LOG_ROWS:
            least = self.duration / MAX_LOG_ROWS
            raise ParameterError.invalid("log_interval", f"at most {MAX_LOG_ROWS} logged rows (limits.MAX_LOG_ROWS): "
                                         f"log_interval >= {least:g} s", self.log_interval)  # fmt: skip
        if self.mode == "sampled":
            period = 1.0 / self.control_rate
            if period > self.duration:
                raise ParameterError.invalid("control_rate", f"a rate >= 1/duration ({1 / self.duration:g} Hz)",
                                             self.control_rate)  # fmt: skip
            if self.duration * self.control_rate > MAX_STEPS:
                raise ParameterError.invalid("control_rate", f"at most {MAX_STEPS} ticks (limits.MAX_STEPS) in "
                                             f"duration {self.duration:g} s", self.control_rate)  # fmt: skip
            ratio = self.log_interval / period
            if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
                raise ParameterError.invalid("log_interval", f"a whole multiple of the control period {period:g} s",
                                             self.log_interval)  # fmt: skip
            return
        if self.dt > self.duration:
            raise ParameterError.invalid("dt", f"a step <= duration ({self.duration:g} s)", self.dt)
        steps = self.duration / (self.dt if self.integrator == "rk4" else self.max_step)
        if steps > MAX_STEPS:
            which = "dt" if self.integrator == "rk4" else "max_step"
            raise ParameterError.invalid(which, f"at most {MAX_STEPS} steps (limits.MAX_STEPS): {which} >= "
                                         f"{self.duration / MAX_STEPS:g} s", getattr(self, which))  # fmt: skip
        ratio = self.log_interval / self.dt
        if self.integrator == "rk4" and (ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6):
            raise ParameterError.invalid("log_interval", f"a whole multiple of dt = {self.dt:g} s", self.log_interval)


@dataclass
class SimulationResult:
    """Logged closed-loop trajectory; arrays have one row per log time."""

    status: str  #: "ok" or "diverged"
    message: str
    joint_names: list[str]
    t: np.ndarray
    q: np.ndarray  #: joint coordinates [rad or m]
    u: np.ndarray
    u_r: np.ndarray
    q_r: np.ndarray
    qd_r: np.ndarray
    F: np.ndarray  #: control forces (4) [N or N m]
    e_q: np.ndarray  #: tangent-space error q - q_r (5)
    phi: np.ndarray
    e_u_norm: np.ndarray
    realisation: np.ndarray  #: DSGI realisation factor A A_s^+ (96) [-]
    steps: int
    wall_time_s: float
    loop_stats: object = None  #: a sampled run's :class:`gid_pin.sim.loop.LoopStats` (None when continuous)

    @property
    def final_time(self) -> float:
        return float(self.t[-1])

    @property
    def e_q_norm(self) -> np.ndarray:
        return np.linalg.norm(self.e_q, axis=1)

    def summary(self) -> dict:
        """The run's summary, as written to summary.json (see :func:`gid_pin.sim.results.summary`)."""
        from .results import summary

        return summary(self)

    def error_norm_at(self, t: float) -> float:
        """|e_q| at the logged time nearest to t."""
        return float(self.e_q_norm[int(np.argmin(np.abs(self.t - t)))])


class _Log:
    def __init__(self, robot: RobotModel):
        self.robot = robot
        self.rows: dict[str, list] = {
            k: [] for k in ("t", "q", "u", "u_r", "q_r", "qd_r", "F", "e_q", "phi", "e_u_norm", "realisation")
        }

    def add(self, t: float, q: np.ndarray, u: np.ndarray, step: ControlStep) -> None:
        r = self.rows
        r["t"].append(t)
        r["q"].append(self.robot.coordinates(q))
        r["u"].append(u.copy())
        r["u_r"].append(np.array(step.u_r, dtype=float))
        r["q_r"].append(step.q_r)
        r["qd_r"].append(step.qd_r)
        r["F"].append(step.F)
        r["e_q"].append(step.e_q)
        r["phi"].append(step.phi)
        r["e_u_norm"].append(float(np.linalg.norm(step.e_u)))
        r["realisation"].append(step.realisation)

    def result(self, status: str, message: str, steps: int, wall: float) -> SimulationResult:
        n = self.robot.nv
        arr = {k: (np.array(v, dtype=float) if v else np.zeros((0, n))) for k, v in self.rows.items()}
        for k in ("t", "phi", "e_u_norm", "realisation"):
            arr[k] = arr[k].reshape(-1)
        return SimulationResult(status, message, self.robot.joint_names, steps=steps, wall_time_s=wall, **arr)


def _state_problem(y_parts: tuple[np.ndarray, np.ndarray, np.ndarray], threshold: float) -> str | None:
    q, u, ur = y_parts
    # the common case in three reductions (a NaN fails every comparison and falls through)
    if float(np.abs(u).max()) <= threshold and float(np.abs(ur).max()) <= threshold and math.isfinite(float(q @ q)):
        return None
    for name, v in zip(("q", "u", "u_r"), y_parts, strict=True):
        if not np.all(np.isfinite(v)):
            return f"non-finite {name}"
        if name != "q" and np.max(np.abs(v)) > threshold:
            return f"runaway {name} (|{name}| > {threshold:g})"
    return None


def simulate(
    controller: GIDController,
    q0: np.ndarray,
    u0: np.ndarray,
    options: SimulationOptions = SimulationOptions(),
    plant: RobotModel | None = None,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate the closed loop from q(0) = q0 (configuration, size nq), u(0) = u0 (size nv).

    Args:
        controller: the law (its model is the controller's model).
        plant: the simulated robot; default the controller's model.  Must have the same joints.
        progress: called with the fraction of the duration done.
    """
    robot = controller.robot
    plant = plant or robot
    if plant.joint_names != robot.joint_names:
        raise GIDError(f"plant joints {plant.joint_names} differ from the controller's {robot.joint_names}")
    q0 = robot.check_vector(q0, robot.nq, "q0", finite=True)
    u0 = robot.check_vector(u0, robot.nv, "u0", finite=True)
    with threadpool_limits(limits=1, user_api="blas"):
        if options.integrator == "rk4":
            from . import compiled

            if compiled.supported(controller):  # the same loop in C++ (gid_pin.sim.compiled)
                return compiled.simulate_rk4(controller, plant, q0, u0, options, progress)
            return _simulate_rk4(controller, plant, q0, u0, options, progress)
        return _simulate_adaptive(controller, plant, q0, u0, options, progress)


def _simulate_rk4(controller, plant, q0, u0, opt: SimulationOptions, progress) -> SimulationResult:
    robot = controller.robot
    start = time.perf_counter()
    log = _Log(robot)
    n_steps = max(1, math.ceil(opt.duration / opt.dt - 1e-9))
    log_every = max(1, round(opt.log_interval / opt.dt))
    report_every = max(1, n_steps // 200)
    q, u, ur = q0.copy(), u0.copy(), controller.initial_reference_velocity(0.0)
    t = 0.0

    def f(t, q, u, ur):
        s = controller(t, q, u, ur)
        return s, u, plant.forward_dynamics(q, u, s.F), s.u_r_dot

    status, message, k = "ok", "", 0
    for k in range(n_steps):
        t_next = opt.duration if k == n_steps - 1 else (k + 1) * opt.dt
        h = t_next - t
        try:
            s1, v1, a1, r1 = f(t, q, u, ur)
            if k % log_every == 0:
                log.add(t, q, u, s1)
            _, v2, a2, r2 = f(t + h / 2, robot.integrate(q, h / 2 * v1), u + h / 2 * a1, ur + h / 2 * r1)
            _, v3, a3, r3 = f(t + h / 2, robot.integrate(q, h / 2 * v2), u + h / 2 * a2, ur + h / 2 * r2)
            _, v4, a4, r4 = f(t + h, robot.integrate(q, h * v3), u + h * a3, ur + h * r3)
        except (GIDError, np.linalg.LinAlgError, ValueError, OverflowError, ZeroDivisionError) as exc:
            status, message = "diverged", f"the law failed at t = {t:.6g} s: {exc}"
            break
        q_new = robot.integrate(q, h / 6 * (v1 + 2 * v2 + 2 * v3 + v4))
        u_new = u + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        ur_new = ur + h / 6 * (r1 + 2 * r2 + 2 * r3 + r4)
        problem = _state_problem((q_new, u_new, ur_new), opt.divergence_threshold)
        if problem:
            status, message = "diverged", f"{problem} at t = {t_next:.6g} s"
            break
        q, u, ur, t = q_new, u_new, ur_new, t_next
        if progress and (k + 1) % report_every == 0:
            progress(t / opt.duration)
    else:
        k = n_steps
    # the last state reached is always logged (the final time on success)
    if not log.rows["t"] or log.rows["t"][-1] != t:
        try:
            log.add(t, q, u, controller(t, q, u, ur))
        except Exception:  # noqa: BLE001 - a state the law cannot evaluate is not logged again
            pass
    if progress:
        progress(1.0)
    return log.result(status, message, k, time.perf_counter() - start)


def _simulate_adaptive(controller, plant, q0, u0, opt: SimulationOptions, progress) -> SimulationResult:
    from scipy.integrate import solve_ivp

    robot = controller.robot
    n = robot.nv
    start = time.perf_counter()
    ur0 = controller.initial_reference_velocity(0.0)

    def split(y):
        return robot.integrate(q0, y[:n]), y[n : 2 * n], y[2 * n :]

    def rhs(t, y):
        q, u, ur = split(y)
        s = controller(t, q, u, ur)
        if progress:
            progress(min(t / opt.duration, 1.0))
        return np.concatenate([u, plant.forward_dynamics(q, u, s.F), s.u_r_dot])

    def runaway(t, y):
        if not np.all(np.isfinite(y)):
            return -1.0
        return opt.divergence_threshold - float(np.max(np.abs(y[n:])))

    runaway.terminal = True
    y0 = np.concatenate([np.zeros(n), u0, ur0])
    status, message = "ok", ""
    try:
        sol = solve_ivp(
            rhs,
            (0.0, opt.duration),
            y0,
            method="RK45",
            rtol=opt.rtol,
            atol=opt.atol,
            max_step=opt.max_step,
            dense_output=True,
            events=runaway,
        )
    except (GIDError, np.linalg.LinAlgError, ValueError, OverflowError, ZeroDivisionError) as exc:
        log = _Log(robot)
        log.add(0.0, q0, u0, controller(0.0, q0, u0, ur0))
        return log.result("diverged", f"the law failed: {exc}", 0, time.perf_counter() - start)
    t_end = float(sol.t[-1])
    if sol.status != 0 or t_end < opt.duration - 1e-12:
        status = "diverged"
        why = "runaway or non-finite state" if sol.status == 1 else sol.message
        message = f"{why} at t = {t_end:.6g} s"
    grid = np.arange(0.0, t_end, opt.log_interval)
    if grid.size == 0 or grid[-1] < t_end - 1e-12:
        grid = np.append(grid, t_end)
    log = _Log(robot)
    for t in grid:
        q, u, ur = split(sol.sol(t))
        log.add(float(t), q, u, controller(float(t), q, u, ur))
    if progress:
        progress(1.0)
    return log.result(status, message, len(sol.t) - 1, time.perf_counter() - start)
