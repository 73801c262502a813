"""``gid-sim``: simulate the GID closed loop of a URDF arm from a YAML config.

    gid-sim --urdf urdf/rp.urdf --config configs/rp.yaml [--out DIR]
    gid-sim design --urdf ... --config ...     the design procedure of section 11 -> design.json
    gid-sim sweep --urdf ... --config ...      empirical domain of attraction -> sweep.json, sweep.png
    gid-sim robustness --urdf ... --config ... controllers x cases of the sampled loop -> robustness.json/.md/.png
    gid-sim robots                             the example-robot-data models usable with --robot NAME
    gid-sim view RUN_DIR [--html FILE]         play a finished run (also: gid-sim --view RUN_DIR)

--robot NAME (a model of example-robot-data) can stand for --urdf PATH everywhere.

Exit codes: 0 the run ended with status ok (or off-track: its tail past simulation.tolerance, said on a
WARNING line), 1 the simulation diverged or stopped (files are still written, with its status; identify: an excitation
that did not finish), 2 bad input
(one line on stderr, nothing written), 3 an output cannot be written (one line; the previous run is
untouched), 4 off-track with --check (files written), 130 Ctrl-C and 143 SIGTERM (one line: the new run
was already written whole, or nothing was half written).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import warnings
from pathlib import Path

from ..errors import GIDError
from ..limits import echo
from ..shipped import config_path
from ..signals import Terminated
from . import design, frames, franka, identify, robots, robustness, run, sweep, view
from .rundir import WriteError

EPILOG = """commands (gid-sim COMMAND --help, or gid-sim help COMMAND):
  (none)       simulate the closed loop -> trajectory.csv, summary.json, figures
  design       the design procedure of section 11 -> design.json
  sweep        empirical domain of attraction -> sweep.json, sweep.png
  robustness   controllers x cases of the sampled loop -> robustness.json/.md/.png
  identify     each joint's armature and friction from excitation runs -> identified.yaml
  robots       the example-robot-data models usable with --robot NAME
  frames       the links of an arm a task may track (task.frame)
  franka       a Franka before a run: check (the link, the robot's model), gripper (home, move, grasp)
  view         play a finished run directory (live, or --html FILE)
  help         this text, or a command's

exit codes: 0 ok (or off-track without --check), 1 diverged (files written), 2 bad input, 3 cannot write,
4 off-track with --check (files written), 130 Ctrl-C, 143 SIGTERM"""

#: gid-sim's commands: each a module with ``parser()`` and ``run(args)`` (the run itself is :mod:`.run`, no name)
COMMANDS = {
    "design": design,
    "sweep": sweep,
    "robots": robots,
    "view": view,
    "robustness": robustness,
    "identify": identify,
    "frames": frames,
    "franka": franka,
}


def _help(argv: list[str]) -> int:
    """gid-sim help [COMMAND]."""
    if not argv:
        run.parser(EPILOG).print_help()
        return 0
    if argv[0] not in COMMANDS:
        print(f"gid-sim: error: help: expected a command ({', '.join(COMMANDS)}), got {echo(argv[0])}",
              file=sys.stderr)  # fmt: skip
        return 2
    COMMANDS[argv[0]].parser().print_help()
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
        command = COMMANDS[argv[0]]
        args, action = command.parser().parse_args(argv[1:]), command.run
    else:
        args, action = run.parser(EPILOG).parse_args(argv), run.run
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
        return getattr(exc, "exit_code", 2)  # 2 bad input; a run that did not finish says 1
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
