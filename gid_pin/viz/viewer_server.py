"""meshcat's server, listening on loopback only.

meshcat's own ``meshcat-server`` binds its web server (port 7000) to every interface:
``ZMQWebSocketBridge`` calls ``app.listen(port)`` with no address, whatever ``host`` says.
:class:`LoopbackBridge` passes the address.  Run as ``python -m gid_pin.viz.viewer_server
[--port P] [--host 127.0.0.1]``; it prints ``zmq_url=...`` and ``web_url=...`` and serves
until it is stopped.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

from meshcat.servers.zmqserver import ZMQWebSocketBridge

LOOPBACK = "127.0.0.1"


class LoopbackBridge(ZMQWebSocketBridge):
    """meshcat's bridge with the web server bound to ``host`` (127.0.0.1 by default), not to all interfaces."""

    def __init__(self, host: str = LOOPBACK, port: int | None = None):
        self._bind = host
        super().__init__(host=host, port=port)

    def make_app(self):
        app = super().make_app()
        listen = app.listen

        def listen_on_host(port, **kw):
            return listen(port, address=self._bind, **kw)

        app.listen = listen_on_host
        return app


def die_with_parent(parent: int | None) -> None:
    """Ask Linux to send this process SIGTERM when its parent dies (PR_SET_PDEATHSIG), so a server
    never outlives the gid-sim that started it, whether that one exits, is killed (SIGKILL
    included) or crashes.  If the parent is already gone, exit now.  Elsewhere: nothing."""
    if sys.platform.startswith("linux"):
        import ctypes

        PR_SET_PDEATHSIG = 1
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the parent's cleanup remains
            pass
    if parent is not None and os.getppid() != parent:
        sys.exit(0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m gid_pin.viz.viewer_server", description=__doc__.split("\n\n")[0])
    p.add_argument("--port", type=int, help="web port (default: the first free one from 7000)")
    p.add_argument("--host", default=LOOPBACK, help="address to listen on (default 127.0.0.1)")
    p.add_argument("--parent", type=int, help="exit with this process (the pid of the gid-sim that started it)")
    args = p.parse_args(argv)
    die_with_parent(args.parent)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # stop the loop cleanly: ports are released
    try:
        bridge = LoopbackBridge(args.host, args.port)
    except OSError as exc:
        print(f"error: cannot listen on {args.host}:{args.port}: {exc.strerror or exc}", file=sys.stderr, flush=True)
        return 2
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
