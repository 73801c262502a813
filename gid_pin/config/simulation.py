"""The ``simulation:`` section: the run's duration, the loop (continuous or sampled) and its steps."""

from __future__ import annotations

from typing import Any

from ..errors import ParameterError
from ..limits import MAX_STEPS, MIN_DT
from ..sim.options import SimulationOptions
from .base import ConfigData, is_task

KEYS = ("duration", "dt", "integrator", "log_interval", "divergence_threshold", "rtol", "atol", "max_step", "mode",
        "control_rate", "plant_dt", "tolerance")  # fmt: skip


def options(cfg: ConfigData) -> SimulationOptions:
    """The section as :class:`SimulationOptions` (a task config runs sampled unless it says otherwise, which
    :func:`gid_pin.config.task.check` refuses); ``plant_dt`` is checked here and read by :mod:`.plant`."""
    s = cfg.section("simulation")
    key = "simulation."
    kw: dict[str, Any] = {}
    for name in ("duration", "dt", "log_interval", "divergence_threshold", "rtol", "atol", "max_step",
                 "control_rate", "tolerance"):  # fmt: skip
        if name in s:
            kw[name] = cfg.number(s[name], key + name)
    for name in ("integrator", "mode"):
        if name in s:
            kw[name] = s[name]
    if "mode" not in s and is_task(cfg):
        kw["mode"] = "sampled"  # the task loop is the sampled one
    plant_dt = cfg.number(s["plant_dt"], key + "plant_dt", positive=True, unit="[s]") if "plant_dt" in s else None
    if plant_dt is not None and plant_dt < MIN_DT:
        raise cfg.error(key + "plant_dt", f"a step >= {MIN_DT:g} [s] (limits.MIN_DT)", s["plant_dt"])
    try:
        opt = SimulationOptions(**kw)
    except ParameterError as exc:
        raise cfg.error(key + (exc.key or ""), exc.expected or str(exc), s.get(exc.key)) from None
    steps = opt.duration / min(plant_dt, 1.0 / opt.control_rate) if plant_dt is not None else 0.0
    if opt.mode == "sampled" and steps > MAX_STEPS:
        raise cfg.error(key + "plant_dt", f"at most {MAX_STEPS} plant steps in a run (limits.MAX_STEPS): plant_dt >= "
                        f"{opt.duration / MAX_STEPS:g} s for duration {opt.duration:g} s", s["plant_dt"])  # fmt: skip
    return opt


__all__ = ["KEYS", "options"]
