"""Empirical domain of attraction: closed loops from initial velocity errors on shells of growing radius.

Each sample sets e_u(t0) = r d with d a random unit direction (deterministic seed), so
u(t0) = u_r(t0) + e_u(t0); optionally the initial position is offset and the plant's link
masses are scaled.  Each run is classified as ``converged`` (|e_q(T)| < tol at the horizon
T), ``not_converged`` or ``diverged``.

Runs are independent.  They go through an :class:`gid_pin.studies.executors.Executor` (a batch of
:class:`RunSpec` in, the :class:`RunOutcome` list back in order): this process, the local
cores, or a Dask cluster.  A spec carries its URDF and config as bytes
(:class:`gid_pin.studies.inputs.InputFiles`), so a worker on another machine needs none of the
submitter's files; a run that raises is classified ``failed``, with its message.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..config.config import load_config
from ..dynamics.model import RobotModel, load_urdf
from ..sim.continuous import simulate
from ..sim.options import SimulationOptions
from .executors import Executor, LocalPoolExecutor, SerialExecutor, guarded
from .inputs import InputFiles

CLASSES = ("converged", "not_converged", "diverged")
#: the class of a run that raised instead of finishing (counted apart from the three)
FAILED = "failed"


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
    files: InputFiles | None = field(default=None, repr=False)  #: the URDF and config bytes (else read urdf, config)

    def failed(self, message: str) -> RunOutcome:
        """The outcome of this run when it raised instead of finishing."""
        return RunOutcome(self.index, self.radius, FAILED, math.nan, math.nan, message)

    def inputs(self) -> tuple[str, str, list[str]]:
        """Paths of the URDF and config on this machine, and the overrides (the spec's, then the copies')."""
        if self.files is None:
            return self.urdf, self.config, list(self.overrides)
        urdf, config, extra = self.files.materialise()
        return urdf, config, [*self.overrides, *extra]


@dataclass(frozen=True)
class RunOutcome:
    index: int
    radius: float
    classification: str
    final_error_norm: float
    final_time: float
    message: str = ""


@functools.lru_cache(maxsize=8)
def _robot(urdf: str, locked: tuple, gravity: tuple | None, nonphysical_inertia: str) -> RobotModel:
    return load_urdf(urdf, dict(locked), gravity, nonphysical_inertia=nonphysical_inertia)


def scaled_plant(robot: RobotModel, scale: float) -> RobotModel:
    """A copy of ``robot`` whose link masses and rotational inertias are multiplied by ``scale``."""
    from ..sim.plants import PlantSpec, perturbed_model

    return perturbed_model(robot, PlantSpec(mass_scale=scale))


def run_spec(spec: RunSpec) -> RunOutcome:
    """Simulate one spec and classify it (the worker function; top level so it pickles)."""
    urdf, config, overrides = spec.inputs()
    cfg = load_config(config, overrides)
    gravity = tuple(cfg.gravity) if cfg.gravity is not None else None
    robot = _robot(urdf, tuple(sorted(cfg.locked_joints.items())), gravity, cfg.nonphysical_inertia)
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
    files: InputFiles | None = None,
) -> list[RunSpec]:
    """``samples`` specs per radius, deterministic in ``seed``.

    position_offset: each run's initial q is offset by a random vector of this norm [rad or m];
    mass_perturbation: each run's plant masses are scaled by 1 + U(-m, m);
    files: the bytes the runs load (:class:`gid_pin.studies.inputs.InputFiles`), default: read urdf and config.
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
                    files=files,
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
    fractions: dict[str, list[float]] = {c: [] for c in (*CLASSES, FAILED)}
    largest = None
    broken = False
    for r in radii:
        at = [o for o in outcomes if o.radius == r]
        for c in (*CLASSES, FAILED):
            fractions[c].append(sum(o.classification == c for o in at) / len(at))
        if not broken and fractions["converged"][-1] == 1.0:
            largest = r
        else:
            broken = True
    return SweepResult(radii, fractions, largest, list(outcomes), analytic)


def run_sweep(specs: Sequence[RunSpec], executor: Executor, analytic: float | None = None) -> SweepResult:
    """Every spec through ``executor``; a run that raises is a ``failed`` outcome, and the sweep goes on."""
    return summarize(executor.map(guarded(run_spec), list(specs)), analytic)


def plot(result: SweepResult, path) -> None:
    """PNG of the three classes' fractions against the radius, with the analytic |e_u_gamma|."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
    ax.plot(result.radii, result.fractions["converged"], "o-", label="converged")
    ax.plot(result.radii, result.fractions["not_converged"], "s-.", label="not converged")
    ax.plot(result.radii, result.fractions["diverged"], "x--", label="diverged")
    if any(result.fractions.get(FAILED, [])):
        ax.plot(result.radii, result.fractions[FAILED], "k^:", label="failed (raised)")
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


#: the executors live in gid_pin.studies.executors; these names stay importable from here
__all__ = ["CLASSES", "FAILED", "Executor", "LocalPoolExecutor", "RunOutcome", "RunSpec", "SerialExecutor",
           "SweepResult", "make_specs", "plot", "run_spec", "run_sweep", "summarize", "unit_directions"]  # fmt: skip
