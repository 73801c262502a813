"""``gid-sim --urdf URDF --config CONFIG``: simulate a config's run (joint or task space) and write its directory.

The run directory holds trajectory.csv and summary.json (:mod:`gid_pin.sim.output`), the figures of
:mod:`gid_pin.viz.plots` (those of what the run holds), and, with ``--html`` inside it, the playback.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .. import __version__
from ..config.config import load_config, load_model
from ..errors import GIDError
from ..shipped import config_names
from ..sim.loop import warm_up as loop_warm_up
from ..sim.output import write_run
from ..viz.plots import plot_files
from .common import RUN_FILES, Parser, Progress, add_package_dirs, default_out, mesh_args, owner, robot_args, urdf_path
from .playback import check_meshes, check_playback_args, only_view, playback, playback_args, without_view
from .rundir import RunDir, write_error

#: the exit code of an off-track run under --check
OFF_TRACK = 4


def parser(epilog: str = "") -> argparse.ArgumentParser:
    """The run command's parser: gid-sim's own (``epilog``: the commands beside it)."""
    p = Parser(
        prog="gid-sim",
        description="Simulate the asymptotic GID tracking controller on a URDF arm.",
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    robot_args(p, "URDF of the arm (the controller's model, and the plant unless robot.plant_urdf is set)")
    p.add_argument("--config", required=True,
                   help="YAML config (see docs/config.md), or a shipped one by name: "
                   f"{', '.join(config_names())}")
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
    mesh_args(p)
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.add_argument("--check", action="store_true", help="exit 4 when the run is off-track (its tail past "
                   "simulation.tolerance)")  # fmt: skip
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    playback_args(p)
    p.add_argument("--view", action="store_true", help="serve meshcat on 127.0.0.1 and play the run in real time")
    p.add_argument("--version", action="version", version=f"gid_pin {__version__}")
    return p


def warm_up(spec) -> float:
    """Evaluate the law once (numba's kernels and a reference compile at a first call, cached on disk after the
    first time) and return the seconds it took, so the run's wall time is the run's."""
    start = time.perf_counter()
    loop_warm_up(spec.controller, spec.q0, spec.u0)
    return time.perf_counter() - start


def _g(v, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def report(summ: dict, res, spec, compile_s: float) -> list[str]:
    """What the terminal shows of a finished run: its status, its error, its forces and its loop."""
    lines = [f"status            {summ['status']}" + (f" ({res.message})" if res.message else "")]
    if summ["status"] == "off-track":
        lines.append(f"WARNING           off-track: {summ['message']}")
    st = res.loop_stats
    if res.task:
        inner = getattr(spec.controller, "inner", spec.controller)
        lines += [
            f"task              {res.frame} tracks task.reference ({getattr(inner, 'name', 'gid')}); "
            f"{res.steps} ticks at {spec.options.control_rate:g} Hz, {spec.plant_spec.engine} plant, "
            f"{res.wall_time_s:.1f} s wall",
            f"|e_x(T)|          {_g(summ['final_task_error_norm'], '.3e')} m",
            f"max |e_x|         {_g(summ['tail_max_task_error_norm'], '.3e')} m over the last "
            f"{summ['tail_window_s']:g} s",
        ]  # fmt: skip
        if "tail_max_orientation_error" in summ:
            lines.append(f"max |e_o|         {summ['tail_max_orientation_error']:.3e} rad over the last "
                         f"{summ['tail_window_s']:g} s (the orientation held)")  # fmt: skip
        lines += [f"min margin        {_g(summ['min_joint_limit_margin'], '.4g')} rad or m to the nearest joint limit",
                  f"min manipul.      {_g(summ['min_manipulability'], '.4g')} m^3 (sqrt(det J J^T))",
                  f"step()            {st.step_time_mean_s * 1e6:.1f} us mean, "
                  f"chatter {st.chatter:.3g} N m"]  # fmt: skip
        return lines + robot_lines(summ)  # a task run on a robot says what the robot did, as a joint run does
    lines += [
        f"final time        {summ['final_time']:.6g} s after {summ['steps']} steps "
        f"({summ['wall_time_s']:.1f} s wall" + (f", plus {compile_s:.1f} s compiling the law once)"
                                                if compile_s >= 0.05 else ")"),
        f"|e_q(T)|          {summ['final_error_norm']:.3e}" + (" (at the failure)" if res.status != "ok" else ""),
        f"|u(T) - qd_r(T)|  {summ['final_velocity_error_norm']:.3e}",
        f"rms |e_q|         {summ['rms_error']:.3e}",
        "max |F|           " + ", ".join(f"{j} {v:.4g}" for j, v in summ["max_abs_force"].items()),
    ]  # fmt: skip
    if summ.get("phases"):
        lines.append("phases            " + ", ".join(
            f"{p['name']} {p['t0']:.3g}-{p['t1']:.3g} s" if "t1" in p else f"{p['name']} from {p['t0']:.3g} s"
            for p in summ["phases"]))  # fmt: skip
    adaptive = summ.get("compensation", {}).get("adaptive")
    if adaptive:
        lines.append(f"payload estimate  {adaptive['payload_mass_kg']:.4g} kg beyond the model at "
                     f"{adaptive['joint']}'s body (controller.compensation: adaptive)")  # fmt: skip
    if summ["effort_exceeded"]:
        over = ", ".join(f"{j} {r * summ['effort_limit'][j]:.4g} > {summ['effort_limit'][j]:.4g} ({r:.2f} x)"
                         for j, r in summ["effort_exceeded"].items())  # fmt: skip
        what = ("the torque sent (rate limited, with the gravity the robot adds)" if summ.get("plant", {}).get("host")
                else "|F|")  # fmt: skip
        lines.append(f"WARNING           {what} exceeded the URDF's effort limit [N m or N]: {over}")
    if "loop" in summ:
        lp = summ["loop"]
        rate, engine = spec.options.control_rate, spec.plant_spec.engine
        lines.append(f"sampled loop      {lp['ticks']} ticks at {rate:g} Hz, {engine} plant; "
                     f"step() {lp['step_time_mean_s'] * 1e6:.1f} us mean, chatter {lp['chatter']:.3g} N m")  # fmt: skip
    return lines + robot_lines(summ)


def robot_lines(summ: dict) -> list[str]:
    """What a run on a robot did there (summary.json's ``plant``), or the steps a simulated plant took where its
    friction shortened them; else nothing."""
    pl = summ.get("plant")
    if not pl:
        return []
    if "rk4_step_s" in pl:  # a simulated plant whose friction shortened its steps
        st = pl["rk4_step_s"]
        return [f"plant step        {st['start']:.3g} s at the start, {st['end']:.3g} s at the end (plant_dt "
                f"{pl['plant_dt']:g} s): {pl['why']}"]  # fmt: skip
    c = pl["compute_time_s"]
    return [f"robot             {pl['host']}: {pl['ticks']} ticks, tick compute p50 {c['p50'] * 1e6:.0f} us, p99 "
            f"{c['p99'] * 1e6:.0f} us, max {c['max'] * 1e6:.0f} us; {pl['lost_ticks']} lost; torque rate limited on "
            f"{pl['rate_limited_ticks']} ticks ({pl['rate_limited_ticks_after_1s']} after 1 s); success rate "
            f"{pl['control_command_success_rate']:.3f}" + (f"; {pl['scheduling']}" if pl.get("scheduling") else ""),
            f"robot stop        {pl['stop']}"]  # fmt: skip


def _task_path(res):
    """What the playback draws beside the arm: a task run's path and trace (x_r, x), or None."""
    return (res.x_r, res.x) if res.task else None


def run(args: argparse.Namespace) -> int:
    cfg = load_config(args.config, args.set)
    add_package_dirs(cfg, args.package_dir)
    args.urdf = urdf_path(args)
    out = Path(args.out) if args.out else default_out(cfg, args.urdf)
    opt = cfg.options()
    check_playback_args(args, out, opt.duration)
    robot = load_model(args.urdf, cfg)
    plant = None
    if cfg.plant_urdf is not None:
        plant = load_model(cfg.plant_urdf, cfg)
        if plant.joint_names != robot.joint_names:
            raise GIDError(
                f"{cfg.file}: robot.plant_urdf: expected the joints {robot.joint_names} of {args.urdf}, "
                f"got {plant.joint_names}"
            )
    spec = cfg.build(robot, plant)
    check_meshes(args, robot)
    html_in_run = bool(args.html) and Path(args.html).resolve().parent == out.resolve()
    with RunDir(out, owner(args), args.force, own=RUN_FILES) as rundir:  # checked and created before the first step
        args.rundir = rundir
        compile_s = warm_up(spec)
        res = spec.simulate(progress=Progress())
        # what this run writes into its directory (recorded in summary.json: the next run removes what it does not
        # write)
        figures = () if args.no_plots else plot_files(res)
        files = ["trajectory.csv", "summary.json", *figures, *([Path(args.html).name] if html_in_run else [])]
        estimates = spec.controller.report() if hasattr(spec.controller, "report") else {}
        inner = getattr(spec.controller, "inner", spec.controller)  # a compensation wraps the controller
        extra = {**owner(args), "overrides": list(args.set), "compile_time_s": compile_s, "files": files,
                 "model": spec.model_summary(),
                 **({"controller": getattr(inner, "name", "gid")} if res.task else {}),
                 **({"compensation": estimates} if estimates else {}),
                 **({"phases": phases} if (phases := getattr(spec.controller.reference, "phases", None)) else {})}
        lines: list[str] = []
        try:
            summ = write_run(res, rundir.path, extra, robot.effort_limits(), spec.options.tolerance)
            if not args.no_plots:
                from ..config.defaults import joint_kinds
                from ..viz.plots import write_plots

                write_plots(res, rundir.path, joint_kinds(robot), robot.effort_limits(), robot.position_bounds())
                lines.append(f"wrote             {', '.join(str(out / p) for p in figures)}")
        except OSError as exc:
            raise write_error(out, exc) from None
        if html_in_run:
            playback(without_view(args), robot, res.t, res.q, res.q_r, lines, rundir.file(Path(args.html).name),
                     _task_path(res))  # fmt: skip
        rundir.commit()
    off_track = summ["status"] == "off-track"
    # known before anything is printed (see app.main: a broken pipe)
    args.exit_code = (OFF_TRACK if off_track and args.check else 0) if res.status == "ok" else 1
    if not args.quiet or res.status != "ok" or off_track:
        for line in report(summ, res, spec, compile_s):
            print(line)
        print(f"wrote             {out / 'trajectory.csv'}, {out / 'summary.json'}")
    if args.html and not html_in_run:
        playback(without_view(args), robot, res.t, res.q, res.q_r, lines, task=_task_path(res))
    if not args.quiet:
        for line in lines:
            print(line)
        lines.clear()
    if args.view:
        playback(only_view(args), robot, res.t, res.q, res.q_r, lines, task=_task_path(res))
    if res.interrupted:  # a robot's run stopped by a signal: written whole, the arm at rest
        code, name = (143, "SIGTERM") if res.interrupted == "SIGTERM" else (130, "Ctrl-C")
        print(f"gid-sim: interrupted ({name}); the run up to t = {res.final_time:.6g} s was written whole to {out}, "
              "the arm brought to rest", file=sys.stderr)  # fmt: skip
        args.exit_code = code
        return code
    if off_track and args.check:
        print(f"gid-sim: off-track: {summ['message']}", file=sys.stderr)
        return OFF_TRACK
    if res.status != "ok":
        on_robot = bool((summ.get("plant") or {}).get("host"))
        what = "the run stopped" if res.status == "stopped" else (
            "the run on the robot diverged (the arm brought to rest)" if on_robot else "the simulation diverged")
        print(f"gid-sim: {what}: {res.message}; files hold the run up to t = {res.final_time:.6g} s",
              file=sys.stderr)  # fmt: skip
        return 1
    return 0


__all__ = ["OFF_TRACK", "parser", "report", "robot_lines", "run", "warm_up"]
