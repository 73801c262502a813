"""YAML configuration: a file read (:mod:`.yaml_io`), checked section by section (:mod:`.schema`), and built into
a run (:mod:`.build`).

Every mistake is reported as a :class:`ConfigError` naming the file, the dotted key and what was expected.
Each section is its own small module (:mod:`.robot`, :mod:`.reference`, :mod:`.initial`, :mod:`.task`,
:mod:`.controller`, :mod:`.compensation`, :mod:`.simulation`, :mod:`.plant`, :mod:`.loop`, :mod:`.design`);
:class:`Config` gathers them for the library: ``load_config(path).build(robot)`` is the run ``gid-sim`` makes.
A joint-space config is a config without a ``task:`` section.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..control.controller import GIDParameters
from ..control.watchdog import Watchdog
from ..dynamics.model import RobotModel
from ..errors import ConfigError
from ..reference.trajectories import Reference
from ..sim.imperfections import LoopOptions
from ..sim.options import SimulationOptions
from ..sim.plants import PlantSpec
from ..sim.run import Run
from . import build as build_run
from . import compensation, design, loop, plant, reference, robot, simulation
from . import controller as controller_section
from .base import ConfigData
from .reference import REFERENCE_KEYS
from .robot import load_model
from .schema import SCHEMA, validate
from .yaml_io import apply_overrides, read_yaml


@dataclass
class Config(ConfigData):
    """A validated config mapping; :meth:`build` resolves it against a robot model.  Each method reads one section
    (the section's module does the work)."""

    @property
    def locked_joints(self) -> dict[str, float]:
        return robot.locked_joints(self)

    @property
    def gravity(self) -> list[float] | None:
        return robot.gravity(self)

    @property
    def nonphysical_inertia(self) -> str:
        return robot.nonphysical_inertia(self)

    @property
    def package_dirs(self) -> list[Path]:
        """robot.package_dirs: the directories the user names for ``package://`` meshes (relative to the config)."""
        return robot.package_dirs(self)

    @property
    def rated_payload(self) -> float | None:
        """robot.rated_payload [kg]: the payload the arm is rated for (the robustness matrix's payload_rated case)."""
        return robot.rated_payload(self)

    @property
    def plant_urdf(self) -> Path | None:
        return robot.plant_urdf(self)

    @property
    def controller_type(self) -> str:
        return controller_section.controller_type(self)

    def validate_structure(self) -> None:
        """Everything that needs no robot (:func:`gid_pin.config.schema.validate`)."""
        validate(self)

    def parameters(self, n: int | None) -> GIDParameters:
        """The joint-space law's parameters (:func:`gid_pin.config.controller.parameters`)."""
        return controller_section.parameters(self, n)

    def options(self) -> SimulationOptions:
        return simulation.options(self)

    def plant_spec(self, robot: RobotModel | None) -> PlantSpec:
        """The ``plant`` section (and simulation.plant_dt) as a :class:`PlantSpec` (sizes checked with a robot)."""
        return plant.plant_spec(self, robot)

    def plant_parts(self, robot: RobotModel, plant_model: RobotModel | None) -> tuple[PlantSpec, RobotModel | None]:
        return plant.plant_parts(self, robot, plant_model)

    def loop_options(self, robot: RobotModel | None) -> LoopOptions:
        return loop.loop_options(self, robot)

    def reference(self, robot: RobotModel) -> Reference:
        """The reference of the config, or :func:`gid_pin.config.defaults.default_reference` when it has none."""
        return reference.reference(self, robot)

    def design_options(self, robot: RobotModel) -> dict[str, Any]:
        """Keyword arguments of :func:`gid_pin.studies.design.design_report` from the ``design`` section."""
        return design.design_options(self, robot)

    def compensation(self, opt: SimulationOptions | None = None) -> compensation.CompensationSpec:
        """controller.compensation and its gains (:mod:`gid_pin.config.compensation`)."""
        return compensation.spec(self, opt or self.options())

    def watchdog(self) -> Watchdog:
        """The watchdog of step() from controller.watchdog_force_factor / watchdog_error_bound (inf disables)."""
        return controller_section.watchdog(self)

    def build(self, robot: RobotModel, plant: RobotModel | None = None) -> Run:
        """Resolve sizes and joint names against ``robot`` and build the run (a task config's: the task run)."""
        return build_run.build(self, robot, plant)


def load_config(path: str | Path, overrides: list[str] | None = None) -> Config:
    """Read and structurally validate a YAML config file (sizes are checked by :meth:`Config.build`).

    ``overrides`` are ``section.key=value`` strings applied before validation (``gid-sim --set``).
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(str(path), "", "an existing YAML file")
    data = read_yaml(path)
    if data is not None and not isinstance(data, Mapping):  # not a config at all: say nothing of its content
        raise ConfigError(str(path), "", f"a YAML mapping with sections {', '.join(SCHEMA)}, not a YAML "
                          f"{type(data).__name__}")  # fmt: skip
    given: dict[str, str] = {}
    data = apply_overrides(data if data is not None else {}, overrides or [], str(path), given)
    cfg = Config(data, str(path), path.stem, path.parent, given)
    cfg.validate_structure()
    return cfg


def controller(robot: RobotModel, config: str | Path | Mapping | Config, overrides: list[str] | None = None):
    """The controller ``gid-sim`` builds for ``robot`` from ``config`` (a file, a shipped config's name such as
    ``"panda"``, a mapping, or a :class:`Config`), its compensation included: the one call a library user needs for
    their own 1 kHz loop (``reset(t0, q0, u0)``, then ``step(t, q, u, dt)`` once per tick).

    ``load_config(config).build(robot)`` gives the whole run (the start, the options, the plant) instead."""
    if isinstance(config, Config):
        cfg = config
    elif isinstance(config, Mapping):
        cfg = from_mapping(dict(config))
    else:
        from ..shipped import config_path

        cfg = load_config(config_path(str(config)), overrides)
    return cfg.build(robot).controller


def from_mapping(data: dict[str, Any], name: str = "config") -> Config:
    """A config from an in-memory mapping (library use), validated like a file."""
    cfg = Config(data, "<config>", name)
    cfg.validate_structure()
    return cfg



__all__ = ["Config", "REFERENCE_KEYS", "SCHEMA", "apply_overrides", "controller", "from_mapping", "load_config",
           "load_model"]
