"""``gid-sim robustness``: controllers x cases of the sampled loop -> robustness.json, .md, .png."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..config.config import load_config, load_model
from ..config.task import is_task
from ..errors import GIDError
from ..limits import MAX_DURATION
from ..sim.output import atomic_write, write_json
from .common import (
    Parser,
    Progress,
    common_args,
    default_out,
    executor_args,
    make_executor,
    names,
    urdf_path,
    write_files,
)
from .rundir import RunDir

#: what robustness writes (identified/: with --identify)
ROBUSTNESS_FILES = ("robustness.json", "robustness.md", "robustness.png", "identified")


def parser() -> argparse.ArgumentParser:
    from ..studies.robustness import CASE_NAMES, DEFAULT_CONTROLLERS, DEFAULT_TASK_CONTROLLERS

    p = Parser(
        prog="gid-sim robustness",
        description="Controllers x cases of the sampled loop (rates, noise, model error, payload, saturation, delay).",
    )
    common_args(p)
    p.add_argument("--duration", type=float, default=30.0, help="simulated time per run [s] (default 30)")
    p.add_argument("--engine", choices=("pinocchio", "mujoco"), help="the plant (default: the config's plant.engine)")
    p.add_argument("--controllers",
                   help="comma-separated controllers: a controller.type (with the config's compensation) or "
                   f"TYPE+COMPENSATION, e.g. computed_torque+none (default: {','.join(DEFAULT_CONTROLLERS)}; for a "
                   f"task config {','.join(DEFAULT_TASK_CONTROLLERS)})")  # fmt: skip
    p.add_argument("--cases", help="comma-separated case names (default: every case the arm can size: "
                   f"{', '.join(CASE_NAMES)})")  # fmt: skip
    p.add_argument("--identify", action="store_true", help="identify each case's arm first (gid-sim identify "
                   "--consistent on the case's plant, without its push or pick-up) and give every controller of the "
                   "case that model (robot.identified); the files go to OUT/identified/")  # fmt: skip
    p.add_argument("--identify-duration", type=float, default=30.0,
                   help="each identification excitation's length [s] (default 30)")
    executor_args(p)
    return p


def run(args: argparse.Namespace) -> int:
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

    if not (args.duration > 0 and args.duration <= MAX_DURATION):
        raise GIDError(f"--duration: expected a time > 0 [s] and at most {MAX_DURATION:g} (limits.MAX_DURATION), got "
                       f"{args.duration}")  # fmt: skip
    pool = make_executor(args, Progress())
    asked = args.cases is not None
    case_names = names(args.cases, CASE_NAMES, "--cases") if asked else list(CASE_NAMES)
    engine_set = [f"plant.engine={args.engine}"] if args.engine else []  # before a key that asks for its engine
    cfg = load_config(args.config, [*args.set, *engine_set, "simulation.mode=sampled"])
    task = is_task(cfg)
    chosen = args.controllers if args.controllers is not None else ",".join(default_controllers(task))
    controllers = names(chosen, controller_labels(task), "--controllers")
    args.urdf = urdf_path(args)
    robot = load_model(args.urdf, cfg)
    engine = args.engine or cfg.plant_spec(robot).engine
    # the cases this arm cannot size: refused where asked for, left out (and said) by default
    unsized = {}
    if cfg.rated_payload is None:
        unsized["payload_rated"] = f"robot.rated_payload [kg] in {cfg.file} (the arm's rated payload)"
    if not np.all(np.isfinite(robot.effort_limits())):
        for c in ("friction", "armature", "dry_friction", "realistic"):
            unsized[c] = "effort limits in the URDF for every joint (they size the case)"
    left_out = [c for c in case_names if c in unsized]
    if left_out and asked:
        raise GIDError(f"--cases {left_out[0]}: expected {unsized[left_out[0]]}")
    case_names = [c for c in case_names if c not in unsized]
    # everything a run needs is checked here once, before any run starts
    cfg = load_config(args.config, [*args.set, "simulation.mode=sampled", f"plant.engine={engine}"])
    spec = cfg.build(robot)
    spec.make_plant()
    urdf_abs, config_abs = str(Path(args.urdf).resolve()), str(Path(args.config).resolve())
    files = InputFiles.read(args.urdf, args.config, cfg.plant_urdf)
    specs = make_specs(urdf_abs, config_abs, last_link(robot), args.duration, engine, controllers, case_names,
                       args.set, files, cfg.rated_payload, robot.effort_limits().tolist())  # fmt: skip
    if args.identify and not (args.identify_duration > 2.5 and args.identify_duration <= MAX_DURATION):
        raise GIDError(f"--identify-duration: expected a time > 2.5 [s] and at most {MAX_DURATION:g}, got "
                       f"{args.identify_duration}")  # fmt: skip
    out = Path(args.out) if args.out else default_out(cfg, args.urdf, "_robustness")
    # a directory holds one matrix: the files of an earlier one (identified/ of an earlier --identify) are not kept
    with RunDir(out, own=ROBUSTNESS_FILES) as rundir:
        identified = None
        if args.identify:
            from dataclasses import replace

            from ..studies.robustness import cases
            from ..studies.robustness_identify import MATRIX_IDENTIFY, identify_specs, run_identified

            chosen = [c for c in cases(last_link(robot), cfg.rated_payload, robot.effort_limits().tolist())
                      if c.name in case_names]  # fmt: skip
            opts = replace(MATRIX_IDENTIFY, duration=args.identify_duration)
            id_specs = identify_specs(urdf_abs, config_abs, chosen, args.set, engine, files, opts)
            outcomes, identified = run_identified(pool, specs, id_specs)
        else:
            outcomes = pool.map(guarded(run_cell), specs)
        result = RobustnessResult(Path(args.urdf).stem, engine, args.duration, outcomes, "e_x" if task else "e_q",
                                  [i.summary() for i in identified] if identified is not None else None)  # fmt: skip
        table = markdown(result)

        def write() -> None:
            write_json(rundir.file("robustness.json"), {"urdf": str(args.urdf), "config": str(args.config),
                                                        "overrides": list(args.set), **result.to_dict()})  # fmt: skip
            atomic_write(rundir.file("robustness.md"), table)
            plot(result, rundir.file("robustness.png"))
            for i in identified or ():
                for case in i.cases if i.text is not None else ():
                    rundir.file("identified").mkdir(exist_ok=True)
                    atomic_write(rundir.file(f"identified/{case}.yaml"), i.text)

        write_files(rundir, out, write)
    print(table, end="")
    for c in left_out:
        print(f"left out: {c} (it needs {unsized[c]})")
    for o in outcomes:
        if not o.bounded:
            print(f"failed: {o.controller} {o.case} at t = {o.failure_time:.6g} s: {o.message}")
    print(f"wrote   {out / 'robustness.json'}, {out / 'robustness.md'}, {out / 'robustness.png'}"
          + (f", {out / 'identified'}/CASE.yaml" if identified and any(i.text for i in identified) else ""))
    return 0


__all__ = ["ROBUSTNESS_FILES", "parser", "run"]
