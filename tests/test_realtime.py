"""plant.realtime (gid_pin/sim/plants/realtime.py): the loop's thread SCHED_FIFO and its memory locked where the
system allows it, given back when the robot is released; one line naming what was refused where it does not."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from gid_pin.sim.plants import realtime as rt

ROOT_USER = os.geteuid() == 0


@pytest.mark.skipif(not ROOT_USER, reason="real-time scheduling needs root or rtprio here")
def test_fifo_schedules_the_calling_thread_and_restore_gives_it_back():
    # in a child process: the test's own process keeps its scheduling whatever happens
    code = ("from gid_pin.sim.plants import realtime as rt; import os\n"
            "os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))\n"  # as a fresh process (pytest may not be)
            "before = rt.current(); s = rt.acquire('fifo'); during = rt.current()\n"
            "locked = [l for l in open('/proc/self/status') if l.startswith('VmLck')][0].split()[1]\n"
            "rt.restore(s); after = rt.current()\n"
            "print(before, '|', during, '|', int(locked) > 0, '|', after)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    before, during, locked, after = (x.strip() for x in out.stdout.split("|"))
    assert before == after == "SCHED_OTHER"
    assert during == f"SCHED_FIFO {rt.PRIORITY}" and locked == "True"


def test_ignore_asks_nothing():
    before = rt.snapshot()
    assert rt.acquire("ignore") == before and not before.locked
    rt.restore(before)
    assert rt.snapshot() == before


def test_an_unknown_mode_is_one_line():
    with pytest.raises(rt.RealtimeRefused, match=r"plant.realtime: expected one of ignore, fifo, enforce, got 'rt'"):
        rt.acquire("rt")


@pytest.mark.skipif(not ROOT_USER, reason="needs root to become an unprivileged user")
def test_a_process_without_the_rights_is_refused_in_one_line_with_nothing_half_set():
    # (the other refusal, the memory locked and SCHED_FIFO refused, needs a memlock limit above this container's
    # hard limit of 8 MiB: not tried here)
    memlock, refused = 1 << 20, "memory could not be locked"
    # as nobody (no CAP_IPC_LOCK, no CAP_SYS_NICE, the default memlock and rtprio limits)
    code = ("import resource, os, ctypes.util\n"
            "from gid_pin.sim.plants import realtime as rt\n"
            "os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))\n"  # as a fresh process (pytest may not be)
            "resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))\n"
            f"resource.setrlimit(resource.RLIMIT_MEMLOCK, ({memlock}, {memlock}))\n"
            "rt._libc()\n"
            "os.setgid(65534); os.setuid(65534)\n"
            "try:\n    rt.acquire('fifo')\nexcept rt.RealtimeRefused as e:\n    print(e)\n"
            "print(rt.current(), [l for l in open('/proc/self/status') if l.startswith('VmLck')][0].split()[1])")
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=env)
    assert out.returncode == 0, out.stderr
    refusal, state = out.stdout.strip().splitlines()
    assert refusal.startswith("plant.realtime fifo: ") and "plant.realtime: ignore" in refusal
    assert refused in refusal
    assert state == "SCHED_OTHER 0"  # no lock kept (the memory locked before the refused scheduling is unlocked)
