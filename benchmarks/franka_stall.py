"""The robot path under a busy machine and a frozen gid-sim, on franky-sim's FR3 through pylibfranka.

Each run starts a fresh franky-sim on a free loopback address, runs ``gid-sim --robot fr3 --config CONFIG`` on it
as a user does (a subprocess), and, as asked, keeps both cores busy beside it (``--load 2``: two ``yes >
/dev/null``) and freezes gid-sim for ``--freeze`` seconds every ``--every`` seconds of wall time (SIGSTOP /
SIGCONT), the stall of the issue "A robot that never runs away". It prints one line a run: the status, the
message, the largest error of the last ``--tail`` seconds (joint [rad] or task [m]), the median over the last
5 s, the lost ticks and the tick's compute p99 / max.

    python benchmarks/franka_stall.py --config fr3 --runs 5 --duration 20 --freeze 0.1 --every 0.7
    python benchmarks/franka_stall.py --config fr3 --runs 10 --duration 30 --load 2
    python benchmarks/franka_stall.py --config fr3_task --runs 10 --duration 30 --load 2

Needs ``pip install -e '.[franka]'``. A measurement, not a test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np


def free_loopback() -> str:
    for x in range(31, 250, 3):
        host = f"127.0.0.{x}"
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            try:
                s.bind((host, 1337))
            except OSError:
                continue
        return host
    raise RuntimeError("no free loopback address")


def start_sim(host: str) -> subprocess.Popen:
    exe = Path(sys.executable).with_name("franky-sim")
    proc = subprocess.Popen([str(exe), "-s", "mujoco", "--hostname", host], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)  # fmt: skip
    for line in proc.stdout:
        if "Connect to the server" in line:
            threading.Thread(target=lambda: [None for _ in proc.stdout], daemon=True).start()  # drain
            return proc
    raise RuntimeError("franky-sim did not start")


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def tail_errors(run: Path, tail: float) -> tuple[float, float]:
    """(max, median over the last 5 s) of |e| over the last ``tail`` seconds of trajectory.csv."""
    with open(run / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], np.array(rows[1:], dtype=float)
    t = body[:, head.index("t")]
    pairs = [(i, head.index(h.replace("x[", "x_r[", 1))) for i, h in enumerate(head) if h.startswith("x[")]
    pairs = pairs or [(i, head.index(h.replace("q[", "q_r[", 1))) for i, h in enumerate(head) if h.startswith("q[")]
    e = np.linalg.norm(np.stack([body[:, i] - body[:, j] for i, j in pairs], axis=1), axis=1)
    end = t[-1]
    return float(np.max(e[t >= end - tail])), float(np.median(e[t >= end - 5.0]))


#: fr3.xml's joints (franky-sim's scene): armature, damping, frictionloss (docs/identify.md's table)
FR3_XML = {"armature": [0.195] * 4 + [0.074] * 3, "viscous": [0.21] * 7,
           "coulomb": [1.137] * 4 + [0.763, 0.44, 0.248]}  # fmt: skip


def identified(out: Path, text: str) -> str:
    """The largest relative error of each parameter against fr3.xml's, or the run's last lines."""
    import yaml

    try:
        joints = yaml.safe_load((out / "identified.yaml").read_text())["joints"]
    except (OSError, KeyError, TypeError, ValueError):
        return "  no identified.yaml: " + " | ".join(text.strip().splitlines()[-3:])
    worst = {}
    for key, truth in FR3_XML.items():
        got = [joints[j][key] for j in joints]
        worst[key] = max(abs(g - w) / w for g, w in zip(got, truth, strict=True))
    return "  " + ", ".join(f"{k} within {100 * v:.1f} %" for k, v in worst.items()) + " | " + " | ".join(
        line for line in text.strip().splitlines() if "lost" in line or "held-out" in line)


def collision(summary: dict) -> str:
    """The collision detector's peak |r - r_b| over its threshold (the largest joint's) and its events."""
    c = summary.get("safety", {}).get("collision")
    if not c or not c.get("peak"):
        return ""
    ratio = max(p / t for p, t in zip(c["peak"], c["threshold"], strict=True))
    return f" collision peak/threshold {ratio:.3f}, events {len(c['events'])}"


def one_run(args, k: int) -> str:
    host = free_loopback()
    sim = start_sim(host)
    out = Path(tempfile.mkdtemp(prefix="stall-")) / "run"
    sets = ["--set", "plant.engine=franka", "--set", f"plant.host={host}", *sum((["--set", s] for s in args.set), [])]
    if args.identify:  # the docs' command (docs/identify.md), its two excitations of --duration each
        cmd = [str(Path(sys.executable).with_name("gid-sim")), "identify", "--robot", "fr3", "--config", args.config,
               "--out", str(out), *sets, "--speed-fraction", str(args.speed_fraction), "--duration",
               str(args.duration)]  # fmt: skip
    else:
        cmd = [str(Path(sys.executable).with_name("gid-sim")), "--robot", "fr3", "--config", args.config, "--out",
               str(out), "--no-plots", "--quiet", *sets, "--set", f"simulation.duration={args.duration}"]
    load = [subprocess.Popen(["yes"], stdout=subprocess.DEVNULL) for _ in range(args.load)]
    try:
        began = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        freezes = 0
        if args.freeze > 0:
            time.sleep(args.start)
            while proc.poll() is None:
                time.sleep(args.every)
                if proc.poll() is not None:
                    break
                os.kill(proc.pid, signal.SIGSTOP)
                time.sleep(args.freeze)
                os.kill(proc.pid, signal.SIGCONT)
                freezes += 1
        text = proc.communicate()[0]
        wall = time.perf_counter() - began
    finally:
        for p in load:
            p.kill()
            p.wait()
        stop(sim)
    if args.identify:
        return f"run {k}: exit {proc.returncode} wall {wall:.1f} s\n" + identified(out, text)
    try:
        summary = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return f"run {k}: exit {proc.returncode}, no summary: {text.strip().splitlines()[-1:]}"
    worst, median = tail_errors(out, args.tail)
    plant = summary.get("plant", {})
    c = plant.get("compute_time_s", {})
    return (f"run {k}: exit {proc.returncode} status {summary['status']} t_end {summary.get('final_time', 0):.3f}"
            f" max|e| last {args.tail:g}s {worst:.3e} median last 5s {median:.3e} lost {plant.get('lost_ticks')}"
            f" of {plant.get('ticks')} p99 {1e6 * c.get('p99', float('nan')):.0f} us max"
            f" {1e6 * c.get('max', float('nan')):.0f} us longest gap"
            f" {1e3 * plant.get('longest_gap_s', float('nan')):.0f} ms"
            f" freezes {freezes}{collision(summary)}"
            f" {('| ' + summary.get('message', '')) if summary.get('message') else ''}")  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", default="fr3")
    p.add_argument("--runs", type=int, default=1)
    p.add_argument("--duration", type=float, default=20.0)
    p.add_argument("--load", type=int, default=0, help="processes of `yes > /dev/null` beside the run")
    p.add_argument("--freeze", type=float, default=0.0, help="SIGSTOP gid-sim this long [s] ...")
    p.add_argument("--every", type=float, default=0.7, help="... every this long of wall time [s]")
    p.add_argument("--start", type=float, default=3.0, help="wall time before the first freeze [s] (loading)")
    p.add_argument("--tail", type=float, default=10.0)
    p.add_argument("--identify", action="store_true", help="run gid-sim identify (docs/identify.md) instead")
    p.add_argument("--speed-fraction", type=float, default=0.25, help="identify's --speed-fraction")
    p.add_argument("--set", action="append", default=[], help="a --set of gid-sim (repeatable)")
    args = p.parse_args()
    for k in range(args.runs):
        print(one_run(args, k), flush=True)


if __name__ == "__main__":
    main()
