"""``gid-sim identify``: what the URDF does not say of each joint (armature, viscous and Coulomb friction), from two
excitation runs of the config's controller on the config's plant -> identified.yaml, identify.json, identify.png.

    gid-sim identify --urdf PATH --config C [--set ...] --out DIR

A config naming the file (``robot.identified: DIR/identified.yaml``) gives its controller that model.
"""

from __future__ import annotations

import argparse
import math
import shlex
from pathlib import Path

from ..dynamics.consistency import TOL
from ..errors import GIDError
from ..sim.output import write_json
from ..studies import identify as idf
from ..studies.identify_run import IdentifyOptions, identify
from .common import Parser, Progress, common_args, default_out, owner, urdf_path, write_files
from .rundir import RunDir

#: what identify writes
IDENTIFY_FILES = ("identified.yaml", "identify.json", "identify.png")


def parser() -> argparse.ArgumentParser:
    p = Parser(prog="gid-sim identify", description="Identify each joint's armature, viscous and Coulomb friction "
               "from excitation runs of the config's controller on its plant.")  # fmt: skip
    common_args(p)
    p.add_argument("--duration", type=float, default=30.0, help="each excitation's length [s] (default 30)")
    p.add_argument("--seed", type=int, default=0, help="the identification excitation's seed (default 0)")
    p.add_argument("--validation-seed", type=int, default=1, help="the held-out excitation's seed (default 1)")
    p.add_argument("--harmonics", type=int, default=5, help="harmonics of the Fourier series (default 5)")
    p.add_argument("--base-frequency", type=float, default=0.1, help="its base frequency [Hz] (default 0.1)")
    p.add_argument("--speed-fraction", type=float, default=0.4,
                   help="its largest joint speed, a fraction of the URDF's velocity limits (default 0.4)")
    p.add_argument("--optimise", action="store_true", help="optimise the identification excitation's coefficients "
                   "for the fit (Swevers et al. 1997: the least condition number of the base regressor along it, "
                   "inside the same limits; the held-out excitation stays a draw)")  # fmt: skip
    p.add_argument("--acceleration", choices=("auto", *idf.ACCELERATIONS), default="auto",
                   help="u_dot of a tick: the held torque's difference, or savgol (a zero-phase Savitzky-Golay "
                   "derivative) for noisy data; auto (default): savgol where the config's loop has sensor noise (its "
                   "logs carry it), else difference")  # fmt: skip
    fit = p.add_mutually_exclusive_group()
    fit.add_argument("--no-inertial", action="store_true", help="take the URDF's bodies as they are (fit each joint "
                     "alone), instead of fitting their inertial parameters near the URDF's")  # fmt: skip
    fit.add_argument("--base-parameters", action="store_true", help="fit the base parameters (Gautier and Khalil: the "
                     "combinations the torque determines) by least squares without the URDF as a prior; what the "
                     "URDF's bodies do not explain goes to the armature and friction")  # fmt: skip
    fit.add_argument("--consistent", action="store_true", help="fit the bodies' inertial parameters so that each is a "
                     "body (its pseudo-inertia positive semi-definite, Wensing et al. 2017), near the URDF's only "
                     "where the torque does not say; identified.yaml then holds the bodies, and robot.identified "
                     "gives a controller them too")  # fmt: skip
    p.add_argument("--force", action="store_true", help="replace a directory that holds another run")
    return p


#: identify's bounds: each excitation's length [s] (logged every tick), the harmonics, the base frequency [Hz]
MAX_DURATION, MAX_HARMONICS, BASE_FREQUENCY = 3600.0, 100, (1e-3, 10.0)


def _check(args) -> None:
    for name, v, low in (("--duration", args.duration, 2.5), ("--base-frequency", args.base_frequency, 0.0),
                         ("--speed-fraction", args.speed_fraction, 0.0)):  # fmt: skip
        if not (math.isfinite(v) and v > low):
            raise GIDError(f"{name}: expected a finite number > {low:g}, got {v}")
    if args.duration > MAX_DURATION:
        raise GIDError(f"--duration: expected at most {MAX_DURATION:g} s (each excitation is logged every tick), got "
                       f"{args.duration:g}")  # fmt: skip
    if not BASE_FREQUENCY[0] <= args.base_frequency <= BASE_FREQUENCY[1]:
        raise GIDError(f"--base-frequency: expected {BASE_FREQUENCY[0]:g} to {BASE_FREQUENCY[1]:g} Hz, got "
                       f"{args.base_frequency:g}")  # fmt: skip
    if not 1 <= args.harmonics <= MAX_HARMONICS:
        shown = args.harmonics if abs(args.harmonics) < 10**12 else "a larger number"
        raise GIDError(f"--harmonics: expected 1 to {MAX_HARMONICS}, got {shown}")
    if args.speed_fraction > 1:
        raise GIDError(f"--speed-fraction: expected at most 1 (of the velocity limits), got {args.speed_fraction}")
    if args.seed < 0 or args.validation_seed < 0:
        raise GIDError("--seed, --validation-seed: expected >= 0")
    if args.seed == args.validation_seed:
        raise GIDError("--validation-seed: expected another seed than --seed (a held-out excitation)")


def run(args: argparse.Namespace) -> int:
    _check(args)
    args.urdf = urdf_path(args)
    inertial = ("none" if args.no_inertial else "base" if args.base_parameters else "consistent"
                if args.consistent else "prior")  # fmt: skip
    opts = IdentifyOptions(args.duration, args.seed, args.validation_seed, args.harmonics, args.base_frequency,
                           args.speed_fraction, args.optimise, args.acceleration, inertial)  # fmt: skip
    out = Path(args.out) if args.out else None
    if out is None:
        from ..config.config import load_config

        out = default_out(load_config(args.config, list(args.set)), args.urdf, "_identify")
    with RunDir(out, owner(args), args.force, own=IDENTIFY_FILES) as rundir:
        done = identify(str(args.urdf), str(args.config), list(args.set), opts, Progress())
        ident, robot, excitation, cond, wall = done.ident, done.robot, done.excitation, done.condition, done.wall_s
        meta = {**owner(args), **done.meta}

        def write() -> None:
            idf.write_yaml(ident, rundir.file("identified.yaml"), meta)
            write_json(rundir.file("identify.json"), {**meta, **ident.to_yaml_dict(), "fit": idf.summary_dict(ident),
                                                      "files": list(IDENTIFY_FILES)})  # fmt: skip
            idf.plot(ident, robot.joint_names, rundir.file("identify.png"))

        write_files(rundir, out, write)
    print(f"{'joint':14s} {'armature':>10s} {'viscous':>10s} {'coulomb':>10s}   fit residual / RMS torque")
    for name, f in ident.joints.items():
        print(f"{name:14s} {f.armature:10.4g} {f.viscous:10.4g} {f.coulomb:10.4g}   {f.rms_residual:.3g} / "
              f"{f.rms_torque:.3g} N m ({f.ticks} ticks)")  # fmt: skip
    v = ident.validation
    line = (f"held-out excitation (seed {args.validation_seed}): torque error {100 * v['relative_rms_error']:.2f} % "
            "of RMS")
    if "relative_rms_error_urdf_bodies" in v and ident.body_parameters is None:
        line += f" ({100 * v['relative_rms_error_urdf_bodies']:.2f} % with the URDF's bodies, as robot.identified)"
    print(line)
    if ident.body_parameters is not None:
        print("fitted bodies: physically consistent by construction (identified.yaml: bodies); robot.identified "
              "gives a controller them")  # fmt: skip
    elif ident.consistency is not None:
        bad = [j for j, v in ident.consistency.items() if v < -TOL]
        print("fitted bodies: physically consistent" if not bad else f"fitted bodies: no mass distribution has the "
              f"parameters fitted for {', '.join(bad)} (identified.yaml: bodies_consistency)", end="")
        print("; robot.identified takes the URDF's bodies (--consistent gives it fitted ones)")
    if ident.base is not None:
        print(f"base parameters: {ident.base['rank']} of {ident.base['parameters']} (identified.yaml: base_parameters)")
    back = getattr(excitation, "backtracked", 1.0)
    print(f"excitation: cond(W_b) {cond:.3g} along it (the base regressor's, columns normalised" + (
        f"; optimised from {excitation.condition_start:.3g}" + (f", taken {back:g} of the way to the optimum, which "
                                                                 "touched" if back < 1 else "") + ")"
        if args.optimise else ")") + f"; self-collision {excitation.self_collision}")  # fmt: skip
    if "task_controller" in meta["excitation"]:
        print(f"excitation: tracked by {meta['excitation']['controller']} (a task config: its controller "
              f"{meta['excitation']['task_controller']} follows a task, not the joints' excitation), its compensation "
              "as the config's")  # fmt: skip
    if any(meta.get("lost_ticks", ())):
        print(f"lost ticks: {' and '.join(str(k) for k in meta['lost_ticks'])} (the identification's and the held-out "
              "excitation's on the robot; the pairs across them left out of the fit and its check)")  # fmt: skip
    if meta["log_noise"]:
        print("logs: q and u with the loop's sensor noise (loop.noise_q, loop.noise_u); u_dot by "
              f"{meta['acceleration']}")
    print(f"units: armature kg m^2, viscous N m s/rad, coulomb N m; {wall:.1f} s wall")
    print(f"wrote   {out / 'identified.yaml'}, {out / 'identify.json'}, {out / 'identify.png'}")
    made = out.resolve() / "identified.yaml"
    model = f"--robot {args.robot}" if getattr(args, "robot", None) else f"--urdf {shlex.quote(str(args.urdf))}"
    sets = "".join(f" --set {shlex.quote(s)}" for s in args.set)
    print(f"use it: gid-sim {model} --config {shlex.quote(str(args.config))}{sets} --set "
          f"robot.identified={shlex.quote(str(made))}   (or robot: {{identified: {made}}} in a config)")  # fmt: skip
    return 0


__all__ = ["IDENTIFY_FILES", "parser", "run"]
