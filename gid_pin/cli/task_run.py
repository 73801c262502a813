"""``gid-sim --config TASK_CONFIG``: a task config's run (a ``task:`` section), written and printed.

The run directory holds trajectory.csv (q, F, ``x[0..2]``, ``x_r[0..2]``, phi, |e_x|, the
realisation, the joint-limit margin, the manipulability, each objective's measure), summary.json
(which names the frame) and the figures of :mod:`gid_pin.viz.task_plots`; ``--html`` and
``--view`` draw the target path, the frame's trace and the moving target beside the arm.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..sim.task_loop import write_task_run
from ..viz.task_plots import TASK_PLOT_FILES
from .main import RUN_FILES, _only_view, _owner, _playback, _Progress, _without_view
from .rundir import RunDir, write_error


def _g(v, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def run_task(args, cfg, robot, spec, out: Path) -> int:
    """Simulate the task run ``spec`` (:class:`gid_pin.sim.task_loop.TaskRun`) and write it into ``out``."""
    html_in_run = bool(args.html) and Path(args.html).resolve().parent == out.resolve()
    files = ["trajectory.csv", "summary.json", *([] if args.no_plots else TASK_PLOT_FILES)]
    files += [Path(args.html).name] if html_in_run else []
    with RunDir(out, _owner(args), args.force, own=RUN_FILES) as rundir:
        args.rundir = rundir
        res = spec.simulate(progress=_Progress())
        report = spec.controller.report() if hasattr(spec.controller, "report") else {}
        inner = getattr(spec.controller, "inner", spec.controller)
        lines: list[str] = []
        try:
            summ = write_task_run(res, rundir.path, {**_owner(args), "overrides": list(args.set), "files": files,
                                                     "controller": getattr(inner, "name", "gid"),
                                                     **({"compensation": report} if report else {})})  # fmt: skip
            if not args.no_plots:
                from ..config.defaults import joint_kinds
                from ..viz.task_plots import write_task_plots

                lo, hi = robot.position_bounds()
                write_task_plots(res, rundir.path, lo, hi, joint_kinds(robot), robot.effort_limits())
                lines.append(f"wrote             {', '.join(str(out / p) for p in TASK_PLOT_FILES)}")
        except OSError as exc:
            raise write_error(out, exc) from None
        task = (res.x_r, res.x)
        if html_in_run:
            _playback(_without_view(args), robot, res.t, res.q, None, lines, rundir.file(Path(args.html).name), task)
        rundir.commit()
    args.exit_code = 0 if res.status == "ok" else 1
    if not args.quiet or res.status != "ok":
        print(f"status            {summ['status']}" + (f" ({res.message})" if res.message else ""))
        print(f"task              {res.frame} tracks task.reference ({getattr(inner, 'name', 'gid')}); "
              f"{res.steps} ticks at {spec.options.control_rate:g} Hz, {spec.plant_spec.engine} plant, "
              f"{res.wall_time_s:.1f} s wall")  # fmt: skip
        print(f"|e_x(T)|          {_g(summ['final_task_error_norm'], '.3e')} m")
        print(f"max |e_x|         {_g(summ['tail_max_task_error_norm'], '.3e')} m over the last "
              f"{summ['tail_window_s']:g} s")  # fmt: skip
        if "tail_max_orientation_error" in summ:
            print(f"max |e_o|         {summ['tail_max_orientation_error']:.3e} rad over the last "
                  f"{summ['tail_window_s']:g} s (the orientation held)")  # fmt: skip
        print(f"min margin        {_g(summ['min_joint_limit_margin'], '.4g')} rad or m to the nearest joint limit")
        print(f"min manipul.      {_g(summ['min_manipulability'], '.4g')} m^3 (sqrt(det J J^T))")
        st = res.loop_stats
        print(f"step()            {st.step_time_mean_s * 1e6:.1f} us mean, chatter {st.chatter:.3g}")
        print(f"wrote             {out / 'trajectory.csv'}, {out / 'summary.json'}")
    if args.html and not html_in_run:
        _playback(_without_view(args), robot, res.t, res.q, None, lines, task=(res.x_r, res.x))
    if not args.quiet:
        for line in lines:
            print(line)
        lines.clear()
    if args.view:
        _playback(_only_view(args), robot, res.t, res.q, None, lines, task=(res.x_r, res.x))
    if res.status != "ok":
        print(f"gid-sim: the simulation diverged: {res.message}; files hold the run up to t = {res.final_time:.6g} s",
              file=sys.stderr)  # fmt: skip
        return 1
    return 0


__all__ = ["run_task"]
