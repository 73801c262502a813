"""What the commands of ``gid-sim`` share: the parser, the progress bar, the robot and config arguments, the run
directory's default and owner, the executor of the studies.  Every command module imports this one; it imports
none of them."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import GIDError
from ..limits import echo
from ..shipped import config_names, shipped_urdf
from ..viz.plots import PLOT_FILES, TASK_PLOT_FILES
from .rundir import RunDir, write_error

#: the files a run writes into its directory (a joint-space run's plots, or a task run's)
RUN_FILES = tuple(dict.fromkeys(("trajectory.csv", "summary.json", *PLOT_FILES, *TASK_PLOT_FILES)))


class Parser(argparse.ArgumentParser):
    """argparse whose usage errors are one line and a hint, exit 2."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, stream=None, width: int = 30):
        stream = sys.stderr if stream is None else stream  # the stream of now (a default would be the import's)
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


def robot_args(p: argparse.ArgumentParser, urdf_help: str = "URDF of the arm", required: bool = True) -> None:
    g = p.add_mutually_exclusive_group(required=required)
    g.add_argument("--urdf", help=urdf_help)
    g.add_argument("--robot", metavar="NAME",
                   help="rp (the paper's arm, shipped) or a fixed-base model of example-robot-data "
                   "(see: gid-sim robots)")


def common_args(p: argparse.ArgumentParser) -> None:
    robot_args(p)
    p.add_argument("--config", required=True,
                   help="YAML config (see docs/config.md), or a shipped one by name: "
                   f"{', '.join(config_names())}")
    p.add_argument("--out", help="output directory (default runs/<config name>, or runs/<config>-<URDF file name> "
                   "when the URDF file's name differs)")  # fmt: skip
    p.add_argument(
        "--set", action="append", default=[], metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)"
    )


def mesh_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="a directory where package:// meshes resolve, and from which meshes may be read (repeatable; "
                   "also robot.package_dirs)")  # fmt: skip
    p.add_argument("--allow-mesh-outside", action="store_true", help="load meshes outside the URDF's and the "
                   "package directories (--html, --view)")  # fmt: skip


def add_package_dirs(cfg, dirs: list[str]) -> None:
    """--package-dir DIR: checked here (an error names the flag), then added to the config's robot.package_dirs."""
    from ..dynamics.packages import too_wide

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


def urdf_path(args: argparse.Namespace) -> str:
    """The URDF path of --urdf, or of the model named by --robot: a shipped one (``rp``) or example-robot-data's."""
    if getattr(args, "robot", None):
        from ..dynamics.robots import find_robot

        shipped = shipped_urdf(args.robot)
        return str(shipped) if shipped is not None else str(find_robot(args.robot).urdf)
    return args.urdf


def default_out(cfg, urdf: str, suffix: str = "") -> Path:
    """runs/<config name><suffix>, or runs/<config name>-<URDF name><suffix> when the URDF's name differs.

    So ``--urdf urdf/rp.urdf --config configs/rp.yaml`` writes runs/rp, and two robots run with
    configs/default.yaml write runs/default-ur10_robot and runs/default-z1, not over each other.
    """
    stem = Path(urdf).stem
    name = cfg.name if stem == cfg.name else f"{cfg.name}-{stem}"
    return Path("runs") / f"{name}{suffix}"


def owner(args) -> dict[str, str]:
    """What a run directory's summary.json records as its URDF and config (compared by RunDir.check)."""
    return {"urdf": str(Path(args.urdf).resolve()), "config": str(Path(args.config).resolve())}


def write_files(rundir: RunDir, out: Path, write) -> None:
    """Write a command's files into the staging directory, then swap it in (an OSError is exit 3)."""
    try:
        write()
    except OSError as exc:
        raise write_error(out, exc) from None
    rundir.commit()


def executor_args(p: argparse.ArgumentParser) -> None:
    from ..studies.executors import EXECUTORS

    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="where the runs go: local (a process pool, default), serial (this process), or dask "
                   "(a LocalCluster on 127.0.0.1, or --scheduler)")  # fmt: skip
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a Dask scheduler (with --executor dask)")
    p.add_argument("--jobs", type=int, help="worker processes of the local pool or LocalCluster (default: one per "
                   "core)")  # fmt: skip
    p.add_argument("--serial", action="store_true", help="the same as --executor serial")


def make_executor(args, progress):
    from ..studies import executors

    if args.jobs is not None and args.jobs < 1:
        raise GIDError(f"--jobs: expected an integer >= 1, got {args.jobs}")
    kind = "serial" if args.serial else args.executor
    if args.serial and args.executor not in ("local", "serial"):
        raise GIDError(f"--serial: contradicts --executor {args.executor}")
    return executors.make_executor(kind, args.jobs, args.scheduler, progress)


def positive_list(text: str, what: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        vals = []
    if not vals or any(not (v >= 0 and v < float("inf")) for v in vals):
        raise GIDError(f"{what}: expected comma-separated numbers >= 0, got {text!r}")
    return vals


def names(text: str, allowed: tuple[str, ...], what: str) -> list[str]:
    names = [x.strip() for x in text.split(",") if x.strip()]
    bad = [x for x in names if x not in allowed]
    if not names or bad:
        raise GIDError(f"{what}: expected comma-separated names from {', '.join(allowed)}, got {text!r}")
    return names


def joint_space_only(cfg, command: str) -> None:
    """``gid-sim design`` and ``sweep`` study the joint-space law: a task config is a one-line error."""
    from ..config.task import is_task

    if is_task(cfg):
        raise GIDError(f"{cfg.file}: {command} studies the joint-space law (section 11's design, the domain of "
                       "attraction in joint space); this is a task config (a task: section). Use gid-sim and "
                       "gid-sim robustness with it, or a joint-space config here")  # fmt: skip


__all__ = ["Parser", "Progress", "RUN_FILES", "add_package_dirs", "common_args", "default_out", "make_executor",
           "executor_args", "joint_space_only", "mesh_args", "names", "owner", "positive_list", "robot_args",
           "urdf_path", "write_files"]  # fmt: skip
