"""``--html`` and ``--view`` of a run, for ``gid-sim`` and ``gid-sim view``: the arguments, their checks before any
work is done, the HTML export and the live meshcat server on loopback."""

from __future__ import annotations

import argparse
import math
import os
import signal
import socket
import time
from pathlib import Path

from ..errors import GIDError
from ..limits import MAX_FRAMES, echo
from .common import RUN_FILES
from .rundir import WriteError, write_error


def playback_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--html", metavar="FILE", help="write a self-contained HTML playback (works offline from file://)")
    p.add_argument("--fps", type=float, default=30.0, help="playback frame rate [1/s] (default 30)")
    p.add_argument("--t-span", metavar="START,END", help="time span to play [s] (default: the whole run)")
    p.add_argument("--port", type=int, help="meshcat web port for --view (default: the first free one from 7000)")


def t_span(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        raise GIDError(f"--t-span: expected START,END in seconds, e.g. 0,10, got {echo(text)}") from None
    if not (math.isfinite(a) and math.isfinite(b) and 0 <= a < b):
        raise GIDError(f"--t-span: expected finite times 0 <= START < END [s], got {echo(text)}")
    return a, b


def check_playback_args(args, out: Path | None = None, duration: float | None = None) -> None:
    """Fail on bad --html/--fps/--t-span/--port before any work is done (``duration``: the run's, when known)."""
    span = t_span(args.t_span)
    if not (math.isfinite(args.fps) and args.fps > 0):
        raise GIDError(f"--fps: expected a finite frame rate > 0 [1/s], got {args.fps}")
    if span is not None and duration is not None and span[1] > duration + 1e-9:
        raise GIDError(f"--t-span: expected END <= the run's duration {duration:g} s, got {echo(args.t_span)}")
    length = (span[1] - span[0]) if span is not None else duration
    playing = bool(args.html) or getattr(args, "view", False) or getattr(args, "serve", False)
    if playing and length is not None and length * args.fps + 1 > MAX_FRAMES:
        raise GIDError(f"--fps: at most {MAX_FRAMES} frames (limits.MAX_FRAMES): {length:g} s at {args.fps:g} fps "
                       f"is {int(length * args.fps) + 1}; lower --fps or shorten --t-span")  # fmt: skip
    if args.html:
        html = Path(args.html)
        if html.is_dir() or args.html.endswith(os.sep):
            raise GIDError(f"--html {args.html}: expected a file name, got a directory")
        parent = html.resolve().parent
        in_run = out is not None and parent == out.resolve()
        if not parent.is_dir() and not in_run:
            raise GIDError(f"--html {args.html}: expected a file in an existing directory (or in the --out directory)")
        if in_run and html.name in RUN_FILES:
            raise GIDError(f"--html {args.html}: expected a file that is not one of the run's own outputs "
                           f"({', '.join(RUN_FILES)})")  # fmt: skip
        if not in_run and not os.access(parent, os.W_OK):
            raise WriteError(f"cannot write {args.html}: {parent} is not writable")
    if args.port is not None:
        if not 0 < args.port < 65536:
            raise GIDError(f"--port: expected a TCP port 1..65535, got {args.port}")
        if getattr(args, "view", False) or getattr(args, "serve", False):
            with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
                try:
                    sock.bind(("127.0.0.1", args.port))
                except OSError as exc:
                    raise GIDError(f"--port {args.port}: expected a free port on 127.0.0.1 ({exc.strerror})") from None


def check_meshes(args, robot) -> None:
    """With --html or --view, every mesh is found (and confined) before the simulation."""
    if args.html or getattr(args, "view", False) or getattr(args, "serve", False):
        from ..viz.scene import check_meshes

        robot.allow_mesh_outside = bool(getattr(args, "allow_mesh_outside", False))
        check_meshes(robot, robot.allow_mesh_outside)


def playback(args, robot, t, q, q_r, out_lines: list[str], html_path: Path | None = None, task=None) -> None:
    """--html and --view for a run (q, q_r joint coordinates per logged row t; q_r None: no ghost); html_path: where
    to write --html; task: a task run's (x_r, x), drawn as its path and trace."""
    span = t_span(args.t_span)
    if args.html:
        from ..viz.scene import export_html

        target = html_path or Path(args.html)
        try:
            frames = export_html(robot, t, q, q_r, target, args.fps, span, title=f"gid_pin: {Path(robot.source).name}",
                                 task=task)  # fmt: skip
        except OSError as exc:
            raise write_error(args.html, exc) from None
        out_lines.append(f"wrote             {args.html} ({len(frames.rows)} frames at {args.fps:g} fps)")
    if getattr(args, "view", False) or getattr(args, "serve", False):
        serve(args, robot, t, q, q_r, span, out_lines, task)


def serve(args, robot, t, q, q_r, span, out_lines, task=None) -> None:
    from ..viz.viewer import LoopbackServer, play

    for line in out_lines:
        print(line)
    out_lines.clear()
    server = LoopbackServer(args.port).__enter__()
    try:
        print(f"meshcat           {server.web_url} (listening on 127.0.0.1 only; --port P picks another port)")
        print("                  open it in a browser; the run plays when it connects. Ctrl-C stops.", flush=True)
        vis = server.visualizer()
        vis.wait()
        n = play(robot, t, q, q_r, vis, args.fps, span, task=task)
        print(f"played            {n} frames; replay from the viewer's Animations menu. Ctrl-C stops.", flush=True)
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print("stopped", flush=True)
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not interrupt the cleanup
        server.__exit__()
        signal.signal(signal.SIGINT, signal.default_int_handler)


def without_view(args):
    return argparse.Namespace(**{**vars(args), "view": False, "serve": False})


def only_view(args):
    return argparse.Namespace(**{**vars(args), "html": None})


__all__ = ["check_meshes", "check_playback_args", "only_view", "playback", "playback_args", "serve", "t_span",
           "without_view"]  # fmt: skip
