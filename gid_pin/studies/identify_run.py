"""``gid-sim identify``'s procedure, for the CLI and for a study: the config's controller tracks one excitation on the
config's plant (identification), then another (held out); the fit of :mod:`gid_pin.studies.identify` on the first,
its validation on the second.

:func:`identify` returns the fit and what identified.yaml records of where it came from; :func:`identified_text`
is that file's text.  ``gid-sim identify`` writes it; ``gid-sim robustness --identify`` identifies each case's
plant this way and gives the case's controllers the file (``robot.identified``).

The logs are what a sensor gives: where the config's loop has sensor noise (``loop.noise_q``, ``loop.noise_u``),
the logged q and u carry noise of that size too (a draw of its own, seeded from ``loop.seed`` and the excitation's
seed), not the simulated plant's exact state; the acceleration ``auto`` is then ``savgol`` (a zero-phase
Savitzky-Golay derivative), and ``difference`` (exact for the held torque) on noise-free logs.

A task config (a ``task:`` section) identifies its arm too: its excitation is joint space, so the arm follows it
under computed torque at the config's bandwidth (a1, a2) with the config's compensation and model keys
(:func:`joint_space`); the task law and its peers cannot track a joint trajectory, and the file the fit writes is
the arm's, which the task config then names (``robot.identified``).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..config import compensation
from ..config.config import Config, load_config, load_model
from ..config.task import is_task
from ..dynamics.model import RobotModel
from ..reference.excitation import FourierExcitation
from ..sim.result import SimulationResult
from . import identify as idf
from .optimal_excitation import optimise as optimise_excitation
from .optimal_excitation import regressor_condition


class ExcitationStopped(idf.IdentificationError):
    """An excitation run that did not finish (it diverged, or the robot stopped it): not bad input, exit 1."""

    exit_code = 1


@dataclass(frozen=True)
class IdentifyOptions:
    """What ``gid-sim identify``'s options choose (its defaults)."""

    duration: float = 30.0  #: each excitation's length [s]
    seed: int = 0  #: the identification excitation's seed
    validation_seed: int = 1  #: the held-out excitation's seed
    harmonics: int = 5
    base_frequency: float = 0.1  #: [Hz]
    speed_fraction: float = 0.4  #: the largest joint speed, a fraction of the URDF's velocity limits
    optimise: bool = False  #: the identification excitation's coefficients optimised (Swevers et al. 1997)
    #: ``auto`` (``savgol`` on noisy logs, else ``difference``) or one of :data:`gid_pin.studies.identify.ACCELERATIONS`
    acceleration: str = "auto"
    inertial: str = "prior"  #: :data:`gid_pin.studies.identify.INERTIAL`


@dataclass
class IdentifyRun:
    """An identification: the fit (validated on the held-out run) and where it came from."""

    ident: idf.Identification
    robot: RobotModel
    excitation: FourierExcitation
    condition: float  #: cond(W_b) along the identification excitation
    wall_s: float
    meta: dict[str, Any] = field(default_factory=dict)  #: identified.yaml's ``source``


#: the controller keys of a task config its joint-space excitation keeps: the bandwidth, the compensation and the
#: controller's model (the rest are the task law's or its peers')
JOINT_SPACE_KEYS = ("a1", "a2", "watchdog_force_factor", "watchdog_error_bound", *compensation.KEYS)
#: the controller that runs a task config's excitation
TASK_EXCITATION_CONTROLLER = "computed_torque"


def joint_space(cfg: Config) -> str | None:
    """Make a task config the joint-space config of its arm for an excitation, in place: its ``task:`` section
    dropped, its controller :data:`TASK_EXCITATION_CONTROLLER` with the keys of :data:`JOINT_SPACE_KEYS`.  Returns
    the task controller it replaced (``None`` for a joint-space config, left as it is)."""
    if not is_task(cfg):
        return None
    del cfg.data["task"]
    given = cfg.data.get("controller") or {}
    replaced = str(given.get("type", "gid"))
    cfg.data["controller"] = {**{k: v for k, v in given.items() if k in JOINT_SPACE_KEYS},
                              "type": TASK_EXCITATION_CONTROLLER}  # fmt: skip
    return replaced


def excitation_run(urdf: str, config: str, overrides: list[str], opts: IdentifyOptions, seed: int, progress=None,
                   optimise: bool = False) -> tuple[Config, RobotModel, SimulationResult, FourierExcitation]:
    """The config's run with its reference the excitation of ``seed``, logged at every tick (a task config's under
    computed torque: :func:`joint_space`)."""
    cfg = load_config(config, [*overrides, "simulation.mode=sampled", f"simulation.duration={opts.duration}"])
    joint_space(cfg)
    rate = cfg.options().control_rate
    cfg.data.setdefault("simulation", {})["log_interval"] = 1.0 / rate
    cfg.data["reference"] = {"type": "excitation", "seed": seed, "harmonics": opts.harmonics,
                             "base_frequency": opts.base_frequency, "speed_fraction": opts.speed_fraction}
    cfg.cache.clear()
    cfg.validate_structure()
    robot = load_model(urdf, cfg)
    built = cfg.build(robot)
    if optimise:  # the draw's coefficients optimised (the self-collision check of the config's excitation kept)
        from ..config.reference import self_collision

        drawn = built.controller.reference
        opt = optimise_excitation(drawn, robot, collides=self_collision(robot, drawn.start)[0])
        cfg.data["reference"]["coefficients"] = {"a": opt.raw[0].tolist(), "b": opt.raw[1].tolist()}
        cfg.cache.clear()
        built = cfg.build(robot)
        ref = built.controller.reference
        ref.condition, ref.condition_start, ref.backtracked = opt.condition, opt.condition_start, opt.backtracked
    res = built.simulate(progress)
    if res.status != "ok":
        raise ExcitationStopped(f"the excitation of seed {seed} did not finish ({res.status} at t = "
                                      f"{res.final_time:.6g} s: {res.message}); the arm must follow it: a slower one "
                                      "(--speed-fraction), or a controller that tracks it")  # fmt: skip
    return cfg, robot, sensed(res, robot, cfg.loop_options(robot), seed), built.controller.reference


def sensed(res: SimulationResult, robot: RobotModel, loop, seed: int) -> SimulationResult:
    """The run as its sensors log it: q and u with the loop's sensor noise (``loop.noise_q``, ``loop.noise_u``; a
    draw seeded by ``loop.seed`` and the excitation's ``seed``); ``res`` itself where the loop has none."""
    if not loop.noisy:
        return res
    sq = np.broadcast_to(np.asarray(loop.noise_q, dtype=float), (robot.nv,))
    su = np.broadcast_to(np.asarray(loop.noise_u, dtype=float), (robot.nv,))
    rng = np.random.default_rng([loop.seed, seed, 1])
    dq = sq * rng.standard_normal((len(res.t), robot.nv))
    q = np.array([robot.integrate(qk, d) for qk, d in zip(res.q, dq, strict=True)])
    return dataclasses.replace(res, q=q, u=res.u + su * rng.standard_normal(res.u.shape))


def noisy(loop) -> bool:
    """Whether the loop's sensors have noise (:attr:`gid_pin.sim.imperfections.LoopOptions.noisy`)."""
    return loop.noisy


def identify(urdf: str, config: str, overrides: list[str], opts: IdentifyOptions = IdentifyOptions(),
             progress=None) -> IdentifyRun:  # fmt: skip
    """Identify the config's plant: the excitation of ``opts.seed`` fitted, the one of ``opts.validation_seed``
    predicted (``ident.validation``)."""
    start = time.perf_counter()
    task_controller = joint_space(load_config(config, overrides))  # None for a joint-space config
    cfg, robot, res, excitation = excitation_run(urdf, config, overrides, opts, opts.seed, progress, opts.optimise)
    log_noise = cfg.loop_options(robot).noisy
    if opts.acceleration == "auto":
        opts = dataclasses.replace(opts, acceleration="savgol" if log_noise else "difference")
    ident = idf.fit(res, robot, opts.acceleration, inertial=opts.inertial)
    _, _, held, _ = excitation_run(urdf, config, overrides, opts, opts.validation_seed, progress)
    idf.validate(ident, held, robot)
    wall = time.perf_counter() - start
    cond = excitation.condition if opts.optimise else regressor_condition(excitation, robot)
    plant = cfg.plant_spec(robot)
    lost = [int(r.plant["lost_ticks"]) for r in (res, held) if r.plant and "lost_ticks" in r.plant]
    meta = {"overrides": list(overrides), "duration_s": opts.duration, "seed": opts.seed,
            "validation_seed": opts.validation_seed, "plant": plant.engine, "mjcf": plant.mjcf, "wall_time_s": wall,
            "acceleration": opts.acceleration, "inertial": opts.inertial, "log_noise": log_noise,
            **({"lost_ticks": lost} if lost else {}),  # a robot's, per excitation: their pairs left out of the fit
            "excitation": {"controller": cfg.data["controller"].get("type", "gid"),
                           **({"task_controller": task_controller} if task_controller else {}),
                           "optimised": opts.optimise, "condition": cond, "self_collision": excitation.self_collision,
                           **({"condition_before": excitation.condition_start,
                               "backtracked": excitation.backtracked} if opts.optimise else {})}}  # fmt: skip
    return IdentifyRun(ident, robot, excitation, cond, wall, meta)


def identified_text(run: IdentifyRun, meta: dict[str, Any] | None = None) -> str:
    """identified.yaml's text: the fit, its validation and where it came from (``run.meta``, then ``meta``)."""
    return idf.yaml_text(run.ident, {**(meta or {}), **run.meta})


__all__ = ["ExcitationStopped", "IdentifyOptions", "IdentifyRun", "JOINT_SPACE_KEYS", "TASK_EXCITATION_CONTROLLER",
           "excitation_run",
           "identified_text", "identify", "joint_space", "noisy", "sensed"]  # fmt: skip
