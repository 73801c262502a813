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

A plant that is a robot (``plant.hardware``: the Franka connection of :mod:`gid_pin.sim.plants.franka`) is not
touched where the controller's gains are past what the loop's rate realises
(:func:`gid_pin.control.realisable.unrealisable`: the run is refused, one line naming the key); it lends
the loop its start (the arm is where it is), its clock (libfranka's, 1 ms a tick however long a tick takes in
wall time), and is closed whatever ends the run: the duration, the controller's refusal, one of the robot's
limits, Ctrl-C or SIGTERM, after which the run so far is returned with status ``stopped``.
"""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from ..control.realisable import observer_gain, unrealisable
from ..errors import GIDError
from ..limits import MAX_STEPS
from ..signals import Terminated, signals_blocked
from . import compiled
from .imperfections import Imperfections, LoopOptions
from .options import SimulationOptions
from .plants.spec import PlantDiverged
from .result import REFUSALS, Log, LoopStats, SimulationResult, state_problem


def frame_of(controller) -> str | None:
    """The task frame of a task controller (inside a compensation too), or None for a joint-space one."""
    return getattr(getattr(controller, "inner", controller), "frame", None)


class _NoCollector:
    """Python's cyclic garbage collector kept out of a run: what exists is frozen (a full collection of a CLI's heap,
    matplotlib and numba loaded, took one tick of ~100 ms under load), none runs until the run ends; a run's rows
    hold no cycles, so reference counting frees what the loop drops."""

    def __enter__(self):
        self.was = gc.isenabled()
        gc.collect()
        gc.freeze()
        gc.disable()
        return self

    def __exit__(self, *exc) -> None:
        gc.unfreeze()
        if self.was:
            gc.enable()


def warm_up(controller, q0: np.ndarray, u0: np.ndarray) -> None:
    """Evaluate the law once at (0, q0, u0) without advancing anything: the first call's one-time costs (numba's
    compilation of a kernel or a reference, caches) are paid here, not in a robot's first 1 ms tick."""
    try:
        ur = controller.initial_reference_velocity(0.0) if hasattr(controller, "initial_reference_velocity") else None
        controller(0.0, q0, u0, ur)
    except Exception:  # noqa: BLE001 - the run itself reports what the law refuses
        pass


def simulate_sampled(
    controller,
    plant,
    q0: np.ndarray,
    u0: np.ndarray,
    options: SimulationOptions | None = None,
    loop: LoopOptions | None = None,
    progress: Callable[[float], None] | None = None,
    safety=None,
) -> SimulationResult:
    """Run ``controller.step()`` at ``options.control_rate`` against ``plant`` from (q0, u0).

    ``plant`` is a plant of :mod:`gid_pin.sim.plants` with the controller's joints; ``options`` default to
    a 40 s run at 1 kHz logged every 10 ms, ``loop`` to a perfect loop.  The result has a row every
    ``log_interval`` (a whole number of control periods) and the final state's row, and, in ``loop_stats``,
    a :class:`gid_pin.sim.result.LoopStats`.  ``safety``: a :class:`gid_pin.sim.collision_guard.CollisionGuard` fed
    the compensation's observer residual every tick (the run stops at a collision; its report in ``res.safety``).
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
    own_step = getattr(plant, "timestep", None)  # a model file's own step (plant.mjcf)
    if own_step and options.duration / own_step > MAX_STEPS:
        raise GIDError(f"plant.mjcf: its timestep {own_step:g} s would take {options.duration / own_step:.3g} steps "
                       f"over the run's {options.duration:g} s, past limits.MAX_STEPS {MAX_STEPS:g}")  # fmt: skip
    q0 = robot.check_vector(q0, robot.nq, "q0", finite=True)
    u0 = robot.check_vector(u0, robot.nv, "u0", finite=True)
    if safety is not None and observer_gain(controller) is None:
        raise GIDError("safety.collision: the controller has no momentum observer (controller.compensation: "
                       "observer) whose residual it watches")  # fmt: skip
    if safety is None and compiled.sampled_supported(controller, plant):  # the same loop in C++
        with threadpool_limits(limits=1, user_api="blas"):
            return compiled.simulate_sampled(controller, plant, q0, u0, options, loop, progress)
    log = Log(robot, frame_of(controller))
    hardware = getattr(plant, "hardware", False)  # a robot: the start and the clock are its own
    if hardware:  # gains the sampled loop cannot realise are refused before the arm moves
        beyond = unrealisable(controller, options.control_rate, loop.delay)
        if beyond:
            raise GIDError("refused before the arm moves: " + "; ".join(str(b) for b in beyond))
    start = time.perf_counter()
    times = np.empty(n_ticks)
    F_prev = None
    status, message, k, interrupted = "ok", "", 0, None
    report_every = max(1, n_ticks // 200)
    guard = getattr(plant, "guard", None) if hardware else None  # the stall rule and the error bound of a robot
    elapse = getattr(controller, "elapse", None)
    if safety is not None:
        safety.reset()
    with threadpool_limits(limits=1, user_api="blas"), _NoCollector():
        if hardware:  # compile what compiles at a first call (numba's kernels, a reference) before the robot waits
            warm_up(controller, q0, u0)
            if safety is not None and hasattr(plant, "collision_thresholds"):  # the robot's own reflex beside ours
                plant.collision_thresholds = tuple(safety.threshold)
        plant.reset(q0, u0)
        if hardware:  # the arm is where it is: the run starts from the state it read
            q0, u0 = plant.q, plant.u
        why = "the run ended"
        try:
            controller.reset(0.0, q0, u0)
            has_ur = hasattr(controller, "reference_velocity")  # a task controller has no u_r state
            q, u = q0, u0
            t_last = 0.0
            for k in range(n_ticks):
                t = plant.clock if hardware else k * dt
                if hardware and t >= options.duration - 1e-9:
                    break
                if hardware and k:  # the robot's clock: a late tick lasted longer than the dt its step was told
                    gap = t - t_last
                    if gap > dt * (1.0 + 1e-6) and elapse is not None:
                        elapse(gap - dt)  # every integrator of the controller over the time that really passed
                    stall = guard.stall(t, gap) if guard is not None else None
                    if stall:
                        status, message = "stopped", stall
                        break
                t_last = t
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
                row = (q, u, controller.last) if k % log_every == 0 else None
                F_prev = F
                if safety is not None:
                    hit = safety.check(t, controller.residual, dt, robot.joint_names)
                    if hit:
                        status, message = "stopped", hit
                        F_prev = F
                        break
                if guard is not None:
                    beyond = guard.error(t, controller.last)
                    if beyond:
                        status, message = "stopped", beyond
                        break
                try:
                    plant.advance(F, h)
                except PlantDiverged as exc:
                    status, message = "diverged", str(exc)
                    k += 1
                    break
                except GIDError as exc:
                    if not hardware:
                        raise
                    status, message = "stopped", f"the robot stopped at t = {t:.6g} s: {exc}"
                    k += 1
                    q, u = plant.q, plant.u
                    break
                if row is not None:  # on a robot the torque it was sent (rate limited), not the law's
                    log.add(t, *row, plant.applied if hardware and hasattr(plant, "applied") else F)
                u_before = u
                q, u = plant.q, plant.u
                if guard is not None:
                    fast = guard.motion(plant.clock, u_before, u, plant.clock - t, robot.joint_names)
                    if fast:
                        status, message = "stopped", fast
                        k += 1
                        break
                problem = state_problem((q, u, controller.reference_velocity if has_ur else None),
                                        options.divergence_threshold)  # fmt: skip
                if problem:
                    status, message = "diverged", f"{problem} at t = {(plant.clock if hardware else t + h):.6g} s"
                    k += 1
                    break
                if progress and (k + 1) % report_every == 0:
                    progress((k + 1) / n_ticks)
            else:
                k = n_ticks
        except (KeyboardInterrupt, Terminated) as exc:
            if not hardware:
                raise
            interrupted = "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"
            status, message = "stopped", f"interrupted ({interrupted}) at t = {plant.clock:.6g} s"
            q, u = plant.q, plant.u
        finally:
            t_stop = plant.clock if hardware else None  # the run's end, before the arm is brought to rest
            if hardware:  # whatever ended the run: the arm brought to rest, the connection released
                why = message or why
                with signals_blocked():
                    plant.close(why)
        t_end = t_stop if hardware else min(k * dt, options.duration)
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
    res = log.result(status, message, k, time.perf_counter() - start, stats)
    res.interrupted = interrupted
    if safety is not None:
        res.safety = safety.report()
    if hasattr(plant, "report"):
        res.plant = plant.report()
    return res


__all__ = ["frame_of", "simulate_sampled", "warm_up"]
