"""The loop's own imperfections between the controller and the plant: sensor noise, delay, saturation.

:class:`LoopOptions` says what they are; :class:`Imperfections` applies them tick by tick in the sampled loop
(:mod:`gid_pin.sim.loop`) and keeps what they did (the largest command, the chatter of the applied force).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError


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

    @property
    def noisy(self) -> bool:
        """Whether the sensors have noise (on q or on u)."""
        return bool(np.any(np.asarray(self.noise_q, dtype=float)) or np.any(np.asarray(self.noise_u, dtype=float)))


class Imperfections:
    """The loop between the controller and the plant (:class:`LoopOptions`): sensor noise on what the controller
    measures, the torque applied ``delay`` ticks late and clipped to ``saturation``; it keeps the largest
    commanded |F| per joint and the sum of |F_k+1 - F_k|^2 of the applied F (the chatter)."""

    def __init__(self, robot, loop: LoopOptions):
        self.robot = robot
        self.rng = np.random.default_rng(loop.seed)
        self.sq = np.broadcast_to(np.asarray(loop.noise_q, dtype=float), (robot.nv,))
        self.su = np.broadcast_to(np.asarray(loop.noise_u, dtype=float), (robot.nv,))
        self.noisy = loop.noisy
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


__all__ = ["Imperfections", "LoopOptions"]
