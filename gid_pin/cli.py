"""``gid-sim``: simulate the GID closed loop of a URDF arm from a YAML config.

    gid-sim --urdf urdf/rp.urdf --config configs/rp.yaml [--out DIR]
    gid-sim design --urdf ... --config ...     the design procedure of section 11 -> design.json
    gid-sim sweep --urdf ... --config ...      empirical domain of attraction -> sweep.json, sweep.png
    gid-sim robustness --urdf ... --config ... controllers x cases of the sampled loop -> robustness.json/.md/.png
    gid-sim robots                             the example-robot-data models usable with --robot NAME
    gid-sim view RUN_DIR [--html FILE]         play a finished run (also: gid-sim --view RUN_DIR)

--robot NAME (a model of example-robot-data) can stand for --urdf PATH everywhere.

Exit codes: 0 the run ended with status ok, 1 the simulation diverged (files are still
written, with status "diverged"), 2 bad input (one line on stderr, nothing written).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from pathlib import Path

from . import __version__
from .config import load_config, load_model
from .errors import ConfigError, GIDError
from .model import load_urdf
from .results import atomic_write, write_json, write_run


class _Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, stream=sys.stderr, width: int = 30):
        self.stream, self.width = stream, width
        self.enabled = hasattr(stream, "isatty") and stream.isatty()
        self.last = -1

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        pct = int(100 * min(max(fraction, 0.0), 1.0))
        if pct == self.last:
            return
        self.last = pct
        filled = self.width * pct // 100
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {pct:3d}%")
        if pct == 100:
            self.stream.write("\n")
        self.stream.flush()


def _robot_args(p: argparse.ArgumentParser, urdf_help: str = "URDF of the arm") -> None:
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--urdf", help=urdf_help)
    g.add_argument("--robot", metavar="NAME", help="a fixed-base model of example-robot-data (see: gid-sim robots)")


def _common(p: argparse.ArgumentParser) -> None:
    _robot_args(p)
    p.add_argument("--config", required=True, help="YAML config (see the README's config reference)")
    p.add_argument("--out", help="output directory (default runs/<config name>)")
    p.add_argument(
        "--set", action="append", default=[], metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)"
    )


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="gid-sim", description="Simulate the asymptotic GID tracking controller on a URDF arm."
    )
    _robot_args(p, "URDF of the arm (the controller's model, and the plant unless robot.plant_urdf is set)")
    p.add_argument("--config", required=True, help="YAML config (see the README's config reference)")
    p.add_argument("--out", help="output directory (default runs/<config name>)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a config key, e.g. --set controller.nullspace_gain=literal (repeatable)",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    _playback_args(p)
    p.add_argument("--view", action="store_true", help="serve meshcat on 127.0.0.1 and play the run in real time")
    p.add_argument("--version", action="version", version=f"gid_pin {__version__}")
    return p


def _playback_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--html", metavar="FILE", help="write a self-contained HTML playback (works offline from file://)")
    p.add_argument("--fps", type=float, default=30.0, help="playback frame rate [1/s] (default 30)")
    p.add_argument("--t-span", metavar="START,END", help="time span to play [s] (default: the whole run)")
    p.add_argument("--port", type=int, help="meshcat web port for --view (default: the first free one from 7000)")


def _t_span(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        raise GIDError(f"--t-span: expected START,END in seconds, e.g. 0,10, got {text!r}") from None
    return a, b


def _check_playback_args(args, out: Path | None = None) -> None:
    """Fail on bad --html/--fps/--t-span before any work is done."""
    _t_span(args.t_span)
    if not args.fps > 0:
        raise GIDError(f"--fps: expected a frame rate > 0, got {args.fps}")
    parent = Path(args.html).resolve().parent if args.html else None
    if parent is not None and not parent.is_dir() and (out is None or parent != out.resolve()):
        raise GIDError(f"--html {args.html}: expected a file in an existing directory (or in the --out directory)")
    if args.port is not None and not 0 < args.port < 65536:
        raise GIDError(f"--port: expected a TCP port 1..65535, got {args.port}")


def _playback(args, robot, t, q, q_r, out_lines: list[str]) -> None:
    """--html and --view for a run (q, q_r joint coordinates per logged row t)."""
    span = _t_span(args.t_span)
    if args.html:
        from .scene import export_html

        frames = export_html(robot, t, q, q_r, args.html, args.fps, span, title=f"gid_pin: {Path(robot.source).name}")
        out_lines.append(f"wrote             {args.html} ({len(frames.rows)} frames at {args.fps:g} fps)")
    if getattr(args, "view", False) or getattr(args, "serve", False):
        _serve(args, robot, t, q, q_r, span, out_lines)


def _serve(args, robot, t, q, q_r, span, out_lines) -> None:
    from .viewer import LoopbackServer, play

    for line in out_lines:
        print(line)
    out_lines.clear()
    server = LoopbackServer(args.port).__enter__()
    try:
        print(f"meshcat           {server.web_url} (listening on 127.0.0.1 only; --port P picks another port)")
        print("                  open it in a browser; the run plays when it connects. Ctrl-C stops.", flush=True)
        vis = server.visualizer()
        vis.wait()
        n = play(robot, t, q, q_r, vis, args.fps, span)
        print(f"played            {n} frames; replay from the viewer's Animations menu. Ctrl-C stops.", flush=True)
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print("stopped", flush=True)
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not interrupt the cleanup
        server.__exit__()
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _urdf(args: argparse.Namespace) -> str:
    """The URDF path of --urdf, or of the example-robot-data model named by --robot."""
    if getattr(args, "robot", None):
        from .robots import find_robot

        return str(find_robot(args.robot).urdf)
    return args.urdf


def _load(urdf, cfg):
    return load_model(urdf, cfg)


def run(args: argparse.Namespace) -> int:
    cfg = load_config(args.config, args.set)
    out = Path(args.out) if args.out else Path("runs") / cfg.name
    _check_playback_args(args, out)
    args.urdf = _urdf(args)
    robot = _load(args.urdf, cfg)
    plant = None
    if cfg.plant_urdf is not None:
        plant = _load(cfg.plant_urdf, cfg)
        if plant.joint_names != robot.joint_names:
            raise GIDError(
                f"{cfg.file}: robot.plant_urdf: expected the joints {robot.joint_names} of {args.urdf}, "
                f"got {plant.joint_names}"
            )
    spec = cfg.build(robot, plant)
    res = spec.simulate(progress=_Progress())
    summ = write_run(res, out, {"urdf": str(Path(args.urdf).resolve()), "config": str(Path(args.config).resolve()),
                                "overrides": list(args.set)})  # fmt: skip
    args.exit_code = 0 if res.status == "ok" else 1  # known before anything is printed (see main: a broken pipe)
    lines: list[str] = []
    if not args.no_plots:
        from .defaults import joint_kinds
        from .plots import write_plots

        paths = write_plots(res, out, joint_kinds(robot))
        lines.append(f"wrote             {', '.join(str(p) for p in paths)}")
    if not args.quiet or res.status != "ok":
        print(f"status            {summ['status']}" + (f" ({res.message})" if res.message else ""))
        print(
            f"final time        {summ['final_time']:.6g} s after {summ['steps']} steps "
            f"({summ['wall_time_s']:.1f} s wall)"
        )
        print(f"|e_q(T)|          {summ['final_error_norm']:.3e}")
        print(f"|u(T) - qd_r(T)|  {summ['final_velocity_error_norm']:.3e}")
        print(f"rms |e_q|         {summ['rms_error']:.3e}")
        forces = ", ".join(f"{j} {v:.4g}" for j, v in summ["max_abs_force"].items())
        print(f"max |F|           {forces}")
        if "loop" in summ:
            lp = summ["loop"]
            rate, engine = spec.options.control_rate, spec.plant_spec.engine
            print(f"sampled loop      {lp['ticks']} ticks at {rate:g} Hz, {engine} plant; "
                  f"step() {lp['step_time_mean_s'] * 1e6:.1f} us mean, chatter {lp['chatter']:.3g}")  # fmt: skip
        print(f"wrote             {out / 'trajectory.csv'}, {out / 'summary.json'}")
    _playback(args, robot, res.t, res.q, res.q_r, lines)
    if not args.quiet:
        for line in lines:
            print(line)
    if res.status != "ok":
        print(
            f"gid-sim: the simulation diverged: {res.message}; files hold the run up to t = {res.final_time:.6g} s",
            file=sys.stderr,
        )
        return 1
    return 0


def design_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="gid-sim design", description="The paper's design procedure (section 11): gamma, Q, domain of attraction."
    )
    _common(p)
    return p


def sweep_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="gid-sim sweep", description="Empirical domain of attraction: closed loops from e_u(t0) on shells."
    )
    _common(p)
    p.add_argument("--radii", default="0.25,0.5,1,1.5,2", help="comma-separated shell radii |e_u(t0)|")
    p.add_argument("--samples", type=int, default=8, help="samples per radius")
    p.add_argument("--horizon", type=float, help="simulated time per run [s] (default: the config's duration)")
    p.add_argument("--tol", type=float, default=1e-3, help="|e_q(horizon)| below this counts as converged")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--position-offset", type=float, default=0.0, help="random initial q offset of this norm")
    p.add_argument("--mass-perturbation", type=float, default=0.0, help="plant masses scaled by 1 + U(-m, m)")
    p.add_argument("--jobs", type=int, help="worker processes (default: one per core)")
    p.add_argument("--serial", action="store_true", help="run in this process, no pool")
    return p


def _positive_list(text: str, what: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        vals = []
    if not vals or any(not (v >= 0 and v < float("inf")) for v in vals):
        raise GIDError(f"{what}: expected comma-separated numbers >= 0, got {text!r}")
    return vals


def run_design(args: argparse.Namespace) -> int:
    from .design import design_report, format_report

    cfg = load_config(args.config, args.set)
    args.urdf = _urdf(args)
    robot = _load(args.urdf, cfg)
    spec = cfg.build(robot)
    report = design_report(spec.controller, spec.q0, spec.u0, spec.options.duration, **cfg.design_options(robot),
                           control_rate=spec.options.control_rate)  # fmt: skip
    out = Path(args.out) if args.out else Path("runs") / cfg.name
    out.mkdir(parents=True, exist_ok=True)
    data = {"urdf": str(args.urdf), "config": str(args.config), "joints": robot.joint_names, **report.to_dict()}
    write_json(out / "design.json", data)
    print(format_report(report, robot.joint_names))
    print(f"wrote   {out / 'design.json'}")
    return 0


def run_sweep_command(args: argparse.Namespace) -> int:
    from .design import design_report
    from .sweep import LocalPoolExecutor, SerialExecutor, make_specs, plot, run_sweep

    radii = _positive_list(args.radii, "--radii")
    if args.samples < 1:
        raise GIDError(f"--samples: expected an integer >= 1, got {args.samples}")
    cfg = load_config(args.config, args.set)
    args.urdf = _urdf(args)
    robot = _load(args.urdf, cfg)
    spec = cfg.build(robot)
    horizon = args.horizon if args.horizon is not None else spec.options.duration
    if not horizon > 0:
        raise GIDError(f"--horizon: expected a time > 0 [s], got {horizon}")
    # the analytic estimate uses the same admissible set as `gid-sim design` (the config's duration)
    design = design_report(spec.controller, spec.q0, spec.u0, spec.options.duration, **cfg.design_options(robot))
    analytic = design.e_u_gamma_norm
    specs = make_specs(
        str(Path(args.urdf).resolve()), str(Path(args.config).resolve()), robot.nv, radii, args.samples, horizon,
        args.tol, args.seed, args.set, args.position_offset, args.mass_perturbation,
    )  # fmt: skip
    progress = _Progress()
    executor = SerialExecutor(progress) if args.serial else LocalPoolExecutor(args.jobs, progress)
    result = run_sweep(specs, executor, analytic)
    out = Path(args.out) if args.out else Path("runs") / cfg.name
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "sweep.json", {"urdf": str(args.urdf), "config": str(args.config), "horizon": horizon,
                                     "tol": args.tol, "seed": args.seed, "samples": args.samples,
                                     **result.to_dict()})  # fmt: skip
    plot(result, out / "sweep.png")
    print("radius   converged  not_converged  diverged")
    for k, r in enumerate(result.radii):
        f = {c: result.fractions[c][k] for c in result.fractions}
        print(f"{r:<8g} {f['converged']:9.2f}  {f['not_converged']:13.2f}  {f['diverged']:8.2f}")
    largest = result.largest_all_converged_radius
    print(f"largest radius with every sample converged: {largest if largest is not None else 'none'}")
    print(f"analytic |e_u_gamma| of (85): {analytic:.4g}")
    print(f"wrote   {out / 'sweep.json'}, {out / 'sweep.png'}")
    return 0


def robustness_parser() -> argparse.ArgumentParser:
    from .baselines import CONTROLLER_TYPES
    from .robustness import CASE_NAMES

    p = argparse.ArgumentParser(
        prog="gid-sim robustness",
        description="Controllers x cases of the sampled loop (rates, noise, model error, payload, saturation, delay).",
    )
    _common(p)
    p.add_argument("--duration", type=float, default=30.0, help="simulated time per run [s] (default 30)")
    p.add_argument("--engine", choices=("pinocchio", "mujoco"), help="the plant (default: the config's plant.engine)")
    p.add_argument("--controllers", default=",".join(CONTROLLER_TYPES), help="comma-separated controller.type values")
    p.add_argument("--cases", default=",".join(CASE_NAMES), help="comma-separated case names")
    p.add_argument("--jobs", type=int, help="worker processes (default: one per core)")
    p.add_argument("--serial", action="store_true", help="run in this process, no pool")
    return p


def _names(text: str, allowed: tuple[str, ...], what: str) -> list[str]:
    names = [x.strip() for x in text.split(",") if x.strip()]
    bad = [x for x in names if x not in allowed]
    if not names or bad:
        raise GIDError(f"{what}: expected comma-separated names from {', '.join(allowed)}, got {text!r}")
    return names


def run_robustness(args: argparse.Namespace) -> int:
    from .baselines import CONTROLLER_TYPES
    from .plants import last_link
    from .robustness import CASE_NAMES, RobustnessResult, make_specs, markdown, plot, run_cell
    from .sweep import LocalPoolExecutor, SerialExecutor

    if not (args.duration > 0 and args.duration < float("inf")):
        raise GIDError(f"--duration: expected a time > 0 [s], got {args.duration}")
    if args.jobs is not None and args.jobs < 1:
        raise GIDError(f"--jobs: expected an integer >= 1, got {args.jobs}")
    controllers = _names(args.controllers, CONTROLLER_TYPES, "--controllers")
    case_names = _names(args.cases, CASE_NAMES, "--cases")
    cfg = load_config(args.config, [*args.set, "simulation.mode=sampled"])
    args.urdf = _urdf(args)
    robot = _load(args.urdf, cfg)
    engine = args.engine or cfg.plant_spec(robot).engine
    # everything a run needs is checked here once, before any run starts
    cfg = load_config(args.config, [*args.set, "simulation.mode=sampled", f"plant.engine={engine}"])
    spec = cfg.build(robot)
    spec.make_plant()
    specs = make_specs(str(Path(args.urdf).resolve()), str(Path(args.config).resolve()), last_link(robot),
                       args.duration, engine, controllers, case_names, args.set)  # fmt: skip
    progress = _Progress()
    executor = SerialExecutor(progress) if args.serial else LocalPoolExecutor(args.jobs, progress)
    outcomes = executor.map(run_cell, specs)
    result = RobustnessResult(Path(args.urdf).stem, engine, args.duration, outcomes)
    out = Path(args.out) if args.out else Path("runs") / f"{cfg.name}_robustness"
    out.mkdir(parents=True, exist_ok=True)
    table = markdown(result)
    write_json(out / "robustness.json", {"urdf": str(args.urdf), "config": str(args.config),
                                          "overrides": list(args.set), **result.to_dict()})  # fmt: skip
    atomic_write(out / "robustness.md", table)
    plot(result, out / "robustness.png")
    print(table, end="")
    for o in outcomes:
        if not o.bounded:
            print(f"failed: {o.controller} {o.case} at t = {o.failure_time:.6g} s: {o.message}")
    print(f"wrote   {out / 'robustness.json'}, {out / 'robustness.md'}, {out / 'robustness.png'}")
    return 0


def view_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="gid-sim view", description="Play a finished run directory: live in meshcat, or into an HTML file."
    )
    p.add_argument("run_dir", help="a directory written by gid-sim (trajectory.csv, summary.json)")
    _playback_args(p)
    return p


def run_view(args: argparse.Namespace) -> int:
    from .results import read_run

    _check_playback_args(args)
    run_dir = Path(args.run_dir)
    summ, header, data = read_run(run_dir)
    try:
        cfg = load_config(summ["config"], summ.get("overrides", []))
    except ConfigError as exc:
        raise GIDError(f"{run_dir / 'summary.json'}: config: {exc}") from None
    robot = _load(summ["urdf"], cfg)
    cols = {name: i for i, name in enumerate(header)}
    try:
        q = data[:, [cols[f"q[{j}]"] for j in robot.joint_names]]
        q_r = data[:, [cols[f"q_r[{j}]"] for j in robot.joint_names]]
    except KeyError as exc:
        raise GIDError(f"{run_dir / 'trajectory.csv'}: expected a column {exc.args[0]} for {summ['urdf']}") from None
    args.serve = not args.html
    lines: list[str] = []
    _playback(args, robot, data[:, cols["t"]], q, q_r, lines)
    for line in lines:
        print(line)
    return 0


def robots_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="gid-sim robots", description="The fixed-base models of example-robot-data, and whether each loads."
    )
    p.add_argument("--names", action="store_true", help="print only the names, one a line")
    return p


def run_robots(args: argparse.Namespace) -> int:
    from .robots import find_robot, robot_names

    names = robot_names()
    if args.names:
        print("\n".join(names))
        return 0
    print(f"{'name':28s} {'nv':>3s}  status")
    for name in names:
        entry = find_robot(name)
        try:
            robot = load_urdf(entry.urdf)
            print(f"{name:28s} {robot.nv:3d}  loads")
        except GIDError as exc:
            why = str(exc).removeprefix(f"{entry.urdf}: ")
            print(f"{name:28s} {'-':>3s}  does not load as is: {why}")
    return 0


COMMANDS = {
    "design": (design_parser, run_design),
    "sweep": (sweep_parser, run_sweep_command),
    "robots": (robots_parser, run_robots),
    "view": (view_parser, run_view),
    "robustness": (robustness_parser, run_robustness),
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if len(argv) >= 2 and argv[0] == "--view" and Path(argv[1]).is_dir():  # gid-sim --view RUN_DIR
        argv = ["view", *argv[1:]]
    if argv and argv[0] in COMMANDS:
        make_parser, action = COMMANDS[argv[0]]
        args = make_parser().parse_args(argv[1:])
    else:
        args, action = build_parser().parse_args(argv), run
    try:
        return action(args)
    except GIDError as exc:
        print(f"gid-sim: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output was piped into e.g. `head`, which stopped reading
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - Python flushes stdout at exit
        return getattr(args, "exit_code", 1)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
