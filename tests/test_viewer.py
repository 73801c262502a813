"""Live playback: the meshcat server listens on loopback only; gid-sim --view serves and stops cleanly."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time

import pytest
from conftest import RP_CONFIG, RP_URDF

from gid_pin.viz.viewer import LoopbackServer


def listening_addresses(port: int) -> set[str]:
    """Local addresses in LISTEN state on a TCP port, from /proc/net/tcp and tcp6."""
    out = set()
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = open(name).read().splitlines()[1:]
        except FileNotFoundError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            addr, p = local.rsplit(":", 1)
            if state == "0A" and int(p, 16) == port:
                if len(addr) == 8:
                    out.add(socket.inet_ntop(socket.AF_INET, bytes.fromhex(addr)[::-1]))
                else:
                    raw = b"".join(bytes.fromhex(addr[i : i + 8])[::-1] for i in range(0, 32, 8))
                    out.add(socket.inet_ntop(socket.AF_INET6, raw))
    return out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _other_address() -> str | None:
    """An address of this machine that is not loopback, if it has one."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("10.255.255.255", 1))
            addr = s.getsockname()[0]
        except OSError:
            return None
    return None if addr.startswith("127.") else addr


def test_server_listens_on_loopback_only():
    port = _free_port()
    with LoopbackServer(port) as server:
        assert server.web_url == f"http://127.0.0.1:{port}/static/"
        assert listening_addresses(port) == {"127.0.0.1"}
        with socket.create_connection(("127.0.0.1", port), timeout=5):
            pass
        other = _other_address()
        if other is not None:
            with pytest.raises(OSError):
                socket.create_connection((other, port), timeout=2).close()
    time.sleep(0.2)
    assert listening_addresses(port) == set()


def test_a_busy_port_is_a_clear_error():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        from gid_pin.errors import GIDError

        with pytest.raises(GIDError, match="--port"):
            LoopbackServer(port).__enter__()


def test_ctrl_c_at_any_moment_of_connecting_leaves_no_socket_to_the_collector():
    """Ctrl-C at 60 moments spread over the making of a visualizer: no "Unclosed socket" at collection.

    Each Ctrl-C comes from a timer, as from a terminal: between any two bytecodes of meshcat's and pyzmq's code.
    Before the window was built with Ctrl-C held back, a Ctrl-C between the making of a socket and its swap left
    one to the garbage collector (CI, 2026-12-17: 1 run in a few hundred).
    """
    import gc
    import warnings

    def interrupt(signum, frame):
        signal.raise_signal(signal.SIGINT)

    old = signal.signal(signal.SIGALRM, interrupt)
    interrupted = 0
    try:
        with LoopbackServer(_free_port()) as server, warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ResourceWarning)
            start = time.perf_counter()
            server.visualizer()
            span = time.perf_counter() - start  # how long one takes on this machine, now
            for k in range(60):
                try:
                    signal.setitimer(signal.ITIMER_REAL, 1e-6 + span * 1.5 * k / 60)
                    server.visualizer()
                    time.sleep(span * 1.5)  # a timer that fires after the visualizer is made lands here
                except KeyboardInterrupt:
                    interrupted += 1
                finally:
                    signal.setitimer(signal.ITIMER_REAL, 0)
                gc.collect()
            unclosed = [str(w.message) for w in caught if issubclass(w.category, ResourceWarning)]
    finally:
        signal.signal(signal.SIGALRM, old)
    assert unclosed == []
    assert interrupted == 60  # every Ctrl-C reached the caller, none was swallowed by the holding back


def _start_view(tmp_path, port: int, duration: float = 0.2) -> tuple[subprocess.Popen, list[str]]:
    """gid-sim --view on the RP arm, read up to its "meshcat" line; (the process, the lines read)."""
    cmd = [sys.executable, "-W", "error::ResourceWarning", "-m", "gid_pin.cli", "--urdf", str(RP_URDF), "--config",
           str(RP_CONFIG),
           "--set", f"simulation.duration={duration}", "--out", str(tmp_path / "run"), "--no-plots", "--view",
           "--port", str(port)]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            proc.kill()
            raise AssertionError(f"gid-sim exited early: {proc.stderr.read()}")
        lines.append(line)
        if line.startswith("meshcat"):
            break
    return proc, lines


def test_gid_sim_view_serves_on_loopback_and_stops_on_ctrl_c(tmp_path):
    port = _free_port()
    proc, lines = _start_view(tmp_path, port)
    try:
        assert f"http://127.0.0.1:{port}/static/" in lines[-1] and "127.0.0.1 only" in lines[-1]
        assert listening_addresses(port) == {"127.0.0.1"}
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)  # generous: a loaded machine
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "stopped" in out
    assert err == "", err  # no warning either (a ResourceWarning is an error in this process)
    assert (tmp_path / "run" / "summary.json").is_file()


def test_view_plays_the_run_to_a_real_browser(tmp_path):
    """A headless Chromium connects to the printed URL; the run plays and the arm is drawn."""
    import numpy as np
    from browser import Page, colour_fraction, require_chromium
    from test_scene import BLUE, ORANGE

    require_chromium()
    proc, lines = _start_view(tmp_path, _free_port(), duration=1.0)
    try:
        url = lines[-1].split()[1]
        with Page(url) as page:

            def drawn(shot):
                return colour_fraction(shot, ORANGE) > 5e-4 and colour_fraction(shot, BLUE) > 2e-3

            shot = page.screenshot_until(drawn, "the live arm", tmp_path / "live.png")
        assert colour_fraction(shot, ORANGE) > 5e-4 and colour_fraction(shot, BLUE) > 2e-3
        played = proc.stdout.readline() + proc.stdout.readline()
        assert "played" in played, played
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)  # generous: a loaded machine
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0 and "Traceback" not in err
    assert np.isfinite(shot).all()


def _children(pid: int) -> list[int]:
    """The pids whose parent is pid (from /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = open(f"/proc/{d}/stat").read()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d))
    return out


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_the_viewer_server_dies_with_gid_sim(tmp_path, sig):
    """Killing gid-sim --view (even with SIGKILL, which runs no cleanup) takes its meshcat server with it."""
    port = _free_port()
    proc, _ = _start_view(tmp_path, port)
    try:
        servers = _children(proc.pid)
        assert servers and listening_addresses(port) == {"127.0.0.1"}
        proc.send_signal(sig)
        proc.wait(60)
        err = proc.stderr.read()
        if sig == signal.SIGTERM:  # one line, the truth: the run was written before it was played
            assert err.splitlines() == [f"gid-sim: terminated (SIGTERM); the run in {tmp_path / 'run'} was already "
                                        "written whole"], err  # fmt: skip
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and (any(os.path.exists(f"/proc/{p}") for p in servers)
                                                or listening_addresses(port)):  # fmt: skip
            time.sleep(0.1)
        alive = [p for p in servers if os.path.exists(f"/proc/{p}")]
        assert not alive and listening_addresses(port) == set(), (alive, listening_addresses(port))
    finally:
        if proc.poll() is None:
            proc.kill()
