"""Live playback: a loopback meshcat server, the arm and its ghost, the run in real time.

with LoopbackServer(port=None) as server:      # python -m gid_pin.viz.viewer_server, 127.0.0.1 only
    play(robot, t, q, q_r, server.visualizer())
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import meshcat
import numpy as np
import zmq
from meshcat.transformations import translation_matrix

from ..dynamics.model import RobotModel
from ..errors import GIDError
from ..signals import signals_blocked
from .scene import PATH_ROOT, ArmScene, playback_frames


class _Window(meshcat.visualizer.ViewerWindow):
    """meshcat's window on a running server, with one REQ socket at a time.

    meshcat's own ViewerWindow connects twice at start and leaves the first socket to the garbage collector (a
    ResourceWarning at exit).  Here the socket it replaces is closed, and the URL request waits ``timeout`` s at
    most, so that the window can be built with Ctrl-C and SIGTERM held back (:meth:`LoopbackServer.visualizer`):
    a signal that lands while a socket is being made or swapped would leave that socket to the collector.
    """

    def __init__(self, zmq_url: str, timeout: float) -> None:
        self.server_proc = None
        self.zmq_url = zmq_url
        self.zmq_socket = None
        try:
            self.connect_zmq()
            self.zmq_socket.setsockopt(zmq.RCVTIMEO, max(1, int(timeout * 1000)))
            try:
                self.web_url = self.request_web_url()
            except zmq.Again:
                raise GIDError(f"the meshcat server did not answer within {timeout:g} s") from None
            # as meshcat does: a request before the browser's websocket connects breaks the server's receiver
            # callback until the window reconnects
            self.connect_zmq()
        except BaseException:
            self.close()
            raise

    def connect_zmq(self) -> None:
        old = self.zmq_socket
        self.zmq_socket = self.context.socket(zmq.REQ)
        if old is not None:
            old.close(linger=0)
        self.zmq_socket.connect(self.zmq_url)

    def close(self) -> None:
        if self.zmq_socket is not None:
            self.zmq_socket.close(linger=0)


class LoopbackServer:
    """``python -m gid_pin.viz.viewer_server`` in a subprocess; stops with the context."""

    def __init__(self, port: int | None = None, host: str = "127.0.0.1", timeout: float = 30.0):
        self.port, self.host, self.timeout = port, host, timeout
        self.proc: subprocess.Popen | None = None
        self.zmq_url = self.web_url = ""
        self._visualizers: list[meshcat.Visualizer] = []

    def __enter__(self) -> LoopbackServer:
        cmd = [sys.executable, "-m", "gid_pin.viz.viewer_server", "--host", self.host, "--parent", str(os.getpid())]
        if self.port is not None:
            cmd += ["--port", str(self.port)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + self.timeout
        while not (self.zmq_url and self.web_url):
            line = self.proc.stdout.readline()
            if not line:
                err = self.proc.stderr.read().strip().splitlines()
                self.__exit__()
                why = err[-1] if err else "no output"
                raise GIDError(f"the meshcat server did not start ({why}); pick another port with --port")
            if line.startswith("zmq_url="):
                self.zmq_url = line.split("=", 1)[1].strip()
            elif line.startswith("web_url="):
                self.web_url = line.split("=", 1)[1].strip()
            if time.monotonic() > deadline:
                self.__exit__()
                raise GIDError(f"the meshcat server did not start within {self.timeout:g} s")
        return self

    def visualizer(self) -> meshcat.Visualizer:
        # sockets that never wait on unsent messages: an interrupted request (Ctrl-C while a ``wait`` is pending)
        # must not keep the process from exiting once the server is gone
        meshcat.visualizer.ViewerWindow.context.setsockopt(zmq.LINGER, 0)
        with signals_blocked():  # every socket made here is closed by __exit__, whenever Ctrl-C comes
            vis = meshcat.Visualizer(window=_Window(self.zmq_url, self.timeout))
            self._visualizers.append(vis)
        return vis

    def __exit__(self, *exc) -> None:
        for vis in self._visualizers:  # closed here, not left to garbage collection at exit
            vis.window.close()
        self._visualizers.clear()
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        if self.proc is not None:
            for pipe in (self.proc.stdout, self.proc.stderr):
                if pipe is not None:
                    pipe.close()
        self.proc = None


def play(
    robot: RobotModel,
    t: np.ndarray,
    q: np.ndarray,
    q_r: np.ndarray,
    vis: meshcat.Visualizer,
    fps: float = 30.0,
    t_span: tuple[float, float] | None = None,
    speed: float = 1.0,
    task: tuple[np.ndarray, np.ndarray] | None = None,
) -> int:
    """Show the run in real time (``speed`` x), then leave it as an animation the viewer can replay.

    q, q_r: joint coordinates per logged row t (q_r None: no ghost); ``task``: a task run's (x_r, x), rows x 3 [m],
    drawn as the path, the trace and the moving target.  Returns the number of frames shown.
    """
    frames = playback_frames(t, fps, t_span)
    scene = ArmScene(robot, vis, ghost=q_r is not None)
    scene.frame_camera([robot.configuration(q[r]) for r in frames.rows[:: max(1, len(frames.rows) // 50)]],
                       None if task is None else task[0])  # fmt: skip
    if task is not None:
        scene.draw_task(*task)
    start = time.monotonic()
    for k, row in enumerate(frames.rows):
        delay = start + (frames.times[k] - frames.times[0]) / speed - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        scene.display(robot.configuration(q[row]), None if q_r is None else robot.configuration(q_r[row]))
        if task is not None:
            vis[f"{PATH_ROOT}/target"].set_transform(translation_matrix(task[0][row]))
    vis.set_animation(scene.animation(q, q_r, frames, None if task is None else task[0]), play=False)
    return len(frames.rows)


__all__ = ["LoopbackServer", "play"]
