"""``gid-sim``: simulate the GID closed loop of a URDF arm from a YAML config.

    gid-sim --urdf urdf/rp.urdf --config configs/rp.yaml [--out DIR]

Exit codes: 0 the run ended with status ok, 1 the simulation diverged (files are still
written, with status "diverged"), 2 bad input (one line on stderr, nothing written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__
from .config import load_config
from .errors import ConfigError, GIDError, JointNotFound
from .model import load_urdf
from .results import write_run
from .simulate import simulate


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


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="gid-sim", description="Simulate the asymptotic GID tracking controller on a URDF arm."
    )
    p.add_argument(
        "--urdf",
        required=True,
        help="URDF of the arm (the controller's model, and the plant unless robot.plant_urdf is set)",
    )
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
    p.add_argument("--version", action="version", version=f"gid_pin {__version__}")
    return p


def _load(urdf, cfg):
    try:
        return load_urdf(urdf, cfg.locked_joints, cfg.gravity)
    except JointNotFound as exc:
        raise ConfigError(
            cfg.file, "robot.locked_joints", f"joints of {urdf} ({', '.join(exc.valid)})", exc.name
        ) from None


def run(args: argparse.Namespace) -> int:
    cfg = load_config(args.config, args.set)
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
    out = Path(args.out) if args.out else Path("runs") / cfg.name
    res = simulate(spec.controller, spec.q0, spec.u0, spec.options, plant=spec.plant, progress=_Progress())
    summ = write_run(res, out, {"urdf": str(args.urdf), "config": str(args.config)})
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
        print(f"wrote             {out / 'trajectory.csv'}, {out / 'summary.json'}")
    if res.status != "ok":
        print(
            f"gid-sim: the simulation diverged: {res.message}; files hold the run up to t = {res.final_time:.6g} s",
            file=sys.stderr,
        )
        return 1
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return run(args)
    except GIDError as exc:
        print(f"gid-sim: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
