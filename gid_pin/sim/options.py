"""The options of a run: how long, which loop (continuous or sampled), how fine, what counts as divergence."""

from __future__ import annotations

from dataclasses import dataclass

from .. import arguments
from ..errors import ParameterError
from ..limits import MAX_DURATION, MAX_LOG_ROWS, MAX_STEPS, MIN_DT

INTEGRATORS = ("rk4", "adaptive")
#: simulation.mode: ``continuous`` (the law at every RK4 stage, on the controller's model) or
#: ``sampled`` (step() at control_rate, torque held, against a plant of gid_pin.sim.plants)
MODES = ("continuous", "sampled")


@dataclass(frozen=True)
class SimulationOptions:
    """duration [s], dt [s] (RK4 step), integrator, log_interval [s], divergence_threshold
    (largest |u|, |u_r| component accepted [rad/s or m/s]), rtol/atol/max_step [s] of the adaptive integrator;
    mode (``continuous`` or ``sampled``) and control_rate [Hz] of the sampled loop; tolerance [rad or m], what the
    run's verdict accepts of its tail's largest error."""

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
    #: the tolerance of the verdict on the tail's largest error [rad or m] (None: gid_pin.sim.result.DEFAULT_TOLERANCE)
    tolerance: float | None = None

    def __post_init__(self) -> None:
        """Every field checked, and the run's size bounded (:mod:`gid_pin.limits`): ParameterError names the field."""
        num = arguments.number
        set_ = object.__setattr__
        set_(self, "duration", num("duration", self.duration, positive=True, at_most=MAX_DURATION, unit="[s]"))
        for name in ("dt", "log_interval", "max_step"):
            set_(self, name, num(name, getattr(self, name), at_least=MIN_DT, unit="[s]"))
        if self.tolerance is not None:
            set_(self, "tolerance", num("tolerance", self.tolerance, positive=True, unit="[rad or m]"))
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


__all__ = ["INTEGRATORS", "MODES", "SimulationOptions"]
