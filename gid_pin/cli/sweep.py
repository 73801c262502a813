"""``gid-sim sweep``: the empirical domain of attraction -> sweep.json, sweep.png."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..config.config import load_config, load_model
from ..errors import GIDError
from ..sim.output import write_json
from .common import (
    Parser,
    Progress,
    common_args,
    default_out,
    executor_args,
    joint_space_only,
    make_executor,
    positive_list,
    urdf_path,
    write_files,
)
from .rundir import RunDir


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="gid-sim sweep", description="Empirical domain of attraction: closed loops from e_u(t0) on shells."
    )
    common_args(p)
    p.add_argument("--radii", default="0.25,0.5,1,1.5,2", help="comma-separated shell radii |e_u(t0)|")
    p.add_argument("--samples", type=int, default=8, help="samples per radius")
    p.add_argument("--horizon", type=float, help="simulated time per run [s] (default: the config's duration)")
    p.add_argument("--tol", type=float, default=1e-3, help="|e_q(horizon)| below this counts as converged")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--position-offset", type=float, default=0.0, help="random initial q offset of this norm")
    p.add_argument("--mass-perturbation", type=float, default=0.0, help="plant masses scaled by 1 + U(-m, m)")
    executor_args(p)
    return p


def run(args: argparse.Namespace) -> int:
    from ..studies.design import design_report
    from ..studies.inputs import InputFiles
    from ..studies.sweep import make_specs, plot, run_sweep

    radii = positive_list(args.radii, "--radii")
    if args.samples < 1:
        raise GIDError(f"--samples: expected an integer >= 1, got {args.samples}")
    pool = make_executor(args, Progress())
    cfg = load_config(args.config, args.set)
    joint_space_only(cfg, "gid-sim sweep")
    args.urdf = urdf_path(args)
    robot = load_model(args.urdf, cfg)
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
        result = run_sweep(specs, pool, analytic)

        def write() -> None:
            write_json(rundir.file("sweep.json"), {"urdf": str(args.urdf), "config": str(args.config),
                       "horizon": horizon, "tol": args.tol, "seed": args.seed, "samples": args.samples,
                       **result.to_dict()})  # fmt: skip
            plot(result, rundir.file("sweep.png"))

        write_files(rundir, out, write)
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


__all__ = ["parser", "run"]
