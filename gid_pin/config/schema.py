"""Every section of a config and its keys (:data:`SCHEMA`), and the whole config checked before a robot is known.

The schema, with units, is documented in docs/config.md, whose table is generated from :data:`SCHEMA` and
:mod:`gid_pin.config.docs` (a test checks every key is described).
"""

from __future__ import annotations

from collections.abc import Mapping

from ..arguments import did_you_mean
from . import compensation, controller, design, initial, loop, plant, reference, robot, safety, simulation, task
from .base import ConfigData, is_task

#: every section and its keys
SCHEMA: dict[str, tuple[str, ...]] = {
    "robot": robot.KEYS,
    "reference": reference.KEYS,
    "initial": initial.KEYS,
    "controller": controller.KEYS,
    "simulation": simulation.KEYS,
    "plant": plant.KEYS,
    "loop": loop.KEYS,
    "design": design.KEYS,
    "task": task.KEYS,
    "safety": safety.KEYS,
}
#: sections a config must have; without ``reference`` / ``initial`` the defaults of :mod:`gid_pin.config.defaults` apply
REQUIRED = ("controller",)


def check_sections(cfg: ConfigData) -> None:
    """Sections and keys: unknown keys, missing sections, wrong types of sections."""
    if not isinstance(cfg.data, Mapping):
        raise cfg.error("", "a YAML mapping with sections " + ", ".join(SCHEMA), type(cfg.data).__name__)
    for name in cfg.data:
        if name not in SCHEMA:
            raise cfg.error(str(name), f"a known section ({', '.join(SCHEMA)})", hint=did_you_mean(name, SCHEMA))
    for name in REQUIRED:
        if name not in cfg.data:
            raise cfg.error(name, "this section to be present")
    for name, keys in SCHEMA.items():
        sec = cfg.data.get(name)
        if sec is None:
            continue
        if not isinstance(sec, Mapping):
            raise cfg.error(name, "a mapping of keys", sec)
        for k in sec:
            if k not in keys:
                raise cfg.error(f"{name}.{k}", f"a known key of {name} ({', '.join(keys)})",
                                hint=did_you_mean(k, keys))  # fmt: skip


def validate(cfg: ConfigData) -> None:
    """Everything that needs no robot, section by section (sizes are checked when the config is built)."""
    check_sections(cfg)
    robot.check(cfg)
    if is_task(cfg):
        task.check(cfg)
    else:
        controller.parameters(cfg, None)
    controller.watchdog(cfg)
    opt = simulation.options(cfg)
    controller.controller_type(cfg)
    compensation.spec(cfg, opt)
    spec = plant.plant_spec(cfg, None)
    loop.loop_options(cfg, None)
    plant.check_mode(cfg, opt, spec)
    safety.check(cfg)


__all__ = ["REQUIRED", "SCHEMA", "check_sections", "validate"]
