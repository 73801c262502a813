"""The closed loops in C++ (:mod:`gid_pin.control.native`): the same runs as the Python loops, faster.

:func:`gid_pin.sim.continuous` (RK4) and :func:`gid_pin.sim.loop.simulate_sampled` (with a
:class:`~gid_pin.sim.plants.PinocchioPlant`) hand a GID controller's run to the compiled core
when it is in use (:func:`supported`).  The loop is the Python loop's, step for step: the same
stages, the same checks, the same log rows; only where the arithmetic runs differs.  Python
keeps what is not arithmetic:

- the reference is sampled here, a block of steps at a time (:meth:`Reference.samples`), so an
  expression reference runs too;
- progress is reported between blocks;
- a failure comes back as a code and the state where it happened, and the message is rebuilt
  here by the same Python code that words it in the Python loop.

The agreement with the Python loops is tested (tests/test_compiled.py): the same log rows to
rounding (the two evaluate the same sums, in a different order in places).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from ..control import native
from ..control.controller import GIDController
from ..errors import GIDError
from .plants import PinocchioPlant
from .result import REFUSALS, LoopStats, SimulationResult, state_problem

#: steps (or ticks) per call into C++: progress is reported, and the reference sampled, per block
BLOCK = 2000

_LOG_FIELDS = ("t", "q", "u", "u_r", "q_r", "qd_r", "F", "e_q", "phi", "e_u_norm", "realisation")
LOOP_OK, LOOP_LAW, LOOP_STATE, LOOP_TICK, LOOP_COMP = 0, 1, 2, 3, 4
LOOP_REFERENCE = -1  #: (Python side) the reference cannot be evaluated at a time the loop needs


def supported(controller) -> bool:
    """Can this run go to C++: a GID controller on the compiled core (``implementation="fast"``, core in use)?"""
    return isinstance(controller, GIDController) and controller._core is not None


def compensation_core(controller):
    """The compiled core of a compensation around a :func:`supported` controller (Compensated's friction, momentum
    observer and learnt Coulomb friction in one C++ object), or None: no compensation, or one the core lacks."""
    inner = getattr(controller, "inner", None)
    if inner is None or not supported(inner):
        return None
    return getattr(controller, "_core", None)


def sampled_supported(controller, plant) -> bool:
    """Can this sampled run go to C++: a :func:`supported` controller, bare or inside a compensation that has its
    compiled core (the default, ``[observer, coulomb]``), against a Pinocchio plant that does not change with time
    (a pick-up or a push runs in Python)?"""
    if not (isinstance(plant, PinocchioPlant) and not plant.time_dependent):
        return False
    return supported(controller) or compensation_core(controller) is not None


def _logs(rows: int, nq: int, nv: int) -> tuple[np.ndarray, ...]:
    widths = (None, nq, nv, nv, nv, nv, nv, nv, None, None, None)
    return tuple(np.empty(rows) if w is None else np.empty((rows, w)) for w in widths)


def _result(robot, logs, rows: int, status: str, message: str, steps: int, wall: float, extra=None):
    arr = {k: np.array(v[:rows]) for k, v in zip(_LOG_FIELDS, logs, strict=True)}
    if not robot.flat:
        arr["q"] = np.array([robot.coordinates(x) for x in arr["q"]]).reshape(rows, robot.nv)
    if extra is not None:  # the final row, from the Python side's ControlStep
        t, q, u, s = extra
        row = {"t": t, "q": robot.coordinates(q), "u": u, "u_r": s.u_r, "q_r": s.q_r, "qd_r": s.qd_r, "F": s.F,
               "e_q": s.e_q, "phi": s.phi, "e_u_norm": float(np.linalg.norm(s.e_u)), "realisation": s.realisation}
        arr = {k: np.concatenate([v, np.asarray(row[k], dtype=float).reshape((1,) + v.shape[1:])])
               for k, v in arr.items()}  # fmt: skip
    return SimulationResult(status, message, robot.joint_names, steps=steps, wall_time_s=wall, **arr)


_REFERENCE_ERRORS = (GIDError, ValueError, OverflowError, ZeroDivisionError)


def _sample(reference, times: np.ndarray):
    """The reference at each time: (block, None, None), or where it first fails: (block up to there, index, error).

    An expression reference may not be defined everywhere (log(0.5 - t) past t = 0.5): the loop
    runs up to the first time it cannot evaluate, and fails there as the Python loop does.
    """
    try:
        return np.ascontiguousarray(reference.samples(times)), None, None
    except _REFERENCE_ERRORS:
        pass
    for i, t in enumerate(times):
        try:
            reference(float(t))
        except _REFERENCE_ERRORS as exc:
            return np.ascontiguousarray(reference.samples(times[:i])).reshape(i, 3, -1), i, exc
    raise AssertionError("the reference failed on a block and on none of its times")  # pragma: no cover


def _plant_core(robot):
    """A :class:`gid_pin._native.Plant` integrating ``robot``'s ABA without friction (the continuous loop's plant)."""
    zeros = np.zeros(robot.nv)
    return native.module().Plant(native.model_text(robot), zeros, zeros, 1.0, 1.0)


def simulate_rk4(controller: GIDController, plant, q0, u0, opt, progress: Callable[[float], None] | None):
    """:func:`gid_pin.sim.continuous._simulate_rk4` in C++ (same arguments, same result)."""

    robot = controller.robot
    start = time.perf_counter()
    n_steps = max(1, math.ceil(opt.duration / opt.dt - 1e-9))
    log_every = max(1, round(opt.log_interval / opt.dt))
    rows_max = (n_steps + log_every - 1) // log_every
    logs = _logs(rows_max, robot.nq, robot.nv)
    pc = _plant_core(plant)
    core = controller._core
    q, u, ur = q0.copy(), u0.copy(), controller.initial_reference_velocity(0.0)
    times_all = lambda a, b: np.array([opt.duration if k == n_steps else k * opt.dt for k in range(a, b + 1)])  # noqa: E731
    status, message, row, k = "ok", "", 0, 0
    block = max(1, min(BLOCK, n_steps // 200 if progress else BLOCK))
    for k0 in range(0, n_steps, block):
        k1 = min(n_steps, k0 + block)
        times = times_all(k0, k1)
        grid = np.empty(2 * (k1 - k0) + 1)
        grid[0::2] = times
        grid[1::2] = times[:-1] + (times[1:] - times[:-1]) / 2
        ref, bad, ref_error = _sample(controller.reference, grid)
        if bad is not None:  # step j uses the samples 2j, 2j + 1 and 2j + 2: run the steps before the first failing one
            k1 = k0 + max(0, (bad - 1) // 2)
            ref = ref[: 2 * (k1 - k0) + 1]
        if k1 > k0:
            code, k, law_status, row, t_fail, q, u, ur, *bad_state = core_rk4(
                core, pc, q, u, ur, times, ref, k0, k1, log_every, opt.divergence_threshold, logs, row
            )
        else:
            code, k = LOOP_OK, k0
        if code == LOOP_OK and bad is not None:
            code, k = LOOP_REFERENCE, k1
        if code == LOOP_LAW:
            try:
                native.raise_for(law_status)
            except (GIDError, np.linalg.LinAlgError) as exc:
                status, message = "diverged", f"the law failed at t = {times[k - k0]:.6g} s: {exc}"
            break
        if code == LOOP_REFERENCE:
            status, message = "diverged", f"the law failed at t = {times[k - k0]:.6g} s: {ref_error}"
            break
        if code == LOOP_STATE:
            problem = state_problem(tuple(bad_state), opt.divergence_threshold)
            status, message = "diverged", f"{problem} at t = {t_fail:.6g} s"
            break
        if progress:
            progress(times[-1] / opt.duration)
    else:
        k = n_steps
    t = opt.duration if k == n_steps else k * opt.dt
    extra = None
    if row == 0 or logs[0][row - 1] != t:
        try:
            extra = (t, q, u, controller(t, q, u, ur))
        except Exception:  # noqa: BLE001 - a state the law cannot evaluate is not logged again
            pass
    if progress:
        progress(1.0)
    return _result(robot, logs, row, status, message, k, time.perf_counter() - start, extra)


def core_rk4(core, plant_core, q, u, ur, times, ref, k0, k1, log_every, threshold, logs, row):
    """One block of RK4 steps in C++: (code, k, law_status, rows, t_fail, q, u, u_r, q, u, u_r that failed)."""
    return native.module().rk4(core, plant_core, q, u, ur, times, ref, k0, k1, log_every, threshold, logs, row)


def simulate_sampled(controller, plant, q0, u0, options, loop, progress):
    """:func:`gid_pin.sim.loop.simulate_sampled` with a Pinocchio plant, in C++ (same arguments, same result): a GID
    controller, or one inside its compiled compensation (:func:`sampled_supported`)."""
    comp = compensation_core(controller)
    law = controller.inner if comp is not None else controller  # the GID controller, whose u_r the loop integrates
    robot = controller.robot
    nv = robot.nv
    dt = 1.0 / options.control_rate
    n_ticks = max(1, math.ceil(options.duration / dt - 1e-9))
    log_every = max(1, round(options.log_interval / dt))
    rng = np.random.default_rng(loop.seed)
    sq = np.broadcast_to(np.asarray(loop.noise_q, dtype=float), (nv,)).copy()
    su = np.broadcast_to(np.asarray(loop.noise_u, dtype=float), (nv,)).copy()
    noisy = bool(sq.any() or su.any())
    limits = np.zeros(0) if loop.saturation is None else np.asarray(loop.saturation, dtype=float)
    wd = law.watchdog
    if wd is not None:
        bound, error_bound = wd.bound(law._effort), wd.error_bound
    else:
        bound, error_bound = law._inf, math.inf
    mod = native.module()
    pc = mod.Plant(native.model_text(plant.robot), plant.viscous, plant.coulomb, plant.spec.coulomb_velocity,
                   plant.spec.plant_dt)  # fmt: skip
    sampler = mod.Sampler(law._core, pc, dt, options.duration, options.divergence_threshold, error_bound,
                          n_ticks, log_every, loop.delay, np.asarray(bound, dtype=float), limits, sq, su)  # fmt: skip
    if comp is not None:
        sampler.set_compensation(comp)
    rows_max = (n_ticks + log_every - 1) // log_every
    logs = _logs(rows_max, robot.nq, nv)
    step_times = np.zeros(n_ticks)
    start = time.perf_counter()
    plant.reset(q0, u0)
    controller.reset(0.0, q0, u0)
    q, u, ur = q0.copy(), u0.copy(), controller.reference_velocity
    status, message, row, k = "ok", "", 0, 0
    block = max(1, min(BLOCK, n_ticks // 200 if progress else BLOCK))
    empty = np.zeros(0)
    for k0 in range(0, n_ticks, block):
        k1 = min(n_ticks, k0 + block)
        ref, bad, ref_error = _sample(controller.reference, np.arange(k0, k1) * dt)
        if bad is not None:  # run the ticks before the first time the reference fails
            k1 = k0 + bad
        z = rng.standard_normal((2 * (k1 - k0), nv)) if noisy else empty
        code, k, law_status, row, t_fail, q, u, ur, q_m, u_m = sampler.run(q, u, ur, ref, z, k0, k1, step_times,
                                                                           logs, row)  # fmt: skip
        law._u_r = ur
        if code == LOOP_OK and bad is not None:
            status, message = "diverged", f"the controller refused at t = {k1 * dt:.6g} s: {ref_error}"
            break
        if code in (LOOP_LAW, LOOP_TICK):  # the Python step() at that state words the refusal
            try:
                law.step(t_fail, q_m, u_m, dt)
                message = "the compiled step refused a state the Python step() accepts"
            except REFUSALS as exc:
                message = f"the controller refused at t = {t_fail:.6g} s: {exc}"
            law._u_r = ur
            status = "diverged"
            break
        if code == LOOP_COMP:  # Compensated.step's words for the same refusal
            status, message = "diverged", _compensation_refusal(controller, law_status, t_fail, sampler)
            break
        if code == LOOP_STATE:
            problem = state_problem((q, u, ur), options.divergence_threshold)
            status, message = "diverged", f"{problem} at t = {t_fail:.6g} s"
            break
        if progress:
            progress(k1 / n_ticks)
    else:
        k = n_ticks
    plant.q, plant.u = q, u
    t_end = min(k * dt, options.duration)
    extra = None
    if row == 0 or logs[0][row - 1] != t_end:
        F_prev = sampler.last_applied
        if not F_prev.size:  # no tick was applied: no force to log
            F_prev = np.full(nv, np.nan)
        try:
            extra = (t_end, q, u, controller(t_end, q, u, ur)._replace(F=F_prev))
        except Exception:  # noqa: BLE001 - a state the law cannot evaluate is not logged again
            pass
    if progress:
        progress(1.0)
    stats = LoopStats.measured(k, step_times, sampler.chatter_sum, sampler.peak)
    res = _result(robot, logs, row, status, message, k, time.perf_counter() - start, extra)
    res.loop_stats = stats
    if hasattr(plant, "report"):
        res.plant = plant.report()
    return res


def _compensation_refusal(controller, status: int, t: float, sampler) -> str:
    """The message of the Python loop where Compensated.step refuses at t: non-finite forces (status 1), or the
    watchdog's on the compensated force (status 2)."""
    what = f"the compensation gave non-finite forces at t = {t:.6g} s; the loop has diverged"
    if status == 2:
        try:
            controller.watchdog.check(t, sampler.failed_command, sampler.failed_error, controller._effort,
                                      lambda: controller.robot.joint_names, controller._bound)  # fmt: skip
            what = "the compiled compensation refused a force its watchdog accepts"
        except GIDError as exc:
            what = str(exc)
    return f"the controller refused at t = {t:.6g} s: {what}"


__all__ = ["BLOCK", "compensation_core", "sampled_supported", "simulate_rk4", "simulate_sampled", "supported"]
