"""The sampled-data closed loop: what a robot runs, one loop for every controller of the family.

Once per control period dt_c = 1 / control_rate, the controller's ``step()`` sees the measured state
(plus sensor noise) and returns F; F is delayed by ``delay`` ticks, saturated
(:mod:`gid_pin.sim.imperfections`), and held by the plant (zero-order hold) while it integrates with its
own smaller step.  The controller is any of the family, joint or task space, compensated or not: what
the rows hold (the reference and e_q, or the frame's x and x_r) comes from its step record
(:class:`gid_pin.sim.result.Log`), not from a second loop.  A run stops, and says when and why, when
the controller refuses (``GIDError``, e.g. its watchdog) or the plant's state runs away.  Where the
controller and the plant are both compiled (:func:`gid_pin.sim.compiled.sampled_supported`), the same
loop runs in C++.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import GIDError
from . import compiled
from .imperfections import Imperfections, LoopOptions
from .options import SimulationOptions
from .result import REFUSALS, Log, LoopStats, SimulationResult, state_problem


def frame_of(controller) -> str | None:
    """The task frame of a task controller (inside a compensation too), or None for a joint-space one."""
    return getattr(getattr(controller, "inner", controller), "frame", None)


def simulate_sampled(
    controller,
    plant,
    q0: np.ndarray,
    u0: np.ndarray,
    options: SimulationOptions | None = None,
    loop: LoopOptions | None = None,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Run ``controller.step()`` at ``options.control_rate`` against ``plant`` from (q0, u0).

    ``plant`` is a plant of :mod:`gid_pin.sim.plants` with the controller's joints; ``options`` default to
    a 40 s run at 1 kHz logged every 10 ms, ``loop`` to a perfect loop.  The result has a row every
    ``log_interval`` (a whole number of control periods) and the final state's row, and, in ``loop_stats``,
    a :class:`gid_pin.sim.result.LoopStats`.
    """
    options = SimulationOptions(mode="sampled") if options is None else options
    loop = LoopOptions() if loop is None else loop
    robot = controller.robot
    if plant.robot.joint_names != robot.joint_names:
        raise GIDError(f"plant joints {plant.robot.joint_names} differ from the controller's {robot.joint_names}")
    dt = 1.0 / options.control_rate
    n_ticks = max(1, math.ceil(options.duration / dt - 1e-9))
    log_every = max(1, round(options.log_interval / dt))
    channel = Imperfections(robot, loop)  # checks the saturation's size before anything runs
    q0 = robot.check_vector(q0, robot.nq, "q0", finite=True)
    u0 = robot.check_vector(u0, robot.nv, "u0", finite=True)
    if compiled.sampled_supported(controller, plant):  # the same loop in C++
        with threadpool_limits(limits=1, user_api="blas"):
            return compiled.simulate_sampled(controller, plant, q0, u0, options, loop, progress)
    log = Log(robot, frame_of(controller))
    start = time.perf_counter()
    times = np.empty(n_ticks)
    F_prev = None
    status, message, k = "ok", "", 0
    report_every = max(1, n_ticks // 200)
    with threadpool_limits(limits=1, user_api="blas"):
        plant.reset(q0, u0)
        controller.reset(0.0, q0, u0)
        has_ur = hasattr(controller, "reference_velocity")  # a task controller has no u_r state
        q, u = q0, u0
        for k in range(n_ticks):
            t = k * dt
            h = min(dt, options.duration - t) if k == n_ticks - 1 else dt
            q_m, u_m = channel.measure(q, u)
            try:
                t0 = time.perf_counter()
                F_cmd = controller.step(t, q_m, u_m, dt)
                times[k] = time.perf_counter() - t0
            except REFUSALS as exc:
                status, message = "diverged", f"the controller refused at t = {t:.6g} s: {exc}"
                break
            F = channel.apply(F_cmd)
            if k % log_every == 0:
                log.add(t, q, u, controller.last, F)
            F_prev = F
            plant.advance(F, h)
            q, u = plant.q, plant.u
            problem = state_problem((q, u, controller.reference_velocity if has_ur else None),
                                    options.divergence_threshold)  # fmt: skip
            if problem:
                status, message = "diverged", f"{problem} at t = {t + h:.6g} s"
                k += 1
                break
            if progress and (k + 1) % report_every == 0:
                progress((k + 1) / n_ticks)
        else:
            k = n_ticks
        t_end = min(k * dt, options.duration)
        # the last row is the final state, or the state at the failure (so a run that fails before its first
        # logged interval reports the error and forces where it failed, not those of t = 0)
        if log.last_time != t_end:
            try:
                log.add(t_end, q, u, controller(t_end, q, u, controller.reference_velocity if has_ur else None),
                        F_prev)  # fmt: skip
            except Exception:  # noqa: BLE001 - a state the law cannot evaluate is not logged again
                pass
    if progress:
        progress(1.0)
    stats = LoopStats.measured(k, times, channel.chatter_sum, channel.peak)
    return log.result(status, message, k, time.perf_counter() - start, stats)


__all__ = ["frame_of", "simulate_sampled"]
