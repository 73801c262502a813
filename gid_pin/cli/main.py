"""``gid-sim``: simulate the GID closed loop of a URDF arm from a YAML config.

    gid-sim --urdf urdf/rp.urdf --config configs/rp.yaml [--out DIR]
    gid-sim design --urdf ... --config ...     the design procedure of section 11 -> design.json
    gid-sim sweep --urdf ... --config ...      empirical domain of attraction -> sweep.json, sweep.png
    gid-sim robustness --urdf ... --config ... controllers x cases of the sampled loop -> robustness.json/.md/.png
    gid-sim robots                             the example-robot-data models usable with --robot NAME
    gid-sim view RUN_DIR [--html FILE]         play a finished run (also: gid-sim --view RUN_DIR)

--robot NAME (a model of example-robot-data) can stand for --urdf PATH everywhere.

Exit codes: 0 the run ended with status ok, 1 the simulation diverged (files are still
written, with status "diverged"), 2 bad input (one line on stderr, nothing written), 3 an
output cannot be written (one line; the previous run is untouched), 130 Ctrl-C and 143
SIGTERM (one line: the new run was already written whole, or nothing was half written).
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import socket
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from .. import __version__
from ..config.config import load_config, load_model
from ..config.task import is_task
from ..dynamics.model import load_urdf
from ..errors import ConfigError, GIDError
from ..limits import MAX_FRAMES, echo
from ..shipped import config_path, shipped_urdf
from ..sim.results import atomic_write, write_json, write_run
from ..viz.plots import PLOT_FILES
from ..viz.task_plots import TASK_PLOT_FILES
from .rundir import RunDir, WriteError, write_error

#: the files a run writes into its directory (a joint-space run's plots, or a task run's)
RUN_FILES = tuple(dict.fromkeys(("trajectory.csv", "summary.json", *PLOT_FILES, *TASK_PLOT_FILES)))


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that every cleanup runs (exit 143)."""


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors are one line and a hint, exit 2."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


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
    g.add_argument("--robot", metavar="NAME",
                   help="rp (the paper's arm, shipped) or a fixed-base model of example-robot-data "
                   "(see: gid-sim robots)")


def _common(p: argparse.ArgumentParser) -> None:
    _robot_args(p)
    p.add_argument("--config", required=True,
                   help="YAML config (see docs/config.md), or a shipped one by name: "
                   "rp, panda, ur5, default")
    p.add_argument("--out", help="output directory (default runs/<config name>, or runs/<config>-<URDF file name> "
                   "when the URDF file's name differs)")  # fmt: skip
    p.add_argument(
        "--set", action="append", default=[], metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)"
    )


EPILOG = """commands (gid-sim COMMAND --help, or gid-sim help COMMAND):
  (none)       simulate the closed loop -> trajectory.csv, summary.json, figures
  design       the design procedure of section 11 -> design.json
  sweep        empirical domain of attraction -> sweep.json, sweep.png
  robustness   controllers x cases of the sampled loop -> robustness.json/.md/.png
  robots       the example-robot-data models usable with --robot NAME
  view         play a finished run directory (live, or --html FILE)
  help         this text, or a command's

exit codes: 0 ok, 1 diverged (files written), 2 bad input, 3 cannot write, 130 Ctrl-C, 143 SIGTERM"""


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="gid-sim",
        description="Simulate the asymptotic GID tracking controller on a URDF arm.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _robot_args(p, "URDF of the arm (the controller's model, and the plant unless robot.plant_urdf is set)")
    p.add_argument("--config", required=True,
                   help="YAML config (see docs/config.md), or a shipped one by name: "
                   "rp, panda, ur5, default")
    p.add_argument("--out", help="output directory (default runs/<config name>, or runs/<config>-<URDF file name> "
                   "when the URDF file's name differs, e.g. runs/default-ur10_robot)")  # fmt: skip
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a config key, e.g. --set controller.nullspace_gain=literal (repeatable)",
    )
    p.add_argument("--force", action="store_true", help="replace a run directory that holds a run of another "
                   "URDF or config")  # fmt: skip
    _mesh_args(p)
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    _playback_args(p)
    p.add_argument("--view", action="store_true", help="serve meshcat on 127.0.0.1 and play the run in real time")
    p.add_argument("--version", action="version", version=f"gid_pin {__version__}")
    return p


def _mesh_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="a directory where package:// meshes resolve, and from which meshes may be read (repeatable; "
                   "also robot.package_dirs)")  # fmt: skip
    p.add_argument("--allow-mesh-outside", action="store_true", help="load meshes outside the URDF's and the "
                   "package directories (--html, --view)")  # fmt: skip


def _add_package_dirs(cfg, dirs: list[str]) -> None:
    """--package-dir DIR: checked here (an error names the flag), then added to the config's robot.package_dirs."""
    from ..dynamics.robots import too_wide

    absolute = []
    for d in dirs:
        p = Path(d).expanduser().resolve()
        if not p.is_dir():
            raise GIDError(f"--package-dir {echo(d, 200, path=True)}: expected an existing directory")
        if too_wide(p):
            raise GIDError(f"--package-dir {echo(d, 200, path=True)}: expected a package's directory, not / or a "
                           "top-level or home directory as a whole")  # fmt: skip
        absolute.append(str(p))
    if absolute:
        robot = cfg.data.get("robot") or {}
        robot["package_dirs"] = [*(robot.get("package_dirs") or []), *absolute]
        cfg.data["robot"] = robot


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
        raise GIDError(f"--t-span: expected START,END in seconds, e.g. 0,10, got {echo(text)}") from None
    if not (math.isfinite(a) and math.isfinite(b) and 0 <= a < b):
        raise GIDError(f"--t-span: expected finite times 0 <= START < END [s], got {echo(text)}")
    return a, b


def _check_playback_args(args, out: Path | None = None, duration: float | None = None) -> None:
    """Fail on bad --html/--fps/--t-span/--port before any work is done (``duration``: the run's, when known)."""
    span = _t_span(args.t_span)
    if not (math.isfinite(args.fps) and args.fps > 0):
        raise GIDError(f"--fps: expected a finite frame rate > 0 [1/s], got {args.fps}")
    if span is not None and duration is not None and span[1] > duration + 1e-9:
        raise GIDError(f"--t-span: expected END <= the run's duration {duration:g} s, got {echo(args.t_span)}")
    length = (span[1] - span[0]) if span is not None else duration
    playing = bool(args.html) or getattr(args, "view", False) or getattr(args, "serve", False)
    if playing and length is not None and length * args.fps + 1 > MAX_FRAMES:
        raise GIDError(f"--fps: at most {MAX_FRAMES} frames (limits.MAX_FRAMES): {length:g} s at {args.fps:g} fps "
                       f"is {int(length * args.fps) + 1}; lower --fps or shorten --t-span")  # fmt: skip
    if args.html:
        html = Path(args.html)
        if html.is_dir() or args.html.endswith(os.sep):
            raise GIDError(f"--html {args.html}: expected a file name, got a directory")
        parent = html.resolve().parent
        in_run = out is not None and parent == out.resolve()
        if not parent.is_dir() and not in_run:
            raise GIDError(f"--html {args.html}: expected a file in an existing directory (or in the --out directory)")
        if in_run and html.name in RUN_FILES:
            raise GIDError(f"--html {args.html}: expected a file that is not one of the run's own outputs "
                           f"({', '.join(RUN_FILES)})")  # fmt: skip
        if not in_run and not os.access(parent, os.W_OK):
            raise WriteError(f"cannot write {args.html}: {parent} is not writable")
    if args.port is not None:
        if not 0 < args.port < 65536:
            raise GIDError(f"--port: expected a TCP port 1..65535, got {args.port}")
        if getattr(args, "view", False) or getattr(args, "serve", False):
            with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
                try:
                    sock.bind(("127.0.0.1", args.port))
                except OSError as exc:
                    raise GIDError(f"--port {args.port}: expected a free port on 127.0.0.1 ({exc.strerror})") from None


def _check_meshes(args, robot) -> None:
    """With --html or --view, every mesh is found (and confined) before the simulation."""
    if args.html or getattr(args, "view", False) or getattr(args, "serve", False):
        from ..viz.scene import check_meshes

        robot.allow_mesh_outside = bool(getattr(args, "allow_mesh_outside", False))
        check_meshes(robot, robot.allow_mesh_outside)


def _playback(args, robot, t, q, q_r, out_lines: list[str], html_path: Path | None = None, task=None) -> None:
    """--html and --view for a run (q, q_r joint coordinates per logged row t; q_r None: no ghost); html_path: where
    to write --html; task: a task run's (x_r, x), drawn as its path and trace."""
    span = _t_span(args.t_span)
    if args.html:
        from ..viz.scene import export_html

        target = html_path or Path(args.html)
        try:
            frames = export_html(robot, t, q, q_r, target, args.fps, span, title=f"gid_pin: {Path(robot.source).name}",
                                 task=task)  # fmt: skip
        except OSError as exc:
            raise write_error(args.html, exc) from None
        out_lines.append(f"wrote             {args.html} ({len(frames.rows)} frames at {args.fps:g} fps)")
    if getattr(args, "view", False) or getattr(args, "serve", False):
        _serve(args, robot, t, q, q_r, span, out_lines, task)


def _serve(args, robot, t, q, q_r, span, out_lines, task=None) -> None:
    from ..viz.viewer import LoopbackServer, play

    for line in out_lines:
        print(line)
    out_lines.clear()
    server = LoopbackServer(args.port).__enter__()
    try:
        print(f"meshcat           {server.web_url} (listening on 127.0.0.1 only; --port P picks another port)")
        print("                  open it in a browser; the run plays when it connects. Ctrl-C stops.", flush=True)
        vis = server.visualizer()
        vis.wait()
        n = play(robot, t, q, q_r, vis, args.fps, span, task=task)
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
    """The URDF path of --urdf, or of the model named by --robot: a shipped one (``rp``) or example-robot-data's."""
    if getattr(args, "robot", None):
        from ..dynamics.robots import find_robot

        shipped = shipped_urdf(args.robot)
        return str(shipped) if shipped is not None else str(find_robot(args.robot).urdf)
    return args.urdf


def _load(urdf, cfg):
    return load_model(urdf, cfg)


def default_out(cfg, urdf: str, suffix: str = "") -> Path:
    """runs/<config name><suffix>, or runs/<config name>-<URDF name><suffix> when the URDF's name differs.

    So ``--urdf urdf/rp.urdf --config configs/rp.yaml`` writes runs/rp, and two robots run with
    configs/default.yaml write runs/default-ur10_robot and runs/default-z1, not over each other.
    """
    stem = Path(urdf).stem
    name = cfg.name if stem == cfg.name else f"{cfg.name}-{stem}"
    return Path("runs") / f"{name}{suffix}"


def _owner(args) -> dict[str, str]:
    """What a run directory's summary.json records as its URDF and config (compared by RunDir.check)."""
    return {"urdf": str(Path(args.urdf).resolve()), "config": str(Path(args.config).resolve())}


def run(args: argparse.Namespace) -> int:
    cfg = load_config(args.config, args.set)
    _add_package_dirs(cfg, args.package_dir)
    args.urdf = _urdf(args)
    out = Path(args.out) if args.out else default_out(cfg, args.urdf)
    opt = cfg.options()
    _check_playback_args(args, out, opt.duration)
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
    _check_meshes(args, robot)
    if is_task(cfg):
        from .task_run import run_task

        return run_task(args, cfg, robot, spec, out)
    html_in_run = bool(args.html) and Path(args.html).resolve().parent == out.resolve()
    # what this run writes into its directory (recorded in summary.json: the next run removes what it does not write)
    files = ["trajectory.csv", "summary.json", *([] if args.no_plots else PLOT_FILES)]
    files += [Path(args.html).name] if html_in_run else []
    with RunDir(out, _owner(args), args.force, own=RUN_FILES) as rundir:  # checked and created before the first step
        args.rundir = rundir
        compile_s = _warm_up(spec)
        res = spec.simulate(progress=_Progress())
        report = spec.controller.report() if hasattr(spec.controller, "report") else {}
        try:
            summ = write_run(res, rundir.path, {**_owner(args), "overrides": list(args.set),
                                                "compile_time_s": compile_s, "files": files,
                                                **({"compensation": report} if report else {})},
                             robot.effort_limits())  # fmt: skip
            lines: list[str] = []
            if not args.no_plots:
                from ..config.defaults import joint_kinds
                from ..viz.plots import write_plots

                write_plots(res, rundir.path, joint_kinds(robot), robot.effort_limits())
                lines.append(f"wrote             {', '.join(str(out / p) for p in PLOT_FILES)}")
        except OSError as exc:
            raise write_error(out, exc) from None
        if html_in_run:
            _playback(_without_view(args), robot, res.t, res.q, res.q_r, lines, rundir.file(Path(args.html).name))
        rundir.commit()
    args.exit_code = 0 if res.status == "ok" else 1  # known before anything is printed (see main: a broken pipe)
    if not args.quiet or res.status != "ok":
        print(f"status            {summ['status']}" + (f" ({res.message})" if res.message else ""))
        print(
            f"final time        {summ['final_time']:.6g} s after {summ['steps']} steps "
            f"({summ['wall_time_s']:.1f} s wall" + (f", plus {compile_s:.1f} s compiling the law once)"
                                                    if compile_s >= 0.05 else ")")
        )  # fmt: skip
        print(f"|e_q(T)|          {summ['final_error_norm']:.3e}" + (" (at the failure)" if res.status != "ok" else ""))
        print(f"|u(T) - qd_r(T)|  {summ['final_velocity_error_norm']:.3e}")
        print(f"rms |e_q|         {summ['rms_error']:.3e}")
        forces = ", ".join(f"{j} {v:.4g}" for j, v in summ["max_abs_force"].items())
        print(f"max |F|           {forces}")
        adaptive = summ.get("compensation", {}).get("adaptive")
        if adaptive:
            print(f"payload estimate  {adaptive['payload_mass_kg']:.4g} kg beyond the model at {adaptive['joint']}'s "
                  "body (controller.compensation: adaptive)")  # fmt: skip
        if summ["effort_exceeded"]:
            over = ", ".join(f"{j} {r * summ['effort_limit'][j]:.4g} > {summ['effort_limit'][j]:.4g} ({r:.2f} x)"
                             for j, r in summ["effort_exceeded"].items())  # fmt: skip
            print(f"WARNING           |F| exceeded the URDF's effort limit [N m or N]: {over}")
        if "loop" in summ:
            lp = summ["loop"]
            rate, engine = spec.options.control_rate, spec.plant_spec.engine
            print(f"sampled loop      {lp['ticks']} ticks at {rate:g} Hz, {engine} plant; "
                  f"step() {lp['step_time_mean_s'] * 1e6:.1f} us mean, chatter {lp['chatter']:.3g}")  # fmt: skip
        print(f"wrote             {out / 'trajectory.csv'}, {out / 'summary.json'}")
    if args.html and not html_in_run:
        _playback(_without_view(args), robot, res.t, res.q, res.q_r, lines)
    if not args.quiet:
        for line in lines:
            print(line)
        lines.clear()
    if args.view:
        _playback(_only_view(args), robot, res.t, res.q, res.q_r, lines)
    if res.status != "ok":
        print(
            f"gid-sim: the simulation diverged: {res.message}; files hold the run up to t = {res.final_time:.6g} s",
            file=sys.stderr,
        )
        return 1
    return 0


def _without_view(args):
    return argparse.Namespace(**{**vars(args), "view": False, "serve": False})


def _only_view(args):
    return argparse.Namespace(**{**vars(args), "html": None})


def _write(rundir: RunDir, out: Path, write) -> None:
    """Write a command's files into the staging directory, then swap it in (an OSError is exit 3)."""
    try:
        write()
    except OSError as exc:
        raise write_error(out, exc) from None
    rundir.commit()


def _warm_up(spec) -> float:
    """Compile the law's kernel once (numba, cached on disk after the first time) and return the seconds it took,
    so the run's wall time is the run's."""
    from ..control.controller import GIDController

    c = getattr(spec.controller, "inner", spec.controller)  # a compensation wraps the controller
    if not isinstance(c, GIDController):
        return 0.0
    start = time.perf_counter()
    try:
        c(0.0, spec.q0, spec.u0, c.initial_reference_velocity(0.0))
    except GIDError:
        pass  # the run itself reports it
    return time.perf_counter() - start


def design_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="gid-sim design", description="The paper's design procedure (section 11): gamma, Q, domain of attraction."
    )
    _common(p)
    return p


def sweep_parser() -> argparse.ArgumentParser:
    p = _Parser(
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
    _executor_args(p)
    return p


def _executor_args(p: argparse.ArgumentParser) -> None:
    from ..studies.executors import EXECUTORS

    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="where the runs go: local (a process pool, default), serial (this process), or dask "
                   "(a LocalCluster on 127.0.0.1, or --scheduler)")  # fmt: skip
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a Dask scheduler (with --executor dask)")
    p.add_argument("--jobs", type=int, help="worker processes of the local pool or LocalCluster (default: one per "
                   "core)")  # fmt: skip
    p.add_argument("--serial", action="store_true", help="the same as --executor serial")


def _executor(args, progress):
    from ..studies.executors import make_executor

    if args.jobs is not None and args.jobs < 1:
        raise GIDError(f"--jobs: expected an integer >= 1, got {args.jobs}")
    kind = "serial" if args.serial else args.executor
    if args.serial and args.executor not in ("local", "serial"):
        raise GIDError(f"--serial: contradicts --executor {args.executor}")
    return make_executor(kind, args.jobs, args.scheduler, progress)


def _positive_list(text: str, what: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        vals = []
    if not vals or any(not (v >= 0 and v < float("inf")) for v in vals):
        raise GIDError(f"{what}: expected comma-separated numbers >= 0, got {text!r}")
    return vals


def _joint_space_only(cfg, command: str) -> None:
    """``gid-sim design`` and ``sweep`` study the joint-space law: a task config is a one-line error."""
    if is_task(cfg):
        raise GIDError(f"{cfg.file}: {command} studies the joint-space law (section 11's design, the domain of "
                       "attraction in joint space); this is a task config (a task: section). Use gid-sim and "
                       "gid-sim robustness with it, or a joint-space config here")  # fmt: skip


def run_design(args: argparse.Namespace) -> int:
    from ..studies.design import design_report, format_report

    cfg = load_config(args.config, args.set)
    _joint_space_only(cfg, "gid-sim design")
    args.urdf = _urdf(args)
    robot = _load(args.urdf, cfg)
    spec = cfg.build(robot)
    out = Path(args.out) if args.out else default_out(cfg, args.urdf)
    with RunDir(out) as rundir:
        comp = cfg.compensation(spec.options)
        report = design_report(spec.controller, spec.q0, spec.u0, spec.options.duration, **cfg.design_options(robot),
                               control_rate=spec.options.control_rate, delay=spec.loop.delay,
                               observer_gain=comp.observer_gain if "observer" in comp.mechanisms else None)  # fmt: skip
        data = {"urdf": str(args.urdf), "config": str(args.config), "joints": robot.joint_names, **report.to_dict()}
        _write(rundir, out, lambda: write_json(rundir.file("design.json"), data))
    print(format_report(report, robot.joint_names))
    print(f"wrote   {out / 'design.json'}")
    return 0


def run_sweep_command(args: argparse.Namespace) -> int:
    from ..studies.design import design_report
    from ..studies.inputs import InputFiles
    from ..studies.sweep import make_specs, plot, run_sweep

    radii = _positive_list(args.radii, "--radii")
    if args.samples < 1:
        raise GIDError(f"--samples: expected an integer >= 1, got {args.samples}")
    executor = _executor(args, _Progress())
    cfg = load_config(args.config, args.set)
    _joint_space_only(cfg, "gid-sim sweep")
    args.urdf = _urdf(args)
    robot = _load(args.urdf, cfg)
    spec = cfg.build(robot)
    horizon = args.horizon if args.horizon is not None else spec.options.duration
    if not (math.isfinite(horizon) and horizon > 0):
        raise GIDError(f"--horizon: expected a finite time > 0 [s], got {horizon}")
    for name in ("tol", "position_offset", "mass_perturbation"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v >= 0) or (name == "tol" and v == 0):
            flag = "--" + name.replace("_", "-")
            raise GIDError(f"{flag}: expected a finite number {'> 0' if name == 'tol' else '>= 0'}, got {v}")
    if args.mass_perturbation >= 1:
        raise GIDError(f"--mass-perturbation: expected a number < 1 (masses scaled by 1 + U(-m, m)), got "
                       f"{args.mass_perturbation}")  # fmt: skip
    # the analytic estimate uses the same admissible set as `gid-sim design` (the config's duration)
    design = design_report(spec.controller, spec.q0, spec.u0, spec.options.duration, **cfg.design_options(robot))
    analytic = design.e_u_gamma_norm
    specs = make_specs(
        str(Path(args.urdf).resolve()), str(Path(args.config).resolve()), robot.nv, radii, args.samples, horizon,
        args.tol, args.seed, args.set, args.position_offset, args.mass_perturbation,
        InputFiles.read(args.urdf, args.config, cfg.plant_urdf),
    )  # fmt: skip
    out = Path(args.out) if args.out else default_out(cfg, args.urdf)
    with RunDir(out) as rundir:
        result = run_sweep(specs, executor, analytic)

        def write() -> None:
            write_json(rundir.file("sweep.json"), {"urdf": str(args.urdf), "config": str(args.config),
                       "horizon": horizon, "tol": args.tol, "seed": args.seed, "samples": args.samples,
                       **result.to_dict()})  # fmt: skip
            plot(result, rundir.file("sweep.png"))

        _write(rundir, out, write)
    failed = [o for o in result.outcomes if o.classification == "failed"]
    print("radius   converged  not_converged  diverged" + ("  failed" if failed else ""))
    for k, r in enumerate(result.radii):
        f = {c: result.fractions[c][k] for c in result.fractions}
        print(f"{r:<8g} {f['converged']:9.2f}  {f['not_converged']:13.2f}  {f['diverged']:8.2f}"
              + (f"  {f['failed']:6.2f}" if failed else ""))  # fmt: skip
    for o in failed:
        print(f"failed: run {o.index} at radius {o.radius:g}: {o.message}")
    largest = result.largest_all_converged_radius
    print(f"largest radius with every sample converged: {largest if largest is not None else 'none'}")
    print(f"analytic |e_u_gamma| of (85): {analytic:.4g}")
    print(f"wrote   {out / 'sweep.json'}, {out / 'sweep.png'}")
    return 0


def robustness_parser() -> argparse.ArgumentParser:
    from ..studies.robustness import CASE_NAMES, DEFAULT_CONTROLLERS, DEFAULT_TASK_CONTROLLERS

    p = _Parser(
        prog="gid-sim robustness",
        description="Controllers x cases of the sampled loop (rates, noise, model error, payload, saturation, delay).",
    )
    _common(p)
    p.add_argument("--duration", type=float, default=30.0, help="simulated time per run [s] (default 30)")
    p.add_argument("--engine", choices=("pinocchio", "mujoco"), help="the plant (default: the config's plant.engine)")
    p.add_argument("--controllers",
                   help="comma-separated controllers: a controller.type (with the config's compensation) or "
                   f"TYPE+COMPENSATION, e.g. computed_torque+none (default: {','.join(DEFAULT_CONTROLLERS)}; for a "
                   f"task config {','.join(DEFAULT_TASK_CONTROLLERS)})")  # fmt: skip
    p.add_argument("--cases", default=",".join(CASE_NAMES), help="comma-separated case names")
    _executor_args(p)
    return p


def _names(text: str, allowed: tuple[str, ...], what: str) -> list[str]:
    names = [x.strip() for x in text.split(",") if x.strip()]
    bad = [x for x in names if x not in allowed]
    if not names or bad:
        raise GIDError(f"{what}: expected comma-separated names from {', '.join(allowed)}, got {text!r}")
    return names


def run_robustness(args: argparse.Namespace) -> int:
    from ..sim.plants import last_link
    from ..studies.executors import guarded
    from ..studies.inputs import InputFiles
    from ..studies.robustness import (
        CASE_NAMES,
        RobustnessResult,
        controller_labels,
        default_controllers,
        make_specs,
        markdown,
        plot,
        run_cell,  # fmt: skip
    )

    if not (args.duration > 0 and args.duration < float("inf")):
        raise GIDError(f"--duration: expected a time > 0 [s], got {args.duration}")
    executor = _executor(args, _Progress())
    case_names = _names(args.cases, CASE_NAMES, "--cases")
    cfg = load_config(args.config, [*args.set, "simulation.mode=sampled"])
    task = is_task(cfg)
    chosen = args.controllers if args.controllers is not None else ",".join(default_controllers(task))
    controllers = _names(chosen, controller_labels(task), "--controllers")
    args.urdf = _urdf(args)
    robot = _load(args.urdf, cfg)
    engine = args.engine or cfg.plant_spec(robot).engine
    # everything a run needs is checked here once, before any run starts
    cfg = load_config(args.config, [*args.set, "simulation.mode=sampled", f"plant.engine={engine}"])
    spec = cfg.build(robot)
    spec.make_plant()
    specs = make_specs(str(Path(args.urdf).resolve()), str(Path(args.config).resolve()), last_link(robot),
                       args.duration, engine, controllers, case_names, args.set,
                       InputFiles.read(args.urdf, args.config, cfg.plant_urdf), cfg.rated_payload,
                       robot.effort_limits().tolist())  # fmt: skip
    out = Path(args.out) if args.out else default_out(cfg, args.urdf, "_robustness")
    with RunDir(out) as rundir:
        outcomes = executor.map(guarded(run_cell), specs)
        result = RobustnessResult(Path(args.urdf).stem, engine, args.duration, outcomes, "e_x" if task else "e_q")
        table = markdown(result)

        def write() -> None:
            write_json(rundir.file("robustness.json"), {"urdf": str(args.urdf), "config": str(args.config),
                                                        "overrides": list(args.set), **result.to_dict()})  # fmt: skip
            atomic_write(rundir.file("robustness.md"), table)
            plot(result, rundir.file("robustness.png"))

        _write(rundir, out, write)
    print(table, end="")
    for o in outcomes:
        if not o.bounded:
            print(f"failed: {o.controller} {o.case} at t = {o.failure_time:.6g} s: {o.message}")
    print(f"wrote   {out / 'robustness.json'}, {out / 'robustness.md'}, {out / 'robustness.png'}")
    return 0


def view_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="gid-sim view", description="Play a finished run directory: live in meshcat, or into an HTML file."
    )
    p.add_argument("run_dir", help="a directory written by gid-sim (trajectory.csv, summary.json)")
    _playback_args(p)
    _mesh_args(p)
    return p


def run_view(args: argparse.Namespace) -> int:
    """Play a run directory; its summary.json and trajectory.csv are untrusted input (results.read_run)."""
    from ..sim.results import read_run

    args.serve = not args.html
    run_dir = Path(args.run_dir)
    summ, header, data = read_run(run_dir)
    overrides = summ.get("overrides", [])
    if not (isinstance(overrides, list) and all(isinstance(o, str) for o in overrides)):
        raise GIDError(f"{run_dir / 'summary.json'}: expected 'overrides' to be a list of section.key=value texts")
    try:
        cfg = load_config(summ["config"], overrides)
    except ConfigError as exc:
        raise GIDError(f"{run_dir / 'summary.json'}: its config: {exc}") from None
    _add_package_dirs(cfg, args.package_dir)
    robot = _load(summ["urdf"], cfg)
    cols = {name: i for i, name in enumerate(header)}
    task_run = is_task(cfg)  # a task run: no joint reference; its path x_r and trace x are drawn instead
    try:
        q = data[:, [cols[f"q[{j}]"] for j in robot.joint_names]]
        if task_run:
            q_r = None
            task = tuple(data[:, [cols[f"{k}[{i}]"] for i in range(3)]] for k in ("x_r", "x"))
        else:
            q_r, task = data[:, [cols[f"q_r[{j}]"] for j in robot.joint_names]], None
        t = data[:, cols["t"]]
    except KeyError as exc:
        raise GIDError(f"{run_dir / 'trajectory.csv'}: expected a column {echo(exc.args[0])} for "
                       f"{Path(summ['urdf']).name}") from None  # fmt: skip
    arrays = [q] + ([q_r] if q_r is not None else list(task))
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0) and all(np.all(np.isfinite(a)) for a in arrays)):
        raise GIDError(f"{run_dir / 'trajectory.csv'}: expected finite q, " + ("x, x_r" if task_run else "q_r")
                       + " and increasing times t")  # fmt: skip
    _check_playback_args(args, run_dir, float(t[-1]))
    _check_meshes(args, robot)
    lines: list[str] = []
    _playback(args, robot, t, q, q_r, lines, task=task)
    for line in lines:
        print(line)
    return 0


def robots_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="gid-sim robots", description="The fixed-base models of example-robot-data, and whether each loads."
    )
    p.add_argument("--names", action="store_true", help="print only the names, one a line")
    return p


def run_robots(args: argparse.Namespace) -> int:
    from ..dynamics.robots import find_robot, robot_names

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
    from ..dynamics.robots import free_flyer_names, urdf_of
    from ..shipped import config_names, urdf_names

    left = free_flyer_names()
    print(f"left out of --robot: {len(left)} models to which example-robot-data's loader gives a free-flyer base "
          "(the law needs a fixed one); their URDFs load fixed to the world with --urdf:")  # fmt: skip
    for name in left:
        print(f"  {name:26s} --urdf {urdf_of(name)}")
    print(f"shipped with gid_pin: --robot {', '.join(urdf_names())} (the paper's RP arm); "
          f"--config {', '.join(config_names())}")  # fmt: skip
    return 0


COMMANDS = {
    "design": (design_parser, run_design),
    "sweep": (sweep_parser, run_sweep_command),
    "robots": (robots_parser, run_robots),
    "view": (view_parser, run_view),
    "robustness": (robustness_parser, run_robustness),
}


def _help(argv: list[str]) -> int:
    """gid-sim help [COMMAND]."""
    if not argv:
        build_parser().print_help()
        return 0
    if argv[0] not in COMMANDS:
        print(f"gid-sim: error: help: expected a command ({', '.join(COMMANDS)}), got {echo(argv[0])}",
              file=sys.stderr)  # fmt: skip
        return 2
    COMMANDS[argv[0]][0]().print_help()
    return 0


def _what_was_written(args) -> str:
    """After a signal: the truth about the run directory (committed whole, or untouched)."""
    rundir = getattr(args, "rundir", None)
    if rundir is not None and rundir.committed:
        return f"the run in {rundir.target} was already written whole"
    return "nothing was half written"


def _on_sigterm(signum, frame):
    raise Terminated()


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"gid-sim: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "help":
        return _help(argv[1:])
    if len(argv) >= 2 and argv[0] == "--view" and Path(argv[1]).is_dir():  # gid-sim --view RUN_DIR
        argv = ["view", *argv[1:]]
    if argv and argv[0] in COMMANDS:
        make_parser, action = COMMANDS[argv[0]]
        args = make_parser().parse_args(argv[1:])
    else:
        args, action = build_parser().parse_args(argv), run
    main_thread = threading.current_thread() is threading.main_thread()
    saved = {}
    if main_thread:
        saved[signal.SIGTERM] = signal.signal(signal.SIGTERM, _on_sigterm)
        saved[signal.SIGXFSZ] = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a file-size limit is EFBIG, not death
    shown = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        if isinstance(getattr(args, "config", None), str):  # --config rp: a shipped config by its bare name
            args.config = config_path(args.config)
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.simplefilter("ignore", DeprecationWarning)
            return action(args)
    except WriteError as exc:
        print(f"gid-sim: error: {exc}", file=sys.stderr)
        return WriteError.exit_code
    except GIDError as exc:
        print(f"gid-sim: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output was piped into e.g. `head`, which stopped reading
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - Python flushes stdout at exit
        return getattr(args, "exit_code", 1)
    except KeyboardInterrupt:
        print(f"gid-sim: interrupted (Ctrl-C); {_what_was_written(args)}", file=sys.stderr)
        return 130
    except Terminated:
        print(f"gid-sim: terminated (SIGTERM); {_what_was_written(args)}", file=sys.stderr)
        return 143
    except OSError as exc:  # a file the checks could not foresee (a race, a device error)
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"gid-sim: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return WriteError.exit_code
    finally:
        warnings.showwarning = shown
        for sig, handler in saved.items():
            signal.signal(sig, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
