"""gid-sim: the entry point, light on purpose.

``main`` installs gid-sim's SIGTERM handler and only then imports the commands (Pinocchio, numba, matplotlib:
about a second), so that Ctrl-C or SIGTERM during start-up ends in one line (exit 130 or 143), not a traceback,
and a SIGTERM after the work is done, while the interpreter exits, says so too.  A run the user stopped (130, 143)
ends without the interpreter's teardown, once its files are closed and its lines flushed.
"""

from __future__ import annotations

import os
import signal
import sys
import threading

from ..signals import Terminated


def _raise_terminated(signum, frame):
    raise Terminated()


def _late_sigterm(signum, frame):  # pragma: no cover - timing-dependent
    os.write(2, b"gid-sim: terminated (SIGTERM) while exiting; the run's files were already written whole\n")
    os._exit(143)


def main(argv: list[str] | None = None) -> int:
    """gid-sim (see :mod:`gid_pin.cli.app`)."""
    here = threading.current_thread() is threading.main_thread()
    saved = signal.signal(signal.SIGTERM, _raise_terminated) if here else None
    try:
        from .app import main as run
    except KeyboardInterrupt:
        print("gid-sim: interrupted (Ctrl-C) while starting; nothing was written", file=sys.stderr)
        return _stopped(130, argv)
    except Terminated:
        print("gid-sim: terminated (SIGTERM) while starting; nothing was written", file=sys.stderr)
        return _stopped(143, argv)
    try:
        code = run(argv)
    finally:
        if here and argv is None:  # the console script: the process ends next
            signal.signal(signal.SIGTERM, _late_sigterm)
        elif here:  # called in-process (a test, a script): the caller's handler back
            signal.signal(signal.SIGTERM, saved)
    return _stopped(code, argv) if code in (130, 143) else code


def _stopped(code: int, argv) -> int:
    """A gid-sim the user stopped (130, 143), everything closed and said: the console script ends here, without
    the interpreter's teardown (0.4-0.5 s with the model's modules loaded, measured; and a module whose import
    the signal cut short could raise in it, ending the process by the signal instead of the code)."""
    if argv is None:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


__all__ = ["main"]
