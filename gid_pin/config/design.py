"""The ``design:`` section: what ``gid-sim design`` (section 11's procedure) takes as the admissible set."""

from __future__ import annotations

from typing import Any

from ..dynamics.model import RobotModel
from .base import ConfigData

KEYS = ("q_lower", "q_upper", "velocity_bound", "samples", "seed")


def design_options(cfg: ConfigData, robot: RobotModel) -> dict[str, Any]:
    """Keyword arguments of :func:`gid_pin.studies.design.design_report` from the ``design`` section."""
    d = cfg.section("design")
    n = robot.nv
    out: dict[str, Any] = {}
    for name, unit in (("q_lower", "[rad or m]"), ("q_upper", "[rad or m]"), ("velocity_bound", "[rad/s or m/s]")):
        if name in d:
            out[name] = cfg.vector(d[name], f"design.{name}", n, robot, unit=unit)
    if "velocity_bound" in out and min(out["velocity_bound"]) < 0:
        raise cfg.error("design.velocity_bound", "bounds >= 0", d["velocity_bound"])
    if (
        "q_lower" in out
        and "q_upper" in out
        and any(lo > hi for lo, hi in zip(out["q_lower"], out["q_upper"], strict=True))
    ):
        raise cfg.error("design.q_upper", "upper bounds >= design.q_lower", d["q_upper"])
    for name in ("samples", "seed"):
        if name in d:
            v = d[name]
            if isinstance(v, bool) or not isinstance(v, int) or v < (1 if name == "samples" else 0):
                raise cfg.error(f"design.{name}", "an integer >= " + ("1" if name == "samples" else "0"), v)
            out[name] = v
    return out


__all__ = ["KEYS", "design_options"]
