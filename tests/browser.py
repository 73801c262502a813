"""Headless Chromium for the tests: screenshots of a page, and the colours in them."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run",
         "--disable-component-update", "--disable-sync", "--hide-scrollbars"]  # fmt: skip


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


def screenshot(url: str, out: Path, budget_ms: int, size=(800, 600), timeout: float = 120) -> np.ndarray:
    """Load url, let ``budget_ms`` of virtual time pass (animations run), save a PNG; returns its RGB pixels."""
    with tempfile.TemporaryDirectory() as profile:
        cmd = [require_chromium(), *FLAGS, f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
               f"--virtual-time-budget={budget_ms}", f"--screenshot={out}", url]  # fmt: skip
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert out.is_file(), f"chromium wrote no screenshot (exit {proc.returncode}): {proc.stderr[-500:]}"
    return np.asarray(Image.open(out).convert("RGB"), dtype=int)


def colour_fraction(pixels: np.ndarray, rgb: tuple[int, int, int], tol: int = 40) -> float:
    """Fraction of pixels within ``tol`` (per channel) of the colour rgb."""
    close = np.all(np.abs(pixels - np.array(rgb)) <= tol, axis=-1)
    return float(close.mean())
