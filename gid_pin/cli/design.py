"""``gid-sim design``: the design procedure of section 11 -> design.json."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..config.config import load_config, load_model
from ..sim.output import write_json
from .common import Parser, common_args, default_out, joint_space_only, urdf_path, write_files
from .rundir import RunDir


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="gid-sim design", description="The paper's design procedure (section 11): gamma, Q, domain of attraction."
    )
    common_args(p)
    return p


def run(args: argparse.Namespace) -> int:
    from ..studies.design import design_report, format_report

    cfg = load_config(args.config, args.set)
    joint_space_only(cfg, "gid-sim design")
    args.urdf = urdf_path(args)
    robot = load_model(args.urdf, cfg)
    spec = cfg.build(robot)
    out = Path(args.out) if args.out else default_out(cfg, args.urdf)
    with RunDir(out) as rundir:
        comp = cfg.compensation(spec.options)
        report = design_report(spec.controller, spec.q0, spec.u0, spec.options.duration, **cfg.design_options(robot),
                               control_rate=spec.options.control_rate, delay=spec.loop.delay,
                               observer_gain=comp.observer_gain if "observer" in comp.mechanisms else None)  # fmt: skip
        data = {"urdf": str(args.urdf), "config": str(args.config), "joints": robot.joint_names, **report.to_dict()}
        write_files(rundir, out, lambda: write_json(rundir.file("design.json"), data))
    print(format_report(report, robot.joint_names))
    print(f"wrote   {out / 'design.json'}")
    return 0


__all__ = ["parser", "run"]
