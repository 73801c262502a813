"""The tables of docs/robustness.md, "Model error": every case per controller, and the issue's targets, met or missed.

    python examples/model_error_table.py runs/ur5/robustness.json [--old runs/ur5_old/robustness.json]
        [--beside 'gid, observer alone=runs/ur5_observer/robustness.json']

The file is a ``gid-sim robustness`` output (the default controllers: gid with the config's
compensation, gid+none, computed_torque with the same compensation, computed_torque+none,
pd_gravity).  ``--old``: the same arm with the default before the model-error issue (omega = 2,
no compensation), on the cases it must not lose.  Per case it prints the largest |e_q| over the
last 10 s (a failed run: when), the chatter under noise, the peak |F| / effort limit and the time
back below 1e-2 rad after the push; then each target of the issue with its number.  ``--beside
NAME=FILE[:LABEL]`` adds the ``gid`` (or LABEL) column of another run of the matrix (the same arm,
other keys) as the column NAME, after the first.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

#: the model-error cases and their target (the default GID's max |e_q| over the last 10 s) [rad]
MODEL_ERROR = ("mass_x1.2", "mass_x0.8", "payload_1kg", "payload_rated", "friction", "com_shift", "pickup",
               "realistic")
TARGET = 5e-3


def _g(x) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2e}"


def _peak(o) -> float:
    ratios = [f / lim for f, lim in zip(o["peak_force"], o["effort_limit"], strict=True) if lim and math.isfinite(lim)]
    return max(ratios) if ratios else float("nan")


def load(path: Path) -> tuple[str, dict[str, dict[str, dict]]]:
    data = json.loads(path.read_text())
    by: dict[str, dict[str, dict]] = {}
    for o in data["outcomes"]:
        by.setdefault(o["controller"], {})[o["case"]] = o
    return data["robot"], by


def cell(o: dict | None) -> str:
    if o is None:
        return "-"
    if not o["bounded"]:
        return f"**failed at {o['failure_time']:.1f} s**"
    return _g(o["tail_max"])


def table(robot: str, by: dict) -> list[str]:
    ctrls = list(by)
    cases = list(dict.fromkeys(c for v in by.values() for c in v))
    lines = [f"| {robot}: case | " + " | ".join(ctrls) + " |", "|---|" + "---|" * len(ctrls)]
    for case in cases:
        lines.append(f"| {case} | " + " | ".join(cell(by[k].get(case)) for k in ctrls) + " |")
    noise = [by[k].get("noise") for k in ctrls]
    lines.append("| chatter under noise [N m] | " + " | ".join(_g(o and o["chatter"]) for o in noise) + " |")
    push = [by[k].get("push") for k in ctrls]
    lines.append("| back below 1e-2 after the push [s] | " + " | ".join(
        "-" if not o or o.get("recovery_s") is None else f"{o['recovery_s']:.2f}" for o in push) + " |")
    peaks = [max((_peak(o) for o in by[k].values() if o["bounded"]), default=float("nan")) for k in ctrls]
    lines.append("| largest peak \\|F\\| / effort limit, every case | " + " | ".join(f"{p:.2f}" for p in peaks) + " |")
    steps = [sum(o["step_time_mean_s"] for o in by[k].values() if o["bounded"]) / max(1, sum(o["bounded"] for o in
             by[k].values())) for k in ctrls]  # fmt: skip
    lines.append("| step() mean [µs] | " + " | ".join(f"{s * 1e6:.0f}" for s in steps) + " |")
    return lines


def targets(by: dict, old: dict | None) -> list[str]:
    gid, ct = by.get("gid", {}), by.get("computed_torque+none", {})
    out = []

    def verdict(ok: bool) -> str:
        return "met" if ok else "**missed**"

    for case in MODEL_ERROR:
        o = gid.get(case)
        if o is None:
            continue
        ok = o["bounded"] and o["tail_max"] <= TARGET
        out.append(f"- {case}: {cell(o)} against {TARGET:g}: {verdict(ok)}")
    for case in ("nominal_1kHz", "noise", "delay_1"):
        o, c = gid.get(case), ct.get(case)
        if o is None or c is None or not o["bounded"]:
            continue
        parts = [f"- {case}: {_g(o['tail_max'])}, computed torque {_g(c['tail_max'])}: "
                 f"{verdict(o['tail_max'] <= c['tail_max'])} (at most CT's)"]
        prev = old and old.get("gid", {}).get(case)
        if prev and prev["bounded"]:
            ok = o["tail_max"] <= 1.1 * prev["tail_max"]
            parts.append(f"; the default before {_g(prev['tail_max'])}: {verdict(ok)} (at most 1.1 x)")
        out.append("".join(parts))
    o, c = gid.get("noise"), ct.get("noise")
    if o and c and o["bounded"] and c["bounded"]:
        r = o["chatter"] / c["chatter"]
        out.append(f"- chatter under noise: {o['chatter']:.3g} against computed torque's {c['chatter']:.3g}, "
                   f"{r:.2f} x: {verdict(r <= 3.0)} (at most 3 x)")  # fmt: skip
    bad = [k for k, o in gid.items() if o["bounded"] and ct.get(k) and ct[k]["bounded"] and _peak(o) > 1.0
           and _peak(ct[k]) <= 1.0]  # fmt: skip
    out.append(f"- peak |F| within the effort limits wherever computed torque's is: "
               f"{verdict(not bad)}" + (f" (not in {', '.join(bad)})" if bad else ""))
    o = gid.get("push")
    if o and o["bounded"]:
        ok = o["recovery_s"] <= 1.0
        out.append(f"- back below 1e-2 within 1 s of the push: {o['recovery_s']:.2f} s: {verdict(ok)}")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file", type=Path)
    ap.add_argument("--old", type=Path, help="the same arm with the default before the model-error issue")
    ap.add_argument("--beside", action="append", default=[], metavar="NAME=FILE[:LABEL]",
                    help="the gid (or LABEL) column of another matrix of the same arm, as the column NAME")
    args = ap.parse_args(argv)
    robot, by = load(args.file)
    for item in args.beside:
        name, sep, path = item.rpartition("=")  # a name may hold "=", a path does not
        if not sep:
            ap.error(f"--beside {item!r}: expected NAME=FILE")
        path, _, label = path.partition(":")
        label = label or "gid"
        extra = load(Path(path))[1].get(label)
        if extra is None:
            ap.error(f"--beside {item!r}: {path} has no {label} column")
        keys = list(by)
        by = {keys[0]: by[keys[0]], name: extra, **{k: by[k] for k in keys[1:]}}
    old = load(args.old)[1] if args.old else None
    print("\n".join(table(robot, by)))
    print()
    print("\n".join(targets(by, old)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
