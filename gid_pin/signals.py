"""Signals: a step that SIGINT and SIGTERM must not cut in two.

A run's files are written whole or not at all (:mod:`gid_pin.cli.rundir`): the steps that make a
file appear, or remove a directory, run with Ctrl-C and SIGTERM held back, and the signal is
delivered when the step is done.

Held back at Python's level, not with ``pthread_sigmask``: a mask holds a signal back from the
calling thread only, and any other thread of the process (OpenBLAS's, numba's) takes the signal
instead, after which Python runs its handler in the main thread all the same, in the middle of
the step.  Here the handlers themselves are swapped for one that only notes the signal.
"""

from __future__ import annotations

import contextlib
import signal
import threading

#: the signals held back: Ctrl-C and SIGTERM
HELD = (signal.SIGINT, signal.SIGTERM)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread by gid-sim's handler so that every cleanup runs (exit 143)."""


@contextlib.contextmanager
def signals_blocked():
    """SIGINT and SIGTERM held back while the block runs, then delivered to the handlers they would have reached.

    Outside the main thread (where Python runs no signal handler) the block runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def note(signum, frame) -> None:
        pending.append(signum)

    saved = {}
    for sig in HELD:
        handler = signal.getsignal(sig)
        if handler is not None:  # None: a handler not installed from Python, which cannot be put back
            saved[sig] = signal.signal(sig, note)
    try:
        yield
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)
        for sig in dict.fromkeys(pending):  # each once, in the order they came
            signal.raise_signal(sig)


__all__ = ["HELD", "Terminated", "signals_blocked"]
