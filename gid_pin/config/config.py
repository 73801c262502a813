"""YAML configuration: reading, validation, and building the objects of a run.

Every mistake is reported as a :class:`ConfigError` naming the file, the dotted key and
what was expected.  The schema, with units, is documented in docs/config.md, whose table is generated from
:data:`SCHEMA` and :mod:`gid_pin.config.docs` (a test checks every key is described).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..control.baselines import CONTROLLER_TYPES, ComputedTorqueController, PDGravityController, default_gains
from ..control.controller import READINGS, GIDController, GIDParameters
from ..control.watchdog import Watchdog
from ..dynamics.model import RobotModel
from ..dynamics.urdf_check import NONPHYSICAL_INERTIA
from ..errors import ConfigError, ConfigWarning, ExpressionError, ParameterError
from ..limits import MAX_CONFIG_BYTES, MAX_YAML_NODES, echo
from ..reference.expression import Expression, depends_on_t, parse
from ..reference.trajectories import ExpressionReference, PaperRPReference, Quintic, Reference, Sinusoid
from ..sim.imperfections import LoopOptions
from ..sim.options import SimulationOptions
from ..sim.plants import ENGINES, Payload, PlantSpec, Push
from ..sim.run import Run
from . import compensation as compensation_config
from . import task as task_config
from .defaults import default_initial, default_reference

REFERENCE_KEYS: dict[str, tuple[str, ...]] = {
    "paper_rp": ("l",),
    "sinusoid": ("offset", "amplitude", "frequency", "phase"),
    "quintic": ("start", "goal", "duration", "t0"),
    "expression": ("expressions",),
}

#: every section and its keys
SCHEMA: dict[str, tuple[str, ...]] = {
    "robot": ("gravity", "locked_joints", "plant_urdf", "nonphysical_inertia", "package_dirs", "rated_payload"),
    "reference": ("type",) + tuple(sorted({k for v in REFERENCE_KEYS.values() for k in v})),
    "initial": ("q", "u"),
    "controller": ("type", "a1", "a2", "Q", "gamma", "p", "beta", "delta", *READINGS, "guard", "rho_0", "kappa",
                   "epsilon", "kp", "kd", "watchdog_force_factor", "watchdog_error_bound", *compensation_config.KEYS),
    "simulation": ("duration", "dt", "integrator", "log_interval", "divergence_threshold", "rtol", "atol", "max_step",
                   "mode", "control_rate", "plant_dt"),
    "plant": ("engine", "mass_scale", "payload", "viscous_friction", "coulomb_friction", "coulomb_velocity",
              "joint_limits", "com_shift", "push"),
    "loop": ("noise_q", "noise_u", "seed", "delay", "saturation"),
    "design": ("q_lower", "q_upper", "velocity_bound", "samples", "seed"),
    "task": task_config.KEYS,
}
#: sections a config must have; without ``reference`` / ``initial`` the defaults of :mod:`gid_pin.config.defaults` apply
REQUIRED = ("controller",)


#: the keys of a payload mapping (plant.payload)
PAYLOAD_KEYS = ("link", "mass", "offset", "at")
#: the keys of a push mapping (plant.push)
PUSH_KEYS = ("link", "force", "start", "duration")


def did_you_mean(name: object, valid) -> str:
    """'did you mean X?' for the closest valid name (difflib), or ''."""
    import difflib

    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}?" if close else ""


@dataclass
class Config:
    """A validated config mapping; :meth:`build` resolves it against a robot model."""

    data: dict[str, Any]
    file: str = "<config>"
    name: str = "config"
    base_dir: Path = field(default_factory=Path.cwd)

    # --------------------------------------------------------------- helpers
    #: --set overrides by their dotted key: "section.key" -> the "section.key=value" text given
    overrides: dict[str, str] = field(default_factory=dict)

    def error(self, key: str, expected: str, got: object = None, hint: str = "") -> ConfigError:
        """The error for ``key``, located where its value came from: a ``--set`` override, or the file."""
        for dotted, item in self.overrides.items():
            if key == dotted or key.startswith((dotted + ".", dotted + "[")):
                rest = key[len(dotted) :].lstrip(".")
                # the user's own command line, quoted as typed (short and printable), else described
                said = item if len(item) <= 200 and item.isprintable() else echo(item)
                return ConfigError(f"--set {said}", f"at {rest}" if rest else "", expected, got, hint)
        return ConfigError(self.file, key, expected, got, hint)

    def section(self, name: str) -> dict[str, Any]:
        """The mapping of a section ({} where it is absent)."""
        return self.data.get(name) or {}

    @property
    def locked_joints(self) -> dict[str, float]:
        locked = self.section("robot").get("locked_joints") or {}
        return {str(k): self._number(v, f"robot.locked_joints.{k}") for k, v in locked.items()}

    @property
    def gravity(self) -> list[float] | None:
        g = self.section("robot").get("gravity")
        if g is None:
            return None
        return self._vector(g, "robot.gravity", 3, unit="[m/s^2]")

    @property
    def nonphysical_inertia(self) -> str:
        v = self.section("robot").get("nonphysical_inertia", "error")
        if not isinstance(v, str) or v not in NONPHYSICAL_INERTIA:
            raise self.error("robot.nonphysical_inertia", f"one of {', '.join(NONPHYSICAL_INERTIA)}", v)
        return v

    @property
    def package_dirs(self) -> list[Path]:
        """robot.package_dirs: the directories the user names for ``package://`` meshes (relative to the config)."""
        v = self.section("robot").get("package_dirs")
        if v is None:
            return []
        if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
            raise self.error("robot.package_dirs", "a list of directories (relative to the config file)", v)
        return [Path(x) if Path(x).is_absolute() else self.base_dir / x for x in v]

    @property
    def rated_payload(self) -> float | None:
        """robot.rated_payload [kg]: the payload the arm is rated for (the robustness matrix's payload_rated case)."""
        v = self.section("robot").get("rated_payload")
        return None if v is None else self._number(v, "robot.rated_payload", positive=True, unit="[kg]")

    @property
    def plant_urdf(self) -> Path | None:
        p = self.section("robot").get("plant_urdf")
        return None if p is None else (self.base_dir / p if not Path(p).is_absolute() else Path(p))

    def _link_mapping(self, v: object, name: str, keys: tuple, required: tuple, what: str) -> None:
        """Check ``plant.<name>``: a mapping holding the ``required`` keys, no key outside ``keys``, and a
        ``link`` that is a name (payload and push)."""
        if not isinstance(v, Mapping) or not all(k in v for k in required):
            raise self.error(f"plant.{name}", what, v)
        for k in v:
            if k not in keys:
                raise self.error(f"plant.{name}.{k}", f"a key of a {name} ({', '.join(keys)})")
        if not isinstance(v["link"], str):
            raise self.error(f"plant.{name}.link", "a URDF link name", v["link"])

    def _number(self, v: object, key: str, *, positive: bool = False, nonneg: bool = False, unit: str = "") -> float:
        """A number, or a constant expression such as ``-pi/2`` (parsed, never evaluated as code)."""
        what = "a number" + (" > 0" if positive else " >= 0" if nonneg else "") + (f" {unit}" if unit else "")
        if isinstance(v, bool):
            raise self.error(key, what, v)
        if isinstance(v, str):
            example = "2*pi" if positive else "pi/2" if nonneg else "-pi/2"  # one the key accepts
            try:
                tree = parse(v, constant=True)
                assert not depends_on_t(tree)
                x = Expression(v)(0.0)
            except ExpressionError as exc:
                raise self.error(key, f"{what} or a constant expression like {example} ({exc})") from None
        elif isinstance(v, (int, float)):
            x = float(v)
        else:
            raise self.error(key, what, v)
        if not math.isfinite(x) or (positive and x <= 0) or (nonneg and x < 0):
            raise self.error(key, what, v)
        return x

    def _vector(
        self, v: object, key: str, n: int, robot: RobotModel | None = None, unit: str = "", **kw
    ) -> list[float]:
        """n numbers: a list, or (with a robot) a mapping joint name -> number covering every joint."""
        if isinstance(v, Mapping) and robot is not None:
            names = robot.joint_names
            unknown = [k for k in v if k not in names]
            if unknown:
                raise self.error(f"{key}.{unknown[0]}", f"a joint of the model ({', '.join(names)})")
            missing = [k for k in names if k not in v]
            if missing:
                raise self.error(key, f"a value for every joint; missing {', '.join(missing)}")
            return [self._number(v[k], f"{key}.{k}", unit=unit, **kw) for k in names]
        if not isinstance(v, (list, tuple)) or len(v) != n:
            names = f" ({', '.join(robot.joint_names)})" if robot is not None else ""
            raise self.error(key, f"a list of {n} numbers{names}" + (f" {unit}" if unit else ""), v)
        return [self._number(x, f"{key}[{i}]", unit=unit, **kw) for i, x in enumerate(v)]

    # ------------------------------------------------------------ validation
    def validate_structure(self) -> None:
        """Sections and keys: unknown keys, missing sections, wrong types of sections."""
        if not isinstance(self.data, Mapping):
            raise self.error("", "a YAML mapping with sections " + ", ".join(SCHEMA), type(self.data).__name__)
        for name in self.data:
            if name not in SCHEMA:
                raise self.error(str(name), f"a known section ({', '.join(SCHEMA)})", hint=did_you_mean(name, SCHEMA))
        for name in REQUIRED:
            if name not in self.data:
                raise self.error(name, "this section to be present")
        for name, keys in SCHEMA.items():
            sec = self.data.get(name)
            if sec is None:
                continue
            if not isinstance(sec, Mapping):
                raise self.error(name, "a mapping of keys", sec)
            for k in sec:
                if k not in keys:
                    raise self.error(f"{name}.{k}", f"a known key of {name} ({', '.join(keys)})",
                                     hint=did_you_mean(k, keys))  # fmt: skip
        locked = self.section("robot").get("locked_joints")
        if locked is not None and not isinstance(locked, Mapping):
            raise self.error("robot.locked_joints", "a mapping joint name -> coordinate [rad or m]", locked)
        self.locked_joints  # noqa: B018 - validates the values
        self.gravity  # noqa: B018
        self.nonphysical_inertia  # noqa: B018
        self.package_dirs  # noqa: B018
        self.rated_payload  # noqa: B018
        plant = self.section("robot").get("plant_urdf")
        if plant is not None and not isinstance(plant, str):
            raise self.error("robot.plant_urdf", "a path to a URDF file", plant)
        if task_config.is_task(self):
            task_config.check(self)
        else:
            self.parameters(None)
        self.watchdog()
        opt = self.options()
        self.controller_type  # noqa: B018
        self.compensation(opt)
        spec = self.plant_spec(None)
        self.loop_options(None)
        if opt.mode == "continuous":
            if spec.engine != "pinocchio":
                raise self.error("plant.engine", "pinocchio in the continuous mode (other engines need "
                                 "simulation.mode: sampled)", spec.engine)  # fmt: skip
            for name in ("loop",):
                if self.section(name):
                    raise self.error(name, "no loop section in the continuous mode (it needs simulation.mode: sampled)")
            for k in ("viscous_friction", "coulomb_friction"):
                if k in self.section("plant"):
                    raise self.error(f"plant.{k}", "simulation.mode: sampled (friction is a plant of the sampled loop)")
            if "push" in self.section("plant"):
                raise self.error("plant.push", "simulation.mode: sampled (a push is a plant of the sampled loop)")
            if spec.payload is not None and spec.payload.at is not None:
                raise self.error("plant.payload.at", "simulation.mode: sampled (a pick-up is a plant of the sampled "
                                 "loop)")  # fmt: skip

    def parameters(self, n: int | None) -> GIDParameters:
        """Controller parameters; Q is checked for size once n is known.

        The values are parsed here (numbers or constant expressions); what they must satisfy is
        checked by :class:`GIDParameters` itself, and its :class:`ParameterError` is reported
        under the config's key.
        """
        c = self.section("controller")
        key = "controller."
        kw: dict[str, Any] = {}
        for name in ("a1", "a2", "gamma", "p", "beta", "delta", "rho_0", "kappa", "epsilon"):
            if name in c:
                kw[name] = self._number(c[name], key + name)
        for name in ("guard", *READINGS):
            if name in c:
                kw[name] = c[name]
        if "Q" not in c and c.get("type", "gid") != "gid":
            c = {**c, "Q": 1.0}  # a baseline does not use Q
        if "Q" not in c:
            raise self.error(key + "Q", "a number (Q = number * I) or an n x n symmetric positive definite matrix")
        kw["Q"] = self._q_matrix(c["Q"], n)
        try:
            return GIDParameters(**kw)
        except ParameterError as exc:
            if exc.key is None:
                raise
            raise self.error(key + exc.key, exc.expected or "", c.get(exc.key)) from None

    def _q_matrix(self, v: object, n: int | None) -> np.ndarray:
        key = "controller.Q"
        if isinstance(v, (int, float, str)) and not isinstance(v, bool):
            return self._number(v, key, positive=True) * np.eye(n or 1)
        rows = v if isinstance(v, list) else None
        if not rows or not all(isinstance(r, list) and len(r) == len(rows) for r in rows):
            raise self.error(key, "a number > 0 or a square matrix (list of rows)", v)
        Q = np.array([[self._number(x, f"{key}[{i}][{j}]") for j, x in enumerate(r)] for i, r in enumerate(rows)])
        if n is not None and Q.shape != (n, n):
            raise self.error(key, f"a {n}x{n} matrix (the model has {n} joints)", f"{Q.shape[0]}x{Q.shape[1]}")
        return Q

    def options(self) -> SimulationOptions:
        s = self.section("simulation")
        key = "simulation."
        kw: dict[str, Any] = {}
        for name in ("duration", "dt", "log_interval", "divergence_threshold", "rtol", "atol", "max_step",
                     "control_rate"):  # fmt: skip
            if name in s:
                kw[name] = self._number(s[name], key + name)
        for name in ("integrator", "mode"):
            if name in s:
                kw[name] = s[name]
        if "mode" not in s and task_config.is_task(self):
            kw["mode"] = "sampled"  # the task loop is the sampled one
        if "plant_dt" in s:
            self._number(s["plant_dt"], key + "plant_dt", positive=True, unit="[s]")
        try:
            return SimulationOptions(**kw)
        except ParameterError as exc:
            raise self.error(key + (exc.key or ""), exc.expected or str(exc), s.get(exc.key)) from None

    # --------------------------------------------------- plant, loop, controller type
    @property
    def controller_type(self) -> str:
        kind = self.section("controller").get("type", "gid")
        if task_config.is_task(self):
            return kind  # checked by task_config.check
        if kind not in CONTROLLER_TYPES:
            raise self.error("controller.type", f"one of {', '.join(CONTROLLER_TYPES)}", kind)
        return kind

    def _per_joint(self, v: object, key: str, robot: RobotModel | None, unit: str) -> tuple[float, ...] | None:
        """A number >= 0 for every joint, or one per joint (a list, or a mapping joint -> number)."""
        if v is None:
            return None
        if isinstance(v, (int, float, str)) and not isinstance(v, bool):
            x = self._number(v, key, nonneg=True, unit=unit)
            return None if robot is None else (x,) * robot.nv
        if robot is None:
            if not isinstance(v, (list, tuple, Mapping)):
                raise self.error(key, f"a number >= 0 {unit} or one per joint", v)
            return None
        return tuple(self._vector(v, key, robot.nv, robot, unit=unit, nonneg=True))

    def plant_spec(self, robot: RobotModel | None) -> PlantSpec:
        """The ``plant`` section (and simulation.plant_dt) as a :class:`PlantSpec` (sizes checked with a robot)."""
        p = self.section("plant")
        kw: dict[str, Any] = {}
        if "engine" in p:
            if p["engine"] not in ENGINES:
                raise self.error("plant.engine", f"one of {', '.join(ENGINES)}", p["engine"])
            kw["engine"] = p["engine"]
        plant_dt = self.section("simulation").get("plant_dt")
        if plant_dt is not None:
            kw["plant_dt"] = self._number(plant_dt, "simulation.plant_dt", positive=True, unit="[s]")
        if "mass_scale" in p:
            kw["mass_scale"] = self._number(p["mass_scale"], "plant.mass_scale", positive=True)
        if "coulomb_velocity" in p:
            kw["coulomb_velocity"] = self._number(p["coulomb_velocity"], "plant.coulomb_velocity", positive=True,
                                                  unit="[rad/s or m/s]")  # fmt: skip
        kw["viscous"] = self._per_joint(p.get("viscous_friction"), "plant.viscous_friction", robot,
                                        "[N m s/rad or N s/m]")  # fmt: skip
        kw["coulomb"] = self._per_joint(p.get("coulomb_friction"), "plant.coulomb_friction", robot, "[N m or N]")
        if "joint_limits" in p:
            if not isinstance(p["joint_limits"], bool):
                raise self.error("plant.joint_limits", "true or false", p["joint_limits"])
            if p["joint_limits"] and kw.get("engine", "pinocchio") != "mujoco":
                raise self.error("plant.joint_limits", "plant.engine: mujoco (only MuJoCo enforces joint limits)",
                                 p["joint_limits"])  # fmt: skip
            kw["joint_limits"] = p["joint_limits"]
        pay = p.get("payload")
        if pay is not None:
            self._link_mapping(pay, "payload", PAYLOAD_KEYS, ("link", "mass"),
                               "a mapping with link (a URDF link name), mass [kg] and optional offset [m] (3 numbers)")
            mass = self._number(pay["mass"], "plant.payload.mass", positive=True, unit="[kg]")
            offset = tuple(self._vector(pay.get("offset", [0, 0, 0]), "plant.payload.offset", 3, unit="[m]"))
            at = None if pay.get("at") is None else self._number(pay["at"], "plant.payload.at", nonneg=True,
                                                                  unit="[s]")  # fmt: skip
            kw["payload"] = Payload(pay["link"], mass, offset, at)
        if "com_shift" in p:
            kw["com_shift"] = self._number(p["com_shift"], "plant.com_shift", nonneg=True, unit="[m]")
        push = p.get("push")
        if push is not None:
            self._link_mapping(push, "push", PUSH_KEYS, PUSH_KEYS, "a mapping with link (a URDF link name), "
                               "force [N] (3 numbers, world frame), start and duration [s]")
            kw["push"] = Push(push["link"], tuple(self._vector(push["force"], "plant.push.force", 3, unit="[N]")),
                              self._number(push["start"], "plant.push.start", nonneg=True, unit="[s]"),
                              self._number(push["duration"], "plant.push.duration", nonneg=True, unit="[s]"))
        return PlantSpec(**kw)

    def loop_options(self, robot: RobotModel | None) -> LoopOptions:
        """The ``loop`` section as :class:`gid_pin.sim.loop.LoopOptions`."""
        lp = self.section("loop")
        kw: dict[str, Any] = {}
        for name, unit in (("noise_q", "[rad or m]"), ("noise_u", "[rad/s or m/s]")):
            v = self._per_joint(lp.get(name), f"loop.{name}", robot, unit)
            if v is not None:
                kw[name] = v
        for name in ("seed", "delay"):
            if name in lp:
                v = lp[name]
                if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                    unit = " [ticks]" if name == "delay" else ""
                    raise self.error(f"loop.{name}", f"a whole number >= 0{unit}", v)
                kw[name] = v
        sat = lp.get("saturation")
        if sat is not None and sat is not False:
            if sat is True:
                if robot is not None:
                    eff = robot.effort_limits()
                    if not np.all(np.isfinite(eff)):
                        missing = [j for j, e in zip(robot.joint_names, eff, strict=True) if not np.isfinite(e)]
                        raise self.error("loop.saturation", f"effort limits in the URDF for every joint (none for "
                                         f"{', '.join(missing)}), or a list of limits", sat)  # fmt: skip
                    kw["saturation"] = tuple(float(e) for e in eff)
            else:
                lim = self._per_joint(sat, "loop.saturation", robot, "[N m or N]")
                if lim is not None:
                    if min(lim) <= 0:
                        raise self.error("loop.saturation", "limits > 0 [N m or N]", sat)
                    kw["saturation"] = lim
        return LoopOptions(**kw)

    def reference(self, robot: RobotModel) -> Reference:
        """The reference of the config, or :func:`gid_pin.config.defaults.default_reference` when it has none."""
        if "reference" not in self.data or self.data["reference"] is None:
            return default_reference(robot)
        r = self.section("reference")
        n = robot.nv
        kind = r.get("type")
        if not isinstance(kind, str) or kind not in REFERENCE_KEYS:
            raise self.error("reference.type", f"one of {', '.join(REFERENCE_KEYS)}", kind)
        for k in r:
            if k != "type" and k not in REFERENCE_KEYS[kind]:
                raise self.error(f"reference.{k}", f"a key of a {kind} reference ({', '.join(REFERENCE_KEYS[kind])})")
        if kind == "paper_rp":
            if n != 2:
                raise self.error(
                    "reference.type", f"paper_rp only for a 2-joint RP arm; the model has {n} joints", kind
                )
            return PaperRPReference(self._number(r.get("l", 1.0), "reference.l", positive=True, unit="[m]"))
        if kind == "sinusoid":

            def vec(name, default, **kw):
                v = r.get(name, default)
                if isinstance(v, (int, float, str)) and not isinstance(v, bool):
                    return [self._number(v, f"reference.{name}", **kw)] * n
                return self._vector(v, f"reference.{name}", n, robot, **kw)

            return Sinusoid(
                vec("offset", 0.0), vec("amplitude", 0.0), vec("frequency", 0.0, nonneg=True), vec("phase", 0.0)
            )
        if kind == "quintic":
            for k in ("start", "goal", "duration"):
                if k not in r:
                    raise self.error(f"reference.{k}", "this key for a quintic reference")
            return Quintic(
                self._vector(r["start"], "reference.start", n, robot),
                self._vector(r["goal"], "reference.goal", n, robot),
                self._number(r["duration"], "reference.duration", positive=True, unit="[s]"),
                self._number(r.get("t0", 0.0), "reference.t0", unit="[s]"),
            )
        exprs = r.get("expressions")
        if isinstance(exprs, Mapping):
            names = robot.joint_names
            for k in exprs:
                if k not in names:
                    raise self.error(f"reference.expressions.{k}", f"a joint of the model ({', '.join(names)})")
            missing = [k for k in names if k not in exprs]
            if missing:
                raise self.error(
                    "reference.expressions", f"an expression for every joint; missing {', '.join(missing)}"
                )
            items = [(f"reference.expressions.{k}", exprs[k]) for k in names]
        elif isinstance(exprs, list) and len(exprs) == n:
            items = [(f"reference.expressions[{i}]", e) for i, e in enumerate(exprs)]
        else:
            raise self.error(
                "reference.expressions", f"a list of {n} expressions in t or a mapping joint -> expression", exprs
            )
        texts = []
        for key, e in items:
            text = str(e) if isinstance(e, (int, float)) and not isinstance(e, bool) else e
            try:
                ex = Expression(text)
                ok = all(math.isfinite(f(0.0)) for f in (ex, ex.d1, ex.d2))
            except (ExpressionError, ValueError, ZeroDivisionError, OverflowError) as exc:
                raise self.error(key, "an expression in t such as pi*sin(pi/6*t)", f"{e} ({exc})") from None
            if not ok:
                raise self.error(key, "an expression finite at t = 0 with its derivatives", e)
            texts.append(text)
        return ExpressionReference(texts)

    def design_options(self, robot: RobotModel) -> dict[str, Any]:
        """Keyword arguments of :func:`gid_pin.studies.design.design_report` from the ``design`` section."""
        d = self.section("design")
        n = robot.nv
        out: dict[str, Any] = {}
        for name, unit in (("q_lower", "[rad or m]"), ("q_upper", "[rad or m]"), ("velocity_bound", "[rad/s or m/s]")):
            if name in d:
                out[name] = self._vector(d[name], f"design.{name}", n, robot, unit=unit)
        if "velocity_bound" in out and min(out["velocity_bound"]) < 0:
            raise self.error("design.velocity_bound", "bounds >= 0", d["velocity_bound"])
        if (
            "q_lower" in out
            and "q_upper" in out
            and any(lo > hi for lo, hi in zip(out["q_lower"], out["q_upper"], strict=True))
        ):
            raise self.error("design.q_upper", "upper bounds >= design.q_lower", d["q_upper"])
        for name in ("samples", "seed"):
            if name in d:
                v = d[name]
                if isinstance(v, bool) or not isinstance(v, int) or v < (1 if name == "samples" else 0):
                    raise self.error(f"design.{name}", "an integer >= " + ("1" if name == "samples" else "0"), v)
                out[name] = v
        return out

    def build(self, robot: RobotModel, plant: RobotModel | None = None) -> Run:
        """Resolve sizes and joint names against ``robot`` and build the run (a task config's: the task run)."""
        if task_config.is_task(self):
            return task_config.build(self, robot, plant)
        n = robot.nv
        init = self.section("initial")
        params = self.parameters(n)
        reference = self.reference(robot)
        # without initial.q / initial.u: a few tenths off the reference at t = 0, at rest
        x_def, u_def = default_initial(robot, reference(0.0).q)
        x0 = self._vector(init["q"], "initial.q", n, robot, unit="[rad or m]") if "q" in init else x_def
        u0 = self._vector(init["u"], "initial.u", n, robot, unit="[rad/s or m/s]") if "u" in init else u_def
        q0 = robot.configuration(x0)
        if "q" in init:
            lo, hi = robot.position_bounds()
            for name, x, a, b in zip(robot.joint_names, x0, lo, hi, strict=True):
                if not a - 1e-12 <= x <= b + 1e-12:
                    warnings.warn(f"{self.file}: initial.q: joint {name!r} starts at {x:.6g}, outside its URDF "
                                  f"limits [{a:.6g}, {b:.6g}] (the law does not enforce limits)", ConfigWarning,
                                  stacklevel=2)  # fmt: skip
        watchdog = self.watchdog()
        kind = self.controller_type
        try:
            if kind == "gid":
                controller = GIDController(robot, reference, params, watchdog=watchdog)
            else:
                kp, kd = default_gains(kind, robot, params.a1, params.a2, q0)
                c = self.section("controller")
                unit = "[1/s^2]" if kind == "computed_torque" else "[N m/rad or N/m]"
                kp = np.array(self._per_joint(c["kp"], "controller.kp", robot, unit)) if "kp" in c else kp
                unit = "[1/s]" if kind == "computed_torque" else "[N m s/rad or N s/m]"
                kd = np.array(self._per_joint(c["kd"], "controller.kd", robot, unit)) if "kd" in c else kd
                cls = ComputedTorqueController if kind == "computed_torque" else PDGravityController
                controller = cls(robot, reference, kp, kd, watchdog)
        except ParameterError as exc:
            raise self.error("controller", str(exc)) from None
        opt = self.options()
        controller = compensation_config.wrap(controller, self.compensation(opt), params.a1, params.a2)
        spec, continuous_plant = self.plant_parts(robot, plant)
        return Run(controller, q0, np.array(u0), opt, continuous_plant, spec, self.loop_options(robot),
                   locked_joints=self.locked_joints, plant_base=plant)  # fmt: skip

    def plant_parts(self, robot: RobotModel, plant: RobotModel | None) -> tuple[PlantSpec, RobotModel | None]:
        """The plant's spec (its links checked against the plant's model) and the continuous mode's plant model."""
        spec = self.plant_spec(robot)
        base = plant if plant is not None else robot
        from ..sim.plants import link_names, perturbed_model

        for key, part in (("plant.payload.link", spec.payload), ("plant.push.link", spec.push)):
            if part is not None and part.link not in link_names(base):
                raise self.error(key, f"a link of {base.source} ({', '.join(link_names(base))})", part.link)
        perturbed = spec.mass_scale != 1.0 or spec.payload is not None or spec.com_shift
        return spec, (perturbed_model(base, spec) if perturbed else plant)

    def compensation(self, opt: SimulationOptions | None = None) -> compensation_config.CompensationSpec:
        """controller.compensation and its gains (:mod:`gid_pin.config.compensation`)."""
        opt = opt or self.options()
        cache = self.__dict__.setdefault("_compensation", {})  # parsed once per mode: its warning is said once
        if opt.mode not in cache:
            cache[opt.mode] = compensation_config.parse(self, opt.mode == "sampled")
        return cache[opt.mode]

    def watchdog(self) -> Watchdog:
        """The watchdog of step() from controller.watchdog_force_factor / watchdog_error_bound (inf disables)."""
        c = self.section("controller")
        kw = {}
        for name, key in (("force_factor", "watchdog_force_factor"), ("error_bound", "watchdog_error_bound")):
            if key in c:
                v = c[key]
                if isinstance(v, str) and v.strip() in ("inf", ".inf"):
                    kw[name] = math.inf
                elif isinstance(v, float) and math.isinf(v) and v > 0:
                    kw[name] = math.inf
                else:
                    kw[name] = self._number(v, f"controller.{key}", positive=True)
        return Watchdog(**kw)


def load_model(urdf: str | Path, cfg: Config) -> RobotModel:
    """The URDF loaded with the config's locked joints and gravity (a bad locked joint names the config's key)."""
    from ..dynamics.model import load_urdf
    from ..errors import JointNotFound

    try:
        return load_urdf(urdf, cfg.locked_joints, cfg.gravity, package_dirs=cfg.package_dirs,
                         nonphysical_inertia=cfg.nonphysical_inertia)  # fmt: skip
    except JointNotFound as exc:
        raise cfg.error("robot.locked_joints", f"joints of {urdf} ({', '.join(exc.valid)})", exc.name,
                        did_you_mean(exc.name, exc.valid)) from None  # fmt: skip
    except ParameterError as exc:
        if exc.key is None or not exc.key.startswith("package_dirs"):
            raise
        raise cfg.error(f"robot.{exc.key}", exc.expected or "", exc.got) from None


def apply_overrides(data: Any, overrides: list[str], file: str, given: dict[str, str] | None = None) -> dict[str, Any]:
    """Apply ``section.key=value`` overrides (value read as YAML, e.g. ``controller.Q=[[60,0],[0,60]]``).

    ``given``, when passed, receives each override's dotted key and text (so an error can name the --set it
    came from)."""
    if not isinstance(data, dict):
        return data
    for item in overrides:
        key, sep, text = item.partition("=")
        parts = key.strip().split(".")
        if not sep or len(parts) != 2 or not all(parts):
            raise ConfigError(file, f"--set {item}", "section.key=value, e.g. controller.nullspace_gain=literal")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            raise ConfigError(file, key, "a YAML value after '='", text) from None
        section = data.setdefault(parts[0], {})
        if section is None:
            section = data[parts[0]] = {}
        if not isinstance(section, dict):
            raise ConfigError(file, parts[0], "a mapping of keys", section)
        section[parts[1]] = value
        if given is not None:
            given[f"{parts[0].strip()}.{parts[1].strip()}"] = item.strip()
    return data


class _Loader(yaml.SafeLoader):
    """yaml's SafeLoader that refuses duplicate keys and documents that expand past MAX_YAML_NODES."""

    def construct_mapping(self, node, deep=False):
        seen: dict[object, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.setdefault(key, key_node.start_mark.line + 1)
            except TypeError:  # an unhashable key: yaml's own error follows
                continue
            if first != key_node.start_mark.line + 1:
                raise _DuplicateKey(key, first, key_node.start_mark.line + 1)
        return super().construct_mapping(node, deep)

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None and _expanded_size(node) > MAX_YAML_NODES:
            raise _TooLarge()
        return node


class _DuplicateKey(Exception):
    def __init__(self, key, first, line):
        self.key, self.first, self.line = key, first, line


class _TooLarge(Exception):
    pass


def _expanded_size(node) -> int:
    """Nodes of a composed YAML graph, an alias counted at each use (memoised, so this is linear)."""
    memo: dict[int, int] = {}

    def size(n) -> int:
        key = id(n)
        if key not in memo:
            memo[key] = MAX_YAML_NODES + 1  # a cycle counts as too large
            if isinstance(n, yaml.MappingNode):
                total = 1 + sum(size(k) + size(v) for k, v in n.value)
            elif isinstance(n, yaml.SequenceNode):
                total = 1 + sum(size(v) for v in n.value)
            else:
                total = 1
            memo[key] = min(total, MAX_YAML_NODES + 1)
        return memo[key]

    return size(node)


def read_yaml(path: Path) -> Any:
    """A YAML file's data; the errors name the file and the line, never its content."""
    try:
        size = path.stat().st_size
        if size > MAX_CONFIG_BYTES:
            raise ConfigError(str(path), "", f"a config of at most {MAX_CONFIG_BYTES} bytes (limits.MAX_CONFIG_BYTES)",
                              f"{size} bytes")  # fmt: skip
        text = path.read_text()
    except UnicodeDecodeError:
        raise ConfigError(str(path), "", "a UTF-8 text file") from None
    except OSError as exc:
        raise ConfigError(str(path), "", f"a readable YAML file ({exc.strerror})") from None
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader
    except _DuplicateKey as exc:
        raise ConfigError(str(path), str(exc.key) if len(str(exc.key)) <= 40 else "",
                          f"each key once (line {exc.line} repeats the key of line {exc.first})") from None  # fmt: skip
    except _TooLarge:
        raise ConfigError(str(path), "", f"a config of at most {MAX_YAML_NODES} YAML nodes, aliases counted at each "
                          "use (limits.MAX_YAML_NODES)") from None  # fmt: skip
    except RecursionError:
        raise ConfigError(str(path), "", "YAML nested less deeply") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(str(path), "", f"valid YAML (a parse error{where})") from None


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


def from_mapping(data: dict[str, Any], name: str = "config") -> Config:
    """A config from an in-memory mapping (library use), validated like a file."""
    cfg = Config(data, "<config>", name)
    cfg.validate_structure()
    return cfg


__all__ = ["Config", "Run", "SCHEMA", "apply_overrides", "from_mapping", "load_config", "load_model"]
