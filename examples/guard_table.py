"""Summarise robustness matrices per controller and guard: the table of docs/robustness.md, "Bounded at the goal".

    python examples/guard_table.py runs/rp_robustness/robustness.json runs/rp_floor/robustness.json ...

Each file is a ``gid-sim robustness`` output.  Per (arm, controller, guard) it prints: bounded runs,
|e_q| at 10 s in the nominal 1 kHz run, the largest |e_q| over the last 10 s of the nominal 1 kHz
run and of the 500 Hz run, and the chatter (tick-to-tick RMS of the applied F) under sensor noise.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path


def _g(x) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2e}"


def rows(path: Path) -> list[str]:
    data = json.loads(path.read_text())
    overrides = data.get("overrides", [])
    guard = next((o.split("=", 1)[1] for o in overrides if o.startswith("controller.guard=")), None)
    if guard is None:  # the config's own guard
        import yaml

        cfg = yaml.safe_load(Path(data["config"]).read_text()) or {}
        guard = (cfg.get("controller") or {}).get("guard", "feedforward") + " (the config's)"
    out = []
    by: dict[str, dict[str, dict]] = {}
    for o in data["outcomes"]:
        by.setdefault(o["controller"], {})[o["case"]] = o
    for ctrl, cases in by.items():
        bounded = sum(c["bounded"] for c in cases.values())
        nom, slow, noise = cases.get("nominal_1kHz"), cases.get("nominal_500Hz"), cases.get("noise")
        label = ctrl if ctrl != "gid" else f"gid, guard {guard}"
        out.append(f"| {data['robot']} | {label} | {bounded}/{len(cases)} | {_g(nom and nom['e_q_at'].get('10'))} "
                   f"| {_g(nom and nom['tail_max'])} | {_g(slow and slow['tail_max'])} "
                   f"| {_g(noise and noise['chatter'])} |")  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", type=Path)
    args = ap.parse_args(argv)
    print("| arm | controller | bounded | ‖e_q‖ at 10 s, 1 kHz | max ‖e_q‖ over the last 10 s, 1 kHz | same, 500 Hz "
          "| chatter under noise [N m] |")
    print("|---|---|---|---|---|---|---|")
    for f in args.files:
        for line in rows(f):
            print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
