"""The ``safety:`` section: collision detection on the momentum observer's residual
(:mod:`gid_pin.sim.collision_guard`).

``safety.collision.enabled``: ``auto`` (the default: on where the plant is a robot or a MuJoCo file, the places a
contact happens, and the controller has the observer), ``true`` (on any sampled run; refused without the
observer) or ``false``.  ``threshold``: per joint [N m or N], a number or one per joint; by default
:data:`THRESHOLD_SHARE` of each joint's effort limit (docs/safety.md says how it was measured).  ``baseline``
[1/s] and ``reaction`` (``stop``, ``none``) as in :class:`gid_pin.sim.collision_guard.CollisionGuard`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..dynamics.model import RobotModel
from ..sim.collision_guard import BASELINE, REACTIONS, CollisionGuard
from ..sim.plants import HARDWARE, PlantSpec
from .base import ConfigData

KEYS = ("collision",)
COLLISION_KEYS = ("enabled", "threshold", "baseline", "reaction")
#: the default threshold of each joint, a share of its effort limit (the FR3: 17.4 N m on joints 1-4, 2.4 N m on
#: 5-7), chosen by measurement (docs/safety.md)
THRESHOLD_SHARE = 0.2
ENABLED = ("auto", True, False)


def _section(cfg: ConfigData) -> dict:
    c = cfg.section("safety").get("collision")
    if c is None:
        return {}
    if not isinstance(c, Mapping):
        raise cfg.error("safety.collision", f"a mapping of {', '.join(COLLISION_KEYS)}", c)
    for k in c:
        if k not in COLLISION_KEYS:
            raise cfg.error(f"safety.collision.{k}", f"a key of safety.collision ({', '.join(COLLISION_KEYS)})")
    return dict(c)


def check(cfg: ConfigData) -> None:
    """The section's keys that need no robot."""
    c = _section(cfg)
    if "enabled" in c and c["enabled"] not in ENABLED:
        raise cfg.error("safety.collision.enabled", "auto, true or false", c["enabled"])
    if "reaction" in c and c["reaction"] not in REACTIONS:
        raise cfg.error("safety.collision.reaction", f"one of {', '.join(REACTIONS)}", c["reaction"])
    if "baseline" in c:
        cfg.number(c["baseline"], "safety.collision.baseline", positive=True, unit="[1/s]")
    if "threshold" in c:
        cfg.per_joint(c["threshold"], "safety.collision.threshold", None, "[N m or N]")


def collision(cfg: ConfigData, robot: RobotModel, spec: PlantSpec, has_observer: bool, sampled: bool
              ) -> CollisionGuard | None:  # fmt: skip
    """The run's collision detector, or None where it is off (``auto`` on a simulated URDF plant, or without the
    observer)."""
    check(cfg)
    c = _section(cfg)
    enabled = c.get("enabled", "auto")
    if enabled is False:
        return None
    if enabled == "auto":
        if not (sampled and has_observer and (spec.engine in HARDWARE or spec.mjcf is not None)):
            return None
    else:
        if not sampled:
            raise cfg.error("safety.collision.enabled", "simulation.mode: sampled (the observer runs once a tick)",
                            True)  # fmt: skip
        if not has_observer:
            raise cfg.error("safety.collision.enabled", "controller.compensation with observer (its residual is "
                            "what the detector watches)", True)  # fmt: skip
    if "threshold" in c:
        th = np.array(cfg.per_joint(c["threshold"], "safety.collision.threshold", robot, "[N m or N]"))
        if not np.all(th > 0):
            raise cfg.error("safety.collision.threshold", "thresholds > 0 [N m or N]", c["threshold"])
    else:
        effort = robot.effort_limits()
        if not np.all(np.isfinite(effort) & (effort > 0)):
            raise cfg.error("safety.collision.threshold", "thresholds (the URDF has no effort limit to take a share "
                            "of)")  # fmt: skip
        th = THRESHOLD_SHARE * effort
    baseline = cfg.number(c.get("baseline", BASELINE), "safety.collision.baseline", positive=True, unit="[1/s]")
    return CollisionGuard(tuple(float(x) for x in th), baseline, c.get("reaction", "stop"))


__all__ = ["COLLISION_KEYS", "KEYS", "THRESHOLD_SHARE", "check", "collision"]
