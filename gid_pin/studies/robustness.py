"""The robustness matrix: controllers x cases of a sampled loop, side by side.

Every run is the config's own, in ``simulation.mode: sampled``, with ``--set`` overrides
for the case and the controller (``controller.type``, and ``controller.compensation`` for a label
such as ``computed_torque+none``), so any one cell of the matrix can be rerun with ``gid-sim`` and
the same ``--set`` keys.  The runs are independent and go through an
:class:`gid_pin.studies.executors.Executor` (this process, the local cores, or Dask); a cell
carries its URDF and config bytes, and a cell that raises is an unbounded outcome with its message.

The cases (:func:`cases`), all at 1 kHz but the rate cases: nominal at 1 kHz, 500 Hz and 2 kHz;
sensor noise sigma_q = 1e-4 rad, sigma_u = 1e-3 rad/s; plant masses x1.2 and x0.8; a 1 kg payload
at the last link, and the arm's rated payload there (``robot.rated_payload``); joint friction
(viscous 0.5 % and Coulomb 1 % of each joint's effort limit, per rad/s and in N m); the drives' rotor
inertia (armature, 2.5e-3 kg m^2 per N m of effort limit) and a dry friction of the FR3's size (1.3 % of
the effort limit, damping 0.25 %), which the URDF does not say; every body's centre of mass moved by 1 cm;
a 20 N push on the last link for 0.2 s at t = 5 s; the rated payload (or 1 kg) picked up at t = 10 s;
torque saturation at the URDF's effort limits; one tick of delay; and a realistic case of noise, masses
x1.2, the armature, the dry friction and one tick of delay together.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..config.config import load_config, load_model
from ..config.task import TASK_COMPENSATIONS, TASK_CONTROLLER_TYPES
from ..control.baselines import CONTROLLER_TYPES
from ..control.compensation import COMPENSATIONS
from ..errors import GIDError
from .inputs import InputFiles, materialise_text

#: the times at which |e_q| is reported [s]
REPORT_TIMES = (1.0, 5.0, 10.0, 20.0, 30.0)
#: the window at the end of a run over which RMS and max of |e_q| are taken [s]
TAIL = 10.0
#: the push case: a force [N] (world frame) on the last link, from PUSH_START for PUSH_DURATION [s]
PUSH_FORCE, PUSH_START, PUSH_DURATION = (20.0, 0.0, 0.0), 5.0, 0.2
#: the pick-up case's time [s]
PICKUP_AT = 10.0
#: the error below which a run counts as back on its reference after the push [rad or m]
RECOVERED = 1e-2
#: the friction case, per joint: viscous [N m s/rad] and Coulomb [N m] as fractions of the joint's effort limit
VISCOUS_FRACTION, COULOMB_FRACTION = 0.005, 0.01
#: the centre-of-mass case's shift [m]
COM_SHIFT = 0.01
#: the armature case: rotor inertia per joint [kg m^2] per N m of the joint's effort limit (the FR3 of franky-sim has
#: 0.195 kg m^2 at 87 N m, 0.074 at 12: 2.2e-3 and 6.2e-3)
ARMATURE_PER_EFFORT = 2.5e-3
#: the dry friction case, per joint: Coulomb [N m] and viscous [N m s/rad] as fractions of the effort limit (the FR3's
#: frictionloss 1.14 N m at 87 N m, 1.3 %; its damping 0.21, 0.25 %), and the Pinocchio plant's tanh velocity [rad/s]
#: (MuJoCo's frictionloss is a dry friction with stiction)
DRY_COULOMB_FRACTION, DRY_VISCOUS_FRACTION, DRY_VELOCITY = 0.013, 0.0025, 1e-3


@dataclass(frozen=True)
class Case:
    name: str
    description: str
    overrides: tuple[str, ...]  #: the case's arm and loop
    #: what happens during a run (the push, the pick-up): a run's overrides too, not the arm an identification sees
    events: tuple[str, ...] = ()

    @property
    def run_overrides(self) -> tuple[str, ...]:
        return (*self.overrides, *self.events)


def _flow(values) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"


def cases(payload_link: str, rated_payload: float | None = None,
          effort: Sequence[float] | None = None) -> list[Case]:  # fmt: skip
    """The matrix's cases; the payloads and the push go to ``payload_link``.

    ``rated_payload`` [kg] (robot.rated_payload): the rated-payload case, and the pick-up's mass (else 1 kg; without
    it the rated case is left out).  ``effort``: the URDF's effort limits, which size the friction case (left out,
    with the realistic case, where a joint has none).
    """
    r = "simulation.control_rate="
    out = [
        Case("nominal_1kHz", "nominal, 1 kHz", (r + "1000",)),
        Case("nominal_500Hz", "nominal, 500 Hz", (r + "500",)),
        Case("nominal_2kHz", "nominal, 2 kHz", (r + "2000",)),
        Case("noise", "sensor noise sigma_q 1e-4, sigma_u 1e-3",
             (r + "1000", "loop.noise_q=1e-4", "loop.noise_u=1e-3", "loop.seed=1")),  # fmt: skip
        Case("mass_x1.2", "plant masses x1.2", (r + "1000", "plant.mass_scale=1.2")),
        Case("mass_x0.8", "plant masses x0.8", (r + "1000", "plant.mass_scale=0.8")),
        Case("payload_1kg", f"1 kg payload at {payload_link}",
             (r + "1000", f"plant.payload={{link: {payload_link}, mass: 1.0}}")),  # fmt: skip
    ]
    if rated_payload is not None:
        out.append(Case("payload_rated", f"the rated {rated_payload:g} kg payload at {payload_link}",
                        (r + "1000", f"plant.payload={{link: {payload_link}, mass: {rated_payload:g}}}")))  # fmt: skip
    friction: tuple[str, ...] = ()
    armature: tuple[str, ...] = ()
    dry: tuple[str, ...] = ()
    if effort is not None and all(math.isfinite(e) for e in effort):
        e = np.asarray(effort, dtype=float)
        friction = (f"plant.viscous_friction={_flow(VISCOUS_FRACTION * e)}",
                    f"plant.coulomb_friction={_flow(COULOMB_FRACTION * e)}")  # fmt: skip
        out.append(Case("friction", "joint friction: viscous 0.5 %, Coulomb 1 % of the effort limits",
                        (r + "1000", *friction)))  # fmt: skip
        armature = (f"plant.armature={_flow(ARMATURE_PER_EFFORT * e)}",)
        out.append(Case("armature", f"rotor inertia {ARMATURE_PER_EFFORT:g} kg m^2 per N m of effort limit",
                        (r + "1000", *armature)))  # fmt: skip
        dry = (f"plant.viscous_friction={_flow(DRY_VISCOUS_FRACTION * e)}",
               f"plant.coulomb_friction={_flow(DRY_COULOMB_FRACTION * e)}", f"plant.coulomb_velocity={DRY_VELOCITY:g}")
        out.append(Case("dry_friction", "dry friction 1.3 % and damping 0.25 % of the effort limits (the FR3's)",
                        (r + "1000", *dry)))  # fmt: skip
    out.append(Case("com_shift", "every centre of mass moved 1 cm", (r + "1000", f"plant.com_shift={COM_SHIFT:g}")))
    push = f"{{link: {payload_link}, force: {_flow(PUSH_FORCE)}, start: {PUSH_START:g}, duration: {PUSH_DURATION:g}}}"
    out.append(Case("push", f"{PUSH_FORCE[0]:g} N push on {payload_link}, {PUSH_DURATION:g} s at {PUSH_START:g} s",
                    (r + "1000",), (f"plant.push={push}",)))  # fmt: skip
    mass = rated_payload if rated_payload is not None else 1.0
    out.append(Case("pickup", f"{mass:g} kg picked up at {PICKUP_AT:g} s",
                    (r + "1000",), (f"plant.payload={{link: {payload_link}, mass: {mass:g}, at: {PICKUP_AT:g}}}",)))
    out += [
        Case("saturation", "torque saturated at the effort limits", (r + "1000", "loop.saturation=true")),
        Case("delay_1", "one tick of delay", (r + "1000", "loop.delay=1")),
    ]
    if friction:
        out.append(Case("realistic", "noise, masses x1.2, armature, dry friction and one tick of delay",
                        (r + "1000", "loop.noise_q=1e-4", "loop.noise_u=1e-3", "loop.seed=1", "plant.mass_scale=1.2",
                         *armature, *dry, "loop.delay=1")))  # fmt: skip
    return out


CASE_NAMES = tuple(c.name for c in cases("link", 1.0, [1.0]))
#: the model-error cases (the issue "Model error"'s targets)
MODEL_ERROR_CASES = ("mass_x1.2", "mass_x0.8", "payload_1kg", "payload_rated", "friction", "armature", "dry_friction",
                     "com_shift", "pickup", "realistic")
#: the matrix's default controllers: ``TYPE`` runs the config's compensation, ``TYPE+NAME`` that one
DEFAULT_CONTROLLERS = ("gid", "gid+none", "computed_torque", "computed_torque+none", "pd_gravity")


#: a task config's (``task:``): the task-space GID beside its peers, each with the config's compensation, and the GID
#: and OSC without it (``task_qp`` and ``pink_gid`` where their extras are installed: :func:`default_controllers`)
DEFAULT_TASK_CONTROLLERS = ("gid", "gid+none", "operational_space", "operational_space+none", "cartesian_impedance",
                            "task_qp", "pink_gid")  # fmt: skip


def controller_labels(task: bool = False) -> tuple[str, ...]:
    """Every controller label the matrix accepts: each type, alone or with each compensation (a task config's
    types and compensations with ``task``)."""
    types, comps = (TASK_CONTROLLER_TYPES, TASK_COMPENSATIONS) if task else (CONTROLLER_TYPES, COMPENSATIONS)
    return tuple([*types, *(f"{t}+{c}" for t in types for c in comps)])


def default_controllers(task: bool = False) -> tuple[str, ...]:
    """The matrix's default controllers for a joint-space or a task config (``task_qp`` only with proxsuite,
    ``pink_gid`` only with pink)."""
    if not task:
        return DEFAULT_CONTROLLERS
    import importlib.util

    missing = [kind for kind, module in (("task_qp", "proxsuite"), ("pink_gid", "pink"))
               if importlib.util.find_spec(module) is None]  # fmt: skip
    return tuple(c for c in DEFAULT_TASK_CONTROLLERS if c.partition("+")[0] not in missing)


def label_overrides(label: str) -> list[str]:
    """The --set keys of a controller label (``computed_torque+none``: that type, with no compensation)."""
    kind, _, comp = label.partition("+")
    out = [f"controller.type={kind}"]
    if comp:
        out.append(f"controller.compensation={comp}")
    return out


@dataclass(frozen=True)
class RobustnessSpec:
    """One cell of the matrix; plain data, so it pickles to any worker."""

    index: int
    urdf: str
    config: str
    overrides: tuple[str, ...]  #: the user's --set, then the run's own
    controller: str
    case: str
    duration: float
    files: InputFiles | None = field(default=None, repr=False)  #: the URDF and config bytes (else read urdf, config)
    #: an identified.yaml's text the cell's controller takes (robot.identified: ``gid-sim robustness --identify``)
    identified: str | None = field(default=None, repr=False)

    def failed(self, message: str) -> RobustnessOutcome:
        """The outcome of this cell when it raised instead of finishing: not bounded, nothing measured."""
        return _nothing_ran(self, f"failed: {message}", [])

    def inputs(self) -> tuple[str, str, list[str]]:
        """Paths of the URDF and config on this machine, and the overrides (the spec's, then the copies')."""
        extra = [f"robot.identified={materialise_text('identified.yaml', self.identified)}"] if self.identified else []
        if self.files is None:
            return self.urdf, self.config, [*self.overrides, *extra]
        urdf, config, copies = self.files.materialise()
        return urdf, config, [*self.overrides, *copies, *extra]


def _nothing_ran(spec: RobustnessSpec, message: str, effort: list[float]) -> RobustnessOutcome:
    nan = [float("nan")] * len(effort)
    return RobustnessOutcome(spec.index, spec.controller, spec.case, False, 0.0, message, 0.0,
                             {f"{t:g}": None for t in REPORT_TIMES}, None, None, nan, nan, effort,
                             float("nan"), float("nan"), float("nan"), None)  # fmt: skip


@dataclass
class RobustnessOutcome:
    index: int
    controller: str
    case: str
    bounded: bool
    failure_time: float | None  #: when the run stopped [s], or None
    message: str  #: the cause of a failure ("" when bounded)
    final_time: float
    e_q_at: dict[str, float | None]  #: |e_q| at REPORT_TIMES ("1", "5", ...), None past the end
    tail_rms: float | None  #: RMS of |e_q| over the last TAIL seconds (None if the run failed)
    tail_max: float | None
    peak_force: list[float]  #: largest applied |F| per joint
    peak_command: list[float]  #: largest commanded |F| per joint (before saturation)
    effort_limit: list[float]  #: the URDF's effort limit per joint (inf: none)
    chatter: float  #: tick-to-tick RMS of |F_k+1 - F_k|
    step_time_mean_s: float
    step_time_p99_s: float
    #: the push case: how long after the push ended |e_q| was last above RECOVERED [s] (0: never; None: no push)
    recovery_s: float | None = None
    #: what the compensation estimated by the end of the run (the adaptive payload's mass), or None
    estimates: dict | None = None
    #: the verdict: the tail's largest error within simulation.tolerance (None: the run did not finish)
    on_track: bool | None = None
    worst: str | None = None  #: the joint or axis of the tail's largest error
    t: list[float] = field(default_factory=list, repr=False)  #: the |e_q| curve, subsampled
    e_q_norm: list[float] = field(default_factory=list, repr=False)


def run_cell(spec: RobustnessSpec) -> RobustnessOutcome:
    """Simulate one cell (the worker function; top level so it pickles)."""
    urdf, config, overrides = spec.inputs()
    overrides = [*overrides, *label_overrides(spec.controller), f"simulation.duration={spec.duration}"]
    cfg = load_config(config, overrides)
    robot = load_model(urdf, cfg)
    run = cfg.build(robot, load_model(str(cfg.plant_urdf), cfg) if cfg.plant_urdf is not None else None)
    try:
        res = run.simulate()
    except GIDError as exc:
        res = None
        message = str(exc)
    effort = robot.effort_limits().tolist()
    if res is None:  # the plant could not be built: nothing ran
        return _nothing_ran(spec, message, effort)
    e = res.error_norm
    bounded = res.status == "ok"
    e_at = {f"{t:g}": (res.error_norm_at(t) if t <= res.final_time + 1e-9 else None) for t in REPORT_TIMES}
    tail = res.t >= res.final_time - TAIL - 1e-9
    st = res.loop_stats
    every = max(1, len(res.t) // 600)
    recovery = None
    push = run.plant_spec.push
    if push is not None and bounded and push.start + push.duration <= res.final_time:  # a push that came
        end = push.start + push.duration
        window = (res.t >= push.start) & (res.t <= end + 5.0)
        above = res.t[window & (e >= RECOVERED)]
        recovery = max(0.0, float(above[-1]) - end) if above.size else 0.0
    verdict = res.verdict(run.options.tolerance)
    return RobustnessOutcome(
        index=spec.index, controller=spec.controller, case=spec.case, bounded=bounded,
        failure_time=None if bounded else res.final_time, message="" if bounded else res.message,
        final_time=res.final_time, e_q_at=e_at,
        tail_rms=float(np.sqrt(np.mean(e[tail] ** 2))) if bounded else None,
        tail_max=float(np.max(e[tail])) if bounded else None,
        peak_force=np.max(np.abs(res.F), axis=0).tolist(), peak_command=st.peak_command.tolist(),
        effort_limit=effort, chatter=st.chatter, step_time_mean_s=st.step_time_mean_s,
        step_time_p99_s=st.step_time_p99_s, recovery_s=recovery,
        estimates=(run.controller.report() or None) if hasattr(run.controller, "report") else None,
        t=res.t[::every].tolist(),
        e_q_norm=e[::every].tolist(),
        on_track=verdict.within if bounded else None, worst=verdict.worst if bounded else None,
    )  # fmt: skip


def make_specs(urdf: str, config: str, payload_link: str, duration: float, engine: str | None = None,
               controllers: Sequence[str] = DEFAULT_CONTROLLERS, case_names: Sequence[str] | None = None,
               overrides: Sequence[str] = (), files: InputFiles | None = None, rated_payload: float | None = None,
               effort: Sequence[float] | None = None) -> list[RobustnessSpec]:  # fmt: skip
    """The cells: every controller (a label of :func:`controller_labels`) in every case, in the sampled mode
    (engine: plant.engine, if given).

    files: the bytes the cells load (:class:`gid_pin.studies.inputs.InputFiles`), default: read urdf and config.
    rated_payload, effort: what sizes the rated-payload, pick-up and friction cases (:func:`cases`).
    """
    base = [*overrides, "simulation.mode=sampled"]
    if engine is not None:
        base.append(f"plant.engine={engine}")
    chosen = [c for c in cases(payload_link, rated_payload, effort) if case_names is None or c.name in case_names]
    specs = []
    for ctrl in controllers:
        for case in chosen:
            specs.append(RobustnessSpec(len(specs), urdf, config, tuple(base + list(case.run_overrides)), ctrl,
                                        case.name, float(duration), files))  # fmt: skip
    return specs


@dataclass
class RobustnessResult:
    robot: str
    engine: str
    duration: float
    outcomes: list[RobustnessOutcome]
    error: str = "e_q"  #: what the outcomes' errors are: ``e_q`` [rad, m], or a task config's ``e_x`` [m]
    #: ``--identify``: each identification's summary (its cases, held-out error, joints), else None
    identified: list[dict[str, Any]] | None = None

    def bounded_counts(self) -> dict[str, tuple[int, int]]:
        """Per controller: (bounded runs, runs)."""
        out: dict[str, tuple[int, int]] = {}
        for o in self.outcomes:
            b, n = out.get(o.controller, (0, 0))
            out[o.controller] = (b + int(o.bounded), n + 1)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RobustnessResult:
        """The result back from its robustness.json."""
        return cls(data["robot"], data["engine"], data["duration"], [RobustnessOutcome(**o) for o in data["outcomes"]],
                   data.get("error", "e_q"), data.get("identified"))  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        return {"robot": self.robot, "engine": self.engine, "duration": self.duration, "error": self.error,
                "report_times": list(REPORT_TIMES), "tail": TAIL,
                "bounded": {k: {"bounded": b, "runs": n} for k, (b, n) in self.bounded_counts().items()},
                "outcomes": [asdict(o) for o in self.outcomes],
                **({"identified": self.identified} if self.identified is not None else {})}  # fmt: skip


def failure_cause(message: str) -> str:
    """A few words on why a run stopped, from its message."""
    if "watchdog" in message:
        return "watchdog: F bound" if "|F|" in message else "watchdog: e_q bound"
    for key in ("runaway u_r", "runaway u", "non-finite"):
        if key in message:
            return key
    return message[:60]


def _g(x: float | None) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.2e}"


def markdown(result: RobustnessResult) -> str:
    """The matrix as a Markdown table: one row per run."""
    lines = [
        f"Robustness of {result.robot}: {result.duration:g} s per run, {result.engine} plant.",
        "",
        f"| controller | case | result | ‖{result.error}‖ 1 s | 5 s | 10 s | 20 s | 30 s | last 10 s RMS "
        "| last 10 s max "
        "| peak F / limit (worst joint) | chatter | back below 1e-2 after the push [s] | step() µs mean / p99 |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for o in result.outcomes:
        if not o.bounded:
            res = f"**failed at {o.failure_time:.3f} s** ({failure_cause(o.message)})"
        else:
            res = "bounded" if o.on_track is not False else f"bounded, **off-track** ({o.worst})"
        ratios = [f / lim for f, lim in zip(o.peak_force, o.effort_limit, strict=True) if math.isfinite(lim)]
        ratio = f"{max(ratios):.2f}" if ratios and all(math.isfinite(r) for r in ratios) else "-"
        at = " | ".join(_g(o.e_q_at.get(f"{t:g}")) for t in REPORT_TIMES)
        timing = f"{o.step_time_mean_s * 1e6:.0f} / {o.step_time_p99_s * 1e6:.0f}"
        recovery = "-" if o.recovery_s is None else f"{o.recovery_s:.2f}"
        lines.append(f"| {o.controller} | {o.case} | {res} | {at} | {_g(o.tail_rms)} | {_g(o.tail_max)} | {ratio} "
                     f"| {_g(o.chatter)} | {recovery} | {timing} |")  # fmt: skip
    lines.append("")
    counts = ", ".join(f"{k} {b}/{n}" for k, (b, n) in result.bounded_counts().items())
    lines.append(f"Bounded runs: {counts}.")
    off = [f"{o.controller} {o.case}" for o in result.outcomes if o.bounded and o.on_track is False]
    lines.append(f"Off-track (the tail past simulation.tolerance): {', '.join(off) if off else 'none'}.")
    if result.identified is not None:
        lines += ["", "Each case's arm identified first (--identify: gid-sim identify --consistent on the case's "
                  "plant, its file robot.identified of every controller of the case):", "",
                  "| cases | held-out torque error / RMS | wall [s] |", "|---|---|---|"]  # fmt: skip
        for i in result.identified:
            err = (f"{100 * i['held_out_relative_rms_error']:.3g} %" if i["identified"]
                   else f"**failed** ({i['message'][:80]})")  # fmt: skip
            lines.append(f"| {', '.join(i['cases'])} | {err} | {_g(i['wall_time_s'])} |")
    return "\n".join(lines) + "\n"


def plot(result: RobustnessResult, path) -> None:
    """PNG: |e_q|(t) per case on a log scale, one panel per controller, one legend for all of them.

    Each case has its own colour and line style, so cases whose curves coincide (the nominal ones,
    often) stay distinguishable; a cross marks where a run failed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    controllers = list(dict.fromkeys(o.controller for o in result.outcomes))
    ncol = min(3, len(controllers))
    nrow = math.ceil(len(controllers) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.0 * ncol, 3.9 * nrow + 0.9), sharey=True, squeeze=False)
    names = list(dict.fromkeys(o.case for o in result.outcomes))
    styles = ("-", "--", "-.", ":")
    look = {c: (f"C{i % 10}", styles[(i // 10 + i) % len(styles)]) for i, c in enumerate(names)}
    for k, ax in enumerate(axes.flat):
        if k >= len(controllers):
            ax.set_visible(False)
            continue
        ctrl = controllers[k]
        for o in (o for o in result.outcomes if o.controller == ctrl):
            e = np.maximum(np.asarray(o.e_q_norm, dtype=float), 1e-16)
            colour, style = look[o.case]
            ax.semilogy(o.t, e, color=colour, ls=style, lw=1.1, label=o.case)
            if not o.bounded and o.t:
                ax.plot(o.t[-1], e[-1], "x", color=colour, ms=8)
        ax.set_title(ctrl)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3, which="both")
    for row in axes:
        row[0].set_ylabel("|e_x| [m]" if result.error == "e_x" else "|e_q| [rad, m]")
    handles = [plt.Line2D([], [], color=look[c][0], ls=look[c][1], lw=1.4) for c in names]
    fig.legend(handles, names, loc="lower center", ncol=min(8, len(names)), fontsize=8, frameon=False)
    fig.suptitle(f"{result.robot}: sampled loop, {result.engine} plant (x: the run failed there)")
    fig.tight_layout(rect=(0, 0.09 if len(names) > 8 else 0.05, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ["CASE_NAMES", "Case", "DEFAULT_CONTROLLERS", "DEFAULT_TASK_CONTROLLERS", "MODEL_ERROR_CASES",
           "REPORT_TIMES", "RobustnessOutcome", "RobustnessResult", "RobustnessSpec", "TAIL", "cases",
           "controller_labels", "default_controllers", "failure_cause", "label_overrides", "make_specs", "markdown",
           "plot", "run_cell"]  # fmt: skip
