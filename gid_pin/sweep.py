"""Empirical domain of attraction: closed loops from initial velocity errors on shells of growing radius.

Each sample sets e_u(t0) = r d with d a random unit direction (deterministic seed), so
u(t0) = u_r(t0) + e_u(t0); optionally the initial position is offset and the plant's link
masses are scaled.  Each run is classified as ``converged`` (|e_q(T)| < tol at the horizon
T), ``not_converged`` or ``diverged``.

Runs are independent.  They go through a small :class:`Executor` interface (submit a
batch of :class:`RunSpec`, get the :class:`RunOutcome` list back in order); the default
runs them on the local cores in a process pool, :class:`SerialExecutor` runs them in
this process.  Another engine only has to implement ``map``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from typing import Any, Protocol

import numpy as np

from .config import load_config
from .model import RobotModel, load_urdf
from .simulate import SimulationOptions, simulate

CLASSES = ("converged", "not_converged", "diverged")


@dataclass(frozen=True)
class RunSpec:
    """One closed-loop run of a sweep; plain data, so it pickles to any worker."""

    index: int
    urdf: str
    config: str
    overrides: tuple[str, ...]
    radius: float  #: |e_u(t0)| [rad/s, m/s mixed]
    direction: tuple[float, ...]  #: unit vector of e_u(t0)
    q_offset: tuple[float, ...] | None  #: added to the config's initial q [rad or m]
    mass_scale: float  #: plant link masses and inertias times this
    horizon: float  #: simulated time [s]
    tol: float  #: |e_q(horizon)| below this counts as converged


@dataclass(frozen=True)
class RunOutcome:
    index: int
    radius: float
    classification: str
    final_error_norm: float
    final_time: float
    message: str = ""


class Executor(Protocol):
    """Runs a batch of specs; results come back in the order of the specs."""

    def map(self, fn: Callable[[RunSpec], RunOutcome], specs: Sequence[RunSpec]) -> list[RunOutcome]: ...


@dataclass
class SerialExecutor:
    """Runs every spec in this process, one after the other."""

    progress: Callable[[float], None] | None = None

    def map(self, fn, specs):
        out = []
        for k, s in enumerate(specs):
            out.append(fn(s))
            if self.progress:
                self.progress((k + 1) / len(specs))
        return out


@dataclass
class LocalPoolExecutor:
    """Runs specs in a pool of ``jobs`` local processes (default: one per core)."""

    jobs: int | None = None
    progress: Callable[[float], None] | None = None

    def map(self, fn, specs):
        import os

        jobs = self.jobs or os.cpu_count() or 1
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = [pool.submit(fn, s) for s in specs]
            out = []
            for k, f in enumerate(futures):
                out.append(f.result())
                if self.progress:
                    self.progress((k + 1) / len(specs))
        return out


@functools.lru_cache(maxsize=8)
def _robot(urdf: str, locked: tuple, gravity: tuple | None) -> RobotModel:
    return load_urdf(urdf, dict(locked), gravity)


def scaled_plant(robot: RobotModel, scale: float) -> RobotModel:
    """A copy of ``robot`` whose link masses and rotational inertias are multiplied by ``scale``."""
    from .plants import PlantSpec, perturbed_model

    return perturbed_model(robot, PlantSpec(mass_scale=scale))


def run_spec(spec: RunSpec) -> RunOutcome:
    """Simulate one spec and classify it (the worker function; top level so it pickles)."""
    cfg = load_config(spec.config, list(spec.overrides))
    gravity = tuple(cfg.gravity) if cfg.gravity is not None else None
    robot = _robot(spec.urdf, tuple(sorted(cfg.locked_joints.items())), gravity)
    run = cfg.build(robot)
    ctrl = run.controller
    u_r0 = ctrl.initial_reference_velocity(0.0)
    u0 = u_r0 + spec.radius * np.asarray(spec.direction)
    q0 = run.q0 if spec.q_offset is None else robot.integrate(run.q0, np.asarray(spec.q_offset))
    plant = None if spec.mass_scale == 1.0 else scaled_plant(robot, spec.mass_scale)
    dt = run.options.dt
    # log only the start and the end: a sweep needs the final error alone
    log_interval = spec.horizon if run.options.integrator == "adaptive" else dt * max(1, math.floor(spec.horizon / dt))
    opt = SimulationOptions(**{**asdict(run.options), "duration": spec.horizon, "log_interval": log_interval})
    res = simulate(ctrl, q0, u0, opt, plant=plant)
    err = float(res.e_q_norm[-1])
    if res.status != "ok":
        cls = "diverged"
    elif err < spec.tol:
        cls = "converged"
    else:
        cls = "not_converged"
    return RunOutcome(spec.index, spec.radius, cls, err, res.final_time, res.message)


def unit_directions(n: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` directions uniform on the unit sphere of R^n."""
    d = rng.normal(size=(count, n))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def make_specs(
    urdf: str,
    config: str,
    n: int,
    radii: Sequence[float],
    samples: int,
    horizon: float,
    tol: float = 1e-3,
    seed: int = 0,
    overrides: Sequence[str] = (),
    position_offset: float = 0.0,
    mass_perturbation: float = 0.0,
) -> list[RunSpec]:
    """``samples`` specs per radius, deterministic in ``seed``.

    position_offset: each run's initial q is offset by a random vector of this norm [rad or m];
    mass_perturbation: each run's plant masses are scaled by 1 + U(-m, m).
    """
    rng = np.random.default_rng(seed)
    specs = []
    for r in radii:
        dirs = unit_directions(n, samples, rng)
        offs = unit_directions(n, samples, rng) * position_offset
        scales = 1.0 + rng.uniform(-mass_perturbation, mass_perturbation, samples)
        for k in range(samples):
            specs.append(
                RunSpec(
                    index=len(specs),
                    urdf=str(urdf),
                    config=str(config),
                    overrides=tuple(overrides),
                    radius=float(r),
                    direction=tuple(float(x) for x in dirs[k]),
                    q_offset=tuple(float(x) for x in offs[k]) if position_offset > 0 else None,
                    mass_scale=float(scales[k]) if mass_perturbation > 0 else 1.0,
                    horizon=float(horizon),
                    tol=float(tol),
                )
            )
    return specs


@dataclass
class SweepResult:
    """Per radius: the fraction of each class; the largest radius at which every sample converged."""

    radii: list[float]
    fractions: dict[str, list[float]]
    largest_all_converged_radius: float | None
    outcomes: list[RunOutcome] = field(repr=False)
    analytic_e_u_gamma: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "radii": self.radii,
            "fractions": self.fractions,
            "largest_all_converged_radius": self.largest_all_converged_radius,
            "analytic_e_u_gamma": self.analytic_e_u_gamma,
            "outcomes": [asdict(o) for o in self.outcomes],
        }


def summarize(outcomes: Sequence[RunOutcome], analytic: float | None = None) -> SweepResult:
    radii = sorted({o.radius for o in outcomes})
    fractions: dict[str, list[float]] = {c: [] for c in CLASSES}
    largest = None
    broken = False
    for r in radii:
        at = [o for o in outcomes if o.radius == r]
        for c in CLASSES:
            fractions[c].append(sum(o.classification == c for o in at) / len(at))
        if not broken and fractions["converged"][-1] == 1.0:
            largest = r
        else:
            broken = True
    return SweepResult(radii, fractions, largest, list(outcomes), analytic)


def run_sweep(specs: Sequence[RunSpec], executor: Executor, analytic: float | None = None) -> SweepResult:
    return summarize(executor.map(run_spec, list(specs)), analytic)


def plot(result: SweepResult, path) -> None:
    """PNG of the three classes' fractions against the radius, with the analytic |e_u_gamma|."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
    ax.plot(result.radii, result.fractions["converged"], "o-", label="converged")
    ax.plot(result.radii, result.fractions["not_converged"], "s-.", label="not converged")
    ax.plot(result.radii, result.fractions["diverged"], "x--", label="diverged")
    if result.analytic_e_u_gamma is not None and math.isfinite(result.analytic_e_u_gamma):
        ax.axvline(result.analytic_e_u_gamma, color="k", ls=":", label="analytic |e_u_gamma| (85)")
    ax.set_xlabel("|e_u(t0)|")
    ax.set_ylabel("fraction of samples")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title("Empirical domain of attraction")
    ax.legend(loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
