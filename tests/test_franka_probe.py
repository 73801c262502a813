"""A connection that cannot hang (gid_pin/sim/plants/franka_probe.py): a host that accepts and never answers, one
that sends garbage, and one that refuses are each one line naming the host within the probe's time; Ctrl-C while
gid-sim connects ends it at once. The hosts are servers of this test on loopback."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
from conftest import ROOT

from gid_pin.sim.plants import franka_probe
from gid_pin.sim.plants.franka_probe import HostSilent, probe

CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


@pytest.fixture(autouse=True)
def _pylibfranka():
    try:
        import pylibfranka  # noqa: F401
    except ImportError:
        if CI:
            raise
        pytest.skip("pylibfranka is not installed (pip install -e '.[franka]')")


class Server:
    """A TCP server on 127.0.0.X:1337 (libfranka's command port) that does ``behave(conn)`` with each connection."""

    def __init__(self, behave):
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        for x in range(61, 250, 5):
            try:
                self.sock.bind((f"127.0.0.{x}", 1337))
                break
            except OSError:
                continue
        self.host = self.sock.getsockname()[0]
        self.sock.listen(8)
        self.behave, self.conns, self.stop = behave, [], False
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        self.sock.settimeout(0.2)
        while not self.stop:
            try:
                c, _ = self.sock.accept()
            except OSError:
                continue
            self.conns.append(c)
            threading.Thread(target=self.behave, args=(c,), daemon=True).start()

    def close(self):
        self.stop = True
        for c in self.conns:
            c.close()
        self.sock.close()


def _silent(conn):
    time.sleep(60)


def _garbage(conn):
    try:
        conn.sendall(b"\x01\x00\x00\x00" + b"\xf0\xff\xff\x0f" + b"\x00" * 4)  # a header claiming 0x0ffffff0 bytes
        conn.sendall(os.urandom(65536))
    except OSError:
        pass
    time.sleep(60)


@pytest.mark.parametrize("behave", [_silent, _garbage])
def test_a_host_that_does_not_answer_as_a_robot_is_one_line_within_the_time(behave):
    srv = Server(behave)
    try:
        t0 = time.monotonic()
        with pytest.raises(HostSilent, match=f"plant.host {srv.host}") as err:
            probe(srv.host, timeout=2.0)
        assert time.monotonic() - t0 < 4.0
        assert "\n" not in str(err.value)
    finally:
        srv.close()


def test_a_refusing_host_is_one_line():
    with pytest.raises(HostSilent, match="libfranka could not connect"):
        probe("127.0.0.254", timeout=5.0)


def test_gid_sim_on_a_silent_host_ends_in_one_line(tmp_path, capsys, monkeypatch):
    from gid_pin.cli import main

    monkeypatch.setattr(franka_probe, "TIMEOUT", 2.0)
    srv = Server(_silent)
    try:
        t0 = time.monotonic()
        rc = main(["--robot", "fr3", "--config", "fr3", "--out", str(tmp_path / "run"), "--no-plots", "--set",
                   "plant.engine=franka", "--set", f"plant.host={srv.host}"])  # fmt: skip
        err = capsys.readouterr().err
        assert rc == 2 and len(err.strip().splitlines()) == 1, err
        assert f"plant.host {srv.host}" in err and "no answer" in err
        assert time.monotonic() - t0 < 6.0
        assert not (tmp_path / "run").exists()
    finally:
        srv.close()


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_and_sigterm_while_connecting_end_gid_sim_at_once(tmp_path, sig, code):
    srv = Server(_silent)
    try:
        exe = os.path.join(os.path.dirname(sys.executable), "gid-sim")
        proc = subprocess.Popen([exe, "--robot", "fr3", "--config", str(ROOT / "configs" / "fr3.yaml"), "--out",
                                 str(tmp_path / "run"), "--no-plots", "--set", "plant.engine=franka", "--set",
                                 f"plant.host={srv.host}"], stderr=subprocess.PIPE, text=True)  # fmt: skip
        deadline = time.monotonic() + 30
        while not srv.conns and time.monotonic() < deadline:  # gid-sim has loaded and is connecting
            time.sleep(0.05)
        assert srv.conns, "gid-sim never connected"
        time.sleep(0.3)
        t0 = time.monotonic()
        proc.send_signal(sig)
        rc = proc.wait(10)
        print(f"ended {time.monotonic() - t0:.3f} s after the signal")
        assert time.monotonic() - t0 < 1.0
        assert rc == code, proc.stderr.read()
        assert not (tmp_path / "run").exists()
    finally:
        if proc.poll() is None:
            proc.kill()
        srv.close()
