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

import numpy as np
from threadpoolctl import threadpool_limits

from ..control.controller import GIDController
from ..dynamics.model import RobotModel
from ..errors import GIDError
from . import compiled
from .options import SimulationOptions
from .result import REFUSALS, Log, SimulationResult, state_problem


def simulate(
    controller: GIDController,
    q0: np.ndarray,
    u0: np.ndarray,
    options: SimulationOptions | None = None,
    plant: RobotModel | None = None,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate the closed loop from q(0) = q0 (configuration, size nq), u(0) = u0 (size nv).

    Args:
        controller: the law (its model is the controller's model).
        plant: the simulated robot; default the controller's model.  Must have the same joints.
        progress: called with the fraction of the duration done.
    """
    options = SimulationOptions() if options is None else options
    robot = controller.robot
    plant = plant or robot
    if plant.joint_names != robot.joint_names:
        raise GIDError(f"plant joints {plant.joint_names} differ from the controller's {robot.joint_names}")
    q0 = robot.check_vector(q0, robot.nq, "q0", finite=True)
    u0 = robot.check_vector(u0, robot.nv, "u0", finite=True)
    with threadpool_limits(limits=1, user_api="blas"):
        if options.integrator == "rk4":
            if compiled.supported(controller):  # the same loop in C++ (gid_pin.sim.compiled)
                return compiled.simulate_rk4(controller, plant, q0, u0, options, progress)
            return _simulate_rk4(controller, plant, q0, u0, options, progress)
        return _simulate_adaptive(controller, plant, q0, u0, options, progress)


def _simulate_rk4(controller, plant, q0, u0, opt: SimulationOptions, progress) -> SimulationResult:
    robot = controller.robot
    start = time.perf_counter()
    log = Log(robot)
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
        except REFUSALS as exc:
            status, message = "diverged", f"the law failed at t = {t:.6g} s: {exc}"
            break
        q_new = robot.integrate(q, h / 6 * (v1 + 2 * v2 + 2 * v3 + v4))
        u_new = u + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        ur_new = ur + h / 6 * (r1 + 2 * r2 + 2 * r3 + r4)
        problem = state_problem((q_new, u_new, ur_new), opt.divergence_threshold)
        if problem:
            status, message = "diverged", f"{problem} at t = {t_next:.6g} s"
            break
        q, u, ur, t = q_new, u_new, ur_new, t_next
        if progress and (k + 1) % report_every == 0:
            progress(t / opt.duration)
    else:
        k = n_steps
    # the last state reached is always logged (the final time on success)
    if log.last_time != t:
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
    except REFUSALS as exc:
        log = Log(robot)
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
    log = Log(robot)
    for t in grid:
        q, u, ur = split(sol.sol(t))
        log.add(float(t), q, u, controller(float(t), q, u, ur))
    if progress:
        progress(1.0)
    return log.result(status, message, len(sol.t) - 1, time.perf_counter() - start)


__all__ = ["simulate"]
