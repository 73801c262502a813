"""The sampled-data closed loop: what a robot runs.

Once per control period dt_c = 1 / control_rate, the controller's ``step()`` sees the
measured state (plus sensor noise) and returns F; F is delayed by ``delay`` ticks,
saturated, and held by the plant (zero-order hold) while it integrates with its own
smaller step.  A run stops, and says when and why, when the controller refuses
(``GIDError``, e.g. its watchdog) or the plant's state runs away.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import GIDError, ParameterError
from .continuous import SimulationOptions, SimulationResult, _Log, _state_problem


@dataclass(frozen=True)
class LoopOptions:
    """The loop's own imperfections.

    Attributes:
        noise_q: sensor noise on q, standard deviation per joint [rad or m] (scalar or nv values).
        noise_u: sensor noise on u, standard deviation per joint [rad/s or m/s].
        seed: seed of the noise.
        delay: the torque computed at tick k is applied at tick k + delay (before that, the first one).
        saturation: clip F to these limits per joint [N m or N] (None: no clipping).
    """

    noise_q: float | tuple[float, ...] = 0.0
    noise_u: float | tuple[float, ...] = 0.0
    seed: int = 0
    delay: int = 0
    saturation: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("noise_q", "noise_u"):
            v = np.asarray(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(v)) or np.any(v < 0):
                raise ParameterError(f"loop.{name}: expected standard deviations >= 0, got {getattr(self, name)!r}")
        if isinstance(self.delay, bool) or not isinstance(self.delay, int) or self.delay < 0:
            raise ParameterError(f"loop.delay: expected a whole number of ticks >= 0, got {self.delay!r}")
        if self.saturation is not None and not all(x > 0 for x in self.saturation):
            raise ParameterError(f"loop.saturation: expected limits > 0 [N m or N], got {self.saturation!r}")


@dataclass
class LoopStats:
    """Per-tick numbers a log row does not hold."""

    ticks: int
    chatter: float  #: tick-to-tick RMS of |F_k+1 - F_k| of the applied F [N m or N]
    step_time_mean_s: float  #: mean wall time of one ``step()`` [s], the first tick (compilation) left out
    step_time_p99_s: float  #: 99th percentile of it [s]
    peak_command: np.ndarray  #: the largest |F| per joint that the controller commanded (before saturation)

    @classmethod
    def measured(cls, ticks: int, step_times: np.ndarray, chatter_sum: float, peak: np.ndarray) -> LoopStats:
        """The stats of ``ticks`` ticks: step_times[k] the wall time of tick k's step [s], chatter_sum the sum of
        |F_k+1 - F_k|^2 of the applied F.  The first tick (it includes one-time compilation) is left out of the
        times."""
        done = step_times[1:ticks] if ticks > 1 else step_times[:ticks]
        return cls(
            ticks=ticks,
            chatter=math.sqrt(chatter_sum / max(1, ticks - 1)),
            step_time_mean_s=float(np.mean(done)) if done.size else float("nan"),
            step_time_p99_s=float(np.percentile(done, 99)) if done.size else float("nan"),
            peak_command=np.array(peak),
        )


class Imperfections:
    """The loop between the controller and the plant (:class:`LoopOptions`): sensor noise on what the controller
    measures, the torque applied ``delay`` ticks late and clipped to ``saturation``; it keeps the largest
    commanded |F| per joint and the sum of |F_k+1 - F_k|^2 of the applied F (the chatter)."""

    def __init__(self, robot, loop: LoopOptions):
        self.robot = robot
        self.rng = np.random.default_rng(loop.seed)
        self.sq = np.broadcast_to(np.asarray(loop.noise_q, dtype=float), (robot.nv,))
        self.su = np.broadcast_to(np.asarray(loop.noise_u, dtype=float), (robot.nv,))
        self.noisy = bool(self.sq.any() or self.su.any())
        self.limits = None if loop.saturation is None else np.asarray(loop.saturation, dtype=float)
        if self.limits is not None and self.limits.shape != (robot.nv,):
            raise ParameterError(f"loop.saturation: expected {robot.nv} limits ({', '.join(robot.joint_names)})")
        self.delay = loop.delay
        self.pending: deque[np.ndarray] = deque()
        self.peak = np.zeros(robot.nv)
        self.chatter_sum, self.previous = 0.0, None

    def measure(self, q: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """What the controller sees of the state (q, u)."""
        if not self.noisy:
            return q, u
        q_m = self.robot.integrate(q, self.sq * self.rng.standard_normal(self.robot.nv))
        return q_m, u + self.su * self.rng.standard_normal(self.robot.nv)

    def apply(self, F_cmd: np.ndarray) -> np.ndarray:
        """The force the plant receives this tick, of the command F_cmd."""
        self.peak = np.maximum(self.peak, np.abs(F_cmd))
        self.pending.append(F_cmd)
        F = self.pending[0] if len(self.pending) <= self.delay else self.pending.popleft()
        if self.limits is not None:
            F = np.clip(F, -self.limits, self.limits)
        if self.previous is not None:
            d = F - self.previous
            self.chatter_sum += float(d @ d)
        self.previous = F
        return F


def simulate_sampled(
    controller,
    plant,
    q0: np.ndarray,
    u0: np.ndarray,
    options: SimulationOptions,
    loop: LoopOptions = LoopOptions(),
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Run ``controller.step()`` at ``options.control_rate`` against ``plant`` from (q0, u0).

    ``plant`` is a :mod:`gid_pin.sim.plants` plant with the controller's joints.  The result has
    the same rows as :func:`gid_pin.sim.continuous` (every ``log_interval``, which must be a
    whole number of control periods) and, in ``loop_stats``, a :class:`LoopStats`.
    """
    robot = controller.robot
    if plant.robot.joint_names != robot.joint_names:
        raise GIDError(f"plant joints {plant.robot.joint_names} differ from the controller's {robot.joint_names}")
    dt = 1.0 / options.control_rate
    n_ticks = max(1, math.ceil(options.duration / dt - 1e-9))
    log_every = max(1, round(options.log_interval / dt))
    channel = Imperfections(robot, loop)  # checks the saturation's size before anything runs
    q0 = robot.check_vector(q0, robot.nq, "q0", finite=True)
    u0 = robot.check_vector(u0, robot.nv, "u0", finite=True)
    from . import compiled
    from .plants import PinocchioPlant

    # the same loop in C++ (a plant that changes with time, a pick-up or a push, runs here)
    if compiled.supported(controller) and isinstance(plant, PinocchioPlant) and not plant.time_dependent:
        with threadpool_limits(limits=1, user_api="blas"):
            return compiled.simulate_sampled(controller, plant, q0, u0, options, loop, progress)
    log = _Log(robot)
    start = time.perf_counter()
    times = np.empty(n_ticks)
    F_prev = None
    status, message, k = "ok", "", 0
    report_every = max(1, n_ticks // 200)
    with threadpool_limits(limits=1, user_api="blas"):
        plant.reset(q0, u0)
        controller.reset(0.0, q0, u0)
        q, u = q0, u0
        for k in range(n_ticks):
            t = k * dt
            h = min(dt, options.duration - t) if k == n_ticks - 1 else dt
            q_m, u_m = channel.measure(q, u)
            try:
                t0 = time.perf_counter()
                F_cmd = controller.step(t, q_m, u_m, dt)
                times[k] = time.perf_counter() - t0
            except (GIDError, np.linalg.LinAlgError, ValueError, OverflowError, ZeroDivisionError) as exc:
                status, message = "diverged", f"the controller refused at t = {t:.6g} s: {exc}"
                break
            F = channel.apply(F_cmd)
            if k % log_every == 0:
                log.add(t, q, u, controller.last._replace(F=F))
            F_prev = F
            plant.advance(F, h)
            q, u = plant.q, plant.u
            problem = _state_problem((q, u, controller.reference_velocity), options.divergence_threshold)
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
        if not log.rows["t"] or log.rows["t"][-1] != t_end:
            try:
                log.add(t_end, q, u, controller(t_end, q, u, controller.reference_velocity)._replace(F=F_prev))
            except Exception:  # noqa: BLE001 - a state the law cannot evaluate is not logged again
                pass
    if progress:
        progress(1.0)
    stats = LoopStats.measured(k, times, channel.chatter_sum, channel.peak)
    res = log.result(status, message, k, time.perf_counter() - start)
    res.loop_stats = stats
    return res


__all__ = ["Imperfections", "LoopOptions", "LoopStats", "simulate_sampled"]
