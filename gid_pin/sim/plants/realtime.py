"""Real-time scheduling and locked memory for the thread that runs a robot's loop (``plant.realtime``).

libfranka's examples ask for both: the control thread at the highest ``SCHED_FIFO`` priority, so that no ordinary
process (a compiler, a browser, two ``yes > /dev/null``) preempts it inside a 1 ms tick, and the process's memory
locked (``mlockall``), so that no page fault waits on the disk.  Measured here (pylibfranka 0.x against
franky-sim, as root): libfranka's connection itself (``Robot(host, kIgnore)``) already puts the calling thread at
``SCHED_FIFO`` 99, silently where it may and not at all where it may not, locks no memory, and leaves the thread so
after the robot is released (everything the process does after, its files and plots and the processes it starts,
then runs at real-time priority).

- ``ignore``: nothing asked beyond libfranka's ``kIgnore`` (its best effort above): franky-sim, a workstation.
- ``fifo``: this thread ``SCHED_FIFO`` at :data:`PRIORITY` and the memory locked, on any kernel, or the run refused
  where the system does not allow it; libfranka told ``kIgnore``.
- ``enforce``: the same, and libfranka's ``kEnforce`` (a real arm on a PREEMPT_RT kernel: libfranka refuses on any
  other).

Where the process may not (no root, no ``rtprio`` / ``memlock`` in /etc/security/limits.conf) the run is refused in
one line saying what was refused and how to allow it; nothing is half set (a lock taken is released).  Whatever the
mode, :func:`restore` gives the thread back the scheduling it had before the connection (:func:`snapshot`) when the
robot is released, and the summary records the scheduling the loop ran at (:func:`current`).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from dataclasses import dataclass

from ...errors import GIDError

#: plant.realtime's values
MODES = ("ignore", "fifo", "enforce")
#: the SCHED_FIFO priority asked: the highest, as libfranka's (``setCurrentThreadToHighestSchedulerPriority``)
PRIORITY = 99
MCL_CURRENT, MCL_FUTURE = 1, 2


class RealtimeRefused(GIDError):
    """The process may not have the real-time scheduling or the locked memory ``plant.realtime`` asks."""


@dataclass(frozen=True)
class Scheduling:
    """A thread's scheduling before :func:`acquire` changed it, to give back (:func:`restore`)."""

    policy: int
    priority: int
    locked: bool


def _libc():
    return ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)


def snapshot() -> Scheduling:
    """The calling thread's scheduling now (to :func:`restore` later)."""
    return Scheduling(os.sched_getscheduler(0), os.sched_getparam(0).sched_priority, False)


def acquire(mode: str, before: Scheduling | None = None) -> Scheduling:
    """What ``plant.realtime`` ``mode`` asks, for the calling thread: ``SCHED_FIFO`` at :data:`PRIORITY` and
    ``mlockall`` (nothing for ``ignore``).  Returns ``before`` (default: the scheduling now) with whether the memory
    was locked, for :func:`restore`.  :class:`RealtimeRefused` (one line) where the system refuses either."""
    if mode not in MODES:
        raise RealtimeRefused(f"plant.realtime: expected one of {', '.join(MODES)}, got {mode!r}")
    before = snapshot() if before is None else before
    if mode == "ignore":
        return before
    libc = _libc()
    if libc.mlockall(MCL_CURRENT | MCL_FUTURE) != 0:
        err = ctypes.get_errno()
        raise RealtimeRefused(f"plant.realtime {mode}: the memory could not be locked (mlockall: {os.strerror(err)}):"
                              " allow it (root, or 'memlock unlimited' in /etc/security/limits.conf), or set "
                              "plant.realtime: ignore")  # fmt: skip
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(min(PRIORITY, os.sched_get_priority_max(os.SCHED_FIFO))))
    except OSError as exc:
        libc.munlockall()
        raise RealtimeRefused(f"plant.realtime {mode}: real-time scheduling refused (SCHED_FIFO: {exc.strerror}): "
                              "allow it (root, or 'rtprio 99' in /etc/security/limits.conf), or set plant.realtime: "
                              "ignore") from None  # fmt: skip
    return Scheduling(before.policy, before.priority, True)


def restore(before: Scheduling | None) -> None:
    """Give the calling thread back the scheduling of ``before`` (:func:`snapshot`), and unlock the memory where
    :func:`acquire` locked it."""
    if before is None:
        return
    try:
        if (os.sched_getscheduler(0), os.sched_getparam(0).sched_priority) != (before.policy, before.priority):
            os.sched_setscheduler(0, before.policy, os.sched_param(before.priority))
    except OSError:
        pass
    if before.locked:
        _libc().munlockall()


def current() -> str:
    """The calling thread's scheduling, for a summary: ``SCHED_FIFO 98`` or ``SCHED_OTHER``."""
    names = {os.SCHED_OTHER: "SCHED_OTHER", os.SCHED_FIFO: "SCHED_FIFO", os.SCHED_RR: "SCHED_RR"}
    policy = os.sched_getscheduler(0)
    name = names.get(policy, str(policy))
    return f"{name} {os.sched_getparam(0).sched_priority}" if policy in (os.SCHED_FIFO, os.SCHED_RR) else name


__all__ = ["MODES", "PRIORITY", "RealtimeRefused", "Scheduling", "acquire", "current", "restore", "snapshot"]
