"""Headless Chromium for the tests, driven over the DevTools protocol: wait on a condition, then look.

A test never waits a fixed (virtual) time: :class:`Page` polls a JavaScript condition, or
screenshots until a pixel condition holds, with a generous deadline that only a hung
browser reaches.  The DevTools websocket is opened with tornado (already a dependency of
meshcat), on 127.0.0.1.
"""

from __future__ import annotations

import asyncio
import base64
import io
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run",
         "--disable-component-update", "--disable-sync", "--hide-scrollbars"]  # fmt: skip
DEADLINE = 120.0  #: [s] what a condition may take on a loaded machine before the test fails


def chromium() -> str | None:
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def require_chromium():
    """The browser, or a skip outside CI; in CI (CI=true) a missing browser is a failure."""
    import pytest

    path = chromium()
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; .ci/run installs Debian's chromium")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return path


def _group_alive(pgid: int) -> bool:
    """Whether a process of the group is still running (zombies, which write nothing, do not count)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False


class Page:
    """One headless Chromium with one page, opened on ``url`` (use as a context manager)."""

    def __init__(self, url: str, size=(800, 600)):
        self._profile = tempfile.TemporaryDirectory()
        cmd = [require_chromium(), *FLAGS, f"--user-data-dir={self._profile.name}",
               f"--window-size={size[0]},{size[1]}", "--remote-debugging-address=127.0.0.1",
               "--remote-debugging-port=0", "about:blank"]  # fmt: skip
        # its own process group: the renderer, GPU and crashpad children are stopped with it (close)
        self._proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                      start_new_session=True)  # fmt: skip
        self._loop = asyncio.new_event_loop()
        self._id = 0
        try:
            port = self._devtools_port()
            ws_url = self._page_target(port)
            from tornado.websocket import websocket_connect

            self._ws = self._run(lambda: websocket_connect(ws_url, max_message_size=256 * 2**20))
            self.call("Page.enable")
            # the viewport is the window size (a headless window's own viewport is smaller)
            self.call("Emulation.setDeviceMetricsOverride", width=size[0], height=size[1], deviceScaleFactor=1,
                      mobile=False)  # fmt: skip
            self.call("Page.navigate", url=url)
            self.wait_for("document.readyState === 'complete' && location.href !== 'about:blank'", "the page to load")
        except BaseException:
            self.close()
            raise

    def _devtools_port(self) -> int:
        start = time.monotonic()
        seen = []
        while time.monotonic() - start < DEADLINE:
            line = self._proc.stderr.readline()
            if not line and self._proc.poll() is not None:
                break
            seen.append(line)
            m = re.search(r"DevTools listening on ws://127\.0\.0\.1:(\d+)/", line)
            if m:
                return int(m.group(1))
        raise AssertionError(f"chromium did not start its DevTools server: {''.join(seen)[-500:]}")

    def _page_target(self, port: int) -> str:
        """The websocket URL of the browser's page, polled until the DevTools HTTP endpoint answers with one."""
        start, last = time.monotonic(), None
        while time.monotonic() - start < DEADLINE:
            try:
                targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30).read())
                pages = [t["webSocketDebuggerUrl"] for t in targets if t.get("type") == "page"]
                if pages:
                    return pages[0]
            except OSError as exc:  # not listening yet, or reset while starting
                last = exc
            time.sleep(0.1)
        raise AssertionError(f"chromium's DevTools endpoint gave no page in {DEADLINE:g} s ({last})")

    def _run(self, awaitable):
        """Await a tornado future inside this page's own event loop (futures are made where awaited)."""

        async def inner():
            return await asyncio.wait_for(awaitable(), DEADLINE)

        return self._loop.run_until_complete(inner())

    def call(self, method: str, **params) -> dict:
        """One DevTools command; its result (events in between are skipped)."""
        self._id += 1
        msg_id = self._id
        self._ws.write_message(json.dumps({"id": msg_id, "method": method, "params": params}))
        while True:
            raw = self._run(self._ws.read_message)
            if raw is None:
                raise AssertionError(f"chromium closed the DevTools connection during {method}")
            msg = json.loads(raw)
            if msg.get("id") == msg_id:
                if "error" in msg:
                    raise AssertionError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (None when it throws)."""
        try:
            res = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        except AssertionError:  # no execution context yet (a navigation is committing)
            return None
        if "exceptionDetails" in res:
            return None
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str, what: str, deadline: float = DEADLINE) -> None:
        """Poll until the expression is truthy."""
        start = time.monotonic()
        while not self.evaluate(expression):
            if time.monotonic() - start > deadline:
                raise AssertionError(f"timed out after {deadline:g} s waiting for {what} ({expression})")
            time.sleep(0.05)

    def screenshot(self, out: Path | None = None) -> np.ndarray:
        """The page's pixels (RGB); also saved to ``out`` when given."""
        png = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        if out is not None:
            Path(out).write_bytes(png)
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)

    def screenshot_until(self, condition: Callable[[np.ndarray], bool], what: str, out: Path | None = None,
                         deadline: float = DEADLINE) -> np.ndarray:  # fmt: skip
        """Screenshots until ``condition(pixels)`` holds; the first one that does."""
        start = time.monotonic()
        while True:
            try:
                shot = self.screenshot(out)
            except AssertionError:  # e.g. "Not attached to an active page" while a navigation commits
                shot = None
            if shot is not None and condition(shot):
                return shot
            if time.monotonic() - start > deadline:
                raise AssertionError(f"timed out after {deadline:g} s waiting for {what}")
            time.sleep(0.1)

    def close(self) -> None:
        ws = getattr(self, "_ws", None)
        if ws is not None:
            ws.close()
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        # Chromium's children can outlive it for a moment and still write into the profile: stop the whole
        # group, and remove the profile only once none of it is left (else rmtree races them: ENOTEMPTY)
        deadline = time.monotonic() + 30
        while _group_alive(self._proc.pid) and time.monotonic() < deadline:
            try:
                os.killpg(self._proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                break
            time.sleep(0.05)
        self._proc.stderr.close()
        self._loop.close()
        shutil.rmtree(self._profile.name, ignore_errors=True)
        self._profile.cleanup()

    def __enter__(self) -> Page:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


#: the meshcat viewer of the page has loaded the recorded animation
ANIMATION_LOADED = "typeof viewer !== 'undefined' && viewer.animator.actions.length > 0"


def seek(page: Page, t: float) -> None:
    """Pause the page's meshcat animation at time t [s] (it renders on the next frame)."""
    page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({float(t)}); true")


def colour_fraction(pixels: np.ndarray, rgb: tuple[int, int, int], tol: int = 40) -> float:
    """Fraction of pixels within ``tol`` (per channel) of the colour rgb."""
    close = np.all(np.abs(pixels - np.array(rgb)) <= tol, axis=-1)
    return float(close.mean())
