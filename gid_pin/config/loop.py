"""The ``loop:`` section: the sampled loop's own imperfections (sensor noise, delay, saturation)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..dynamics.model import RobotModel
from ..sim.imperfections import LoopOptions
from .base import ConfigData

KEYS = ("noise_q", "noise_u", "seed", "delay", "saturation")


def loop_options(cfg: ConfigData, robot: RobotModel | None) -> LoopOptions:
    """The ``loop`` section as :class:`gid_pin.sim.loop.LoopOptions`."""
    lp = cfg.section("loop")
    kw: dict[str, Any] = {}
    for name, unit in (("noise_q", "[rad or m]"), ("noise_u", "[rad/s or m/s]")):
        v = cfg.per_joint(lp.get(name), f"loop.{name}", robot, unit)
        if v is not None:
            kw[name] = v
    for name in ("seed", "delay"):
        if name in lp:
            v = lp[name]
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                unit = " [ticks]" if name == "delay" else ""
                raise cfg.error(f"loop.{name}", f"a whole number >= 0{unit}", v)
            kw[name] = v
    sat = lp.get("saturation")
    if sat is not None and sat is not False:
        if sat is True:
            if robot is not None:
                eff = robot.effort_limits()
                if not np.all(np.isfinite(eff)):
                    missing = [j for j, e in zip(robot.joint_names, eff, strict=True) if not np.isfinite(e)]
                    raise cfg.error("loop.saturation", f"effort limits in the URDF for every joint (none for "
                                     f"{', '.join(missing)}), or a list of limits", sat)  # fmt: skip
                kw["saturation"] = tuple(float(e) for e in eff)
        else:
            lim = cfg.per_joint(sat, "loop.saturation", robot, "[N m or N]")
            if lim is not None:
                if min(lim) <= 0:
                    raise cfg.error("loop.saturation", "limits > 0 [N m or N]", sat)
                kw["saturation"] = lim
    return LoopOptions(**kw)


__all__ = ["KEYS", "loop_options"]
