"""A connection that cannot hang: the robot's host is tried in a child process before gid-sim connects.

pylibfranka's ``Robot(host)`` blocks inside C++ holding Python's GIL (measured: a host that accepts the TCP
connection and never answers keeps it there for good, and no other thread of the process runs, nor any signal
handler). So the first contact is made by a short child process (``python -c``, pylibfranka alone): it connects,
reads one state and prints the number of joints. The parent waits in Python, a few ms at a time, so that

- a host that does not answer within :data:`TIMEOUT` seconds is one line naming it (the child killed);
- Ctrl-C and SIGTERM act at once (the child killed, the signal handled as anywhere else);
- a host that sends garbage cannot take the machine's memory: the child's address space is capped at
  :data:`MEMORY_CAP` bytes (libfranka sizes a buffer from the header it reads).

Only a host that answered as a robot within the time is then connected to in the process itself.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time

from .spec import PlantError

#: how long the host has to answer: connect and one state [s]
TIMEOUT = 10.0
#: the probe's address-space limit [bytes]
MEMORY_CAP = 1 << 30

_CHILD = """
import sys
import pylibfranka as f
robot = f.Robot(sys.argv[1], f.RealtimeConfig.kIgnore)
state = robot.read_once()
print(len(state.q), flush=True)
"""


class HostSilent(PlantError):
    """The robot's host did not answer as a robot in time (or sent what libfranka could not read)."""


def _cap_memory() -> None:  # pragma: no cover - runs in the child
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


def probe(host: str, timeout: float | None = None) -> int:
    """The number of joints the robot at ``host`` reports, read by a child process within ``timeout`` [s];
    :class:`HostSilent` (one line naming the host) where it does not answer, fails or dies."""
    timeout = TIMEOUT if timeout is None else timeout
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, host], stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, preexec_fn=_cap_memory,
                            start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + timeout
    try:
        while proc.poll() is None:
            if time.monotonic() > deadline:
                raise HostSilent(f"plant.host {host}: no answer as a robot within {timeout:g} s (libfranka's "
                                 "connect and first state; is it the robot's or franky-sim's address?)")  # fmt: skip
            time.sleep(0.01)
    finally:
        if proc.poll() is None:
            proc.kill()
        out, err = proc.communicate()
    if proc.returncode != 0:
        lines = [ln for ln in err.decode(errors="replace").strip().splitlines() if ln.strip()]
        last = lines[-1] if lines else f"exit {proc.returncode}"
        if proc.returncode < 0 or "MemoryError" in last or "bad_alloc" in last:
            last = "it sent what libfranka could not read" if proc.returncode >= 0 else f"signal {-proc.returncode}"
        raise HostSilent(f"plant.host {host}: libfranka could not connect ({last[:200]})")
    try:
        return int(out.decode().strip().splitlines()[-1])
    except (ValueError, IndexError):
        raise HostSilent(f"plant.host {host}: libfranka could not read a state") from None


__all__ = ["HostSilent", "MEMORY_CAP", "TIMEOUT", "probe"]
