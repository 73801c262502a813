"""A PNG of a gid-sim HTML playback at a given animation time, from headless Chromium.

    python examples/screenshot.py runs/rp/rp.html docs/img/rp_playback.png --at 12 [--size 900,600]

Chromium (Debian's ``chromium``) loads the file from file:// and lets ``--at`` seconds of
virtual time pass, so the animation has played that far, then saves the screenshot.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run",
         "--disable-component-update", "--disable-sync", "--hide-scrollbars"]  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("html", type=Path)
    ap.add_argument("png", type=Path)
    ap.add_argument("--at", type=float, default=5.0, help="animation time of the picture [s]")
    ap.add_argument("--size", default="900,600", help="window size WIDTH,HEIGHT [px]")
    args = ap.parse_args(argv)
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        print("screenshot.py: error: chromium is not installed (apt-get install chromium)", file=sys.stderr)
        return 2
    if not args.html.is_file():
        print(f"screenshot.py: error: {args.html}: no such file", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([browser, *FLAGS, f"--user-data-dir={profile}", f"--window-size={args.size}",
                        f"--virtual-time-budget={int(args.at * 1000)}", f"--screenshot={args.png.resolve()}",
                        args.html.resolve().as_uri()], capture_output=True, timeout=300, check=False)  # fmt: skip
    if not args.png.is_file():
        print("screenshot.py: error: chromium wrote no screenshot", file=sys.stderr)
        return 1
    print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
