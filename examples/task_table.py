"""The task-space table of the issue "Task space": each controller on a task config, one row each.

    python examples/task_table.py configs/panda_task.yaml --robot panda --engine mujoco
    python examples/task_table.py configs/ur5_task.yaml --robot ur5 --engine mujoco --set plant.mass_scale=1.2

Each row is ``gid-sim --robot R --config C --set controller.type=TYPE`` (the config's compensation,
or ``TYPE+none`` for none), 30 s unless the config says otherwise: the largest |e_x| over the last
10 s, the smallest margin to a joint limit, the smallest manipulability sqrt(det J J^T), the largest
|F_j| / effort_j, and step()'s mean wall time in the loop.
"""

from __future__ import annotations

import argparse
import importlib.util

import numpy as np

import gid_pin as gp
from gid_pin.config.config import load_config, load_model

CONTROLLERS = ("gid", "gid+none", "operational_space", "cartesian_impedance", "task_qp", "pink_gid")


def row(config: str, robot: str, label: str, engine: str, extra: list[str]) -> dict:
    kind, _, comp = label.partition("+")
    sets = [f"controller.type={kind}", f"plant.engine={engine}", *extra]
    if comp:
        sets.append(f"controller.compensation={comp}")
    cfg = load_config(config, sets)
    arm = load_model(gp.find_robot(robot).urdf, cfg)
    res = cfg.build(arm).simulate()
    window = min(10.0, 0.5 * res.final_time)
    effort = arm.effort_limits()
    return {"controller": label, "status": res.status, "tail": res.tail_max(window) if res.status == "ok" else None,
            "margin": float(np.min(res.margin)), "manipulability": float(np.min(res.manipulability)),
            "peak": float(np.max(np.max(np.abs(res.F), axis=0) / effort)),
            "step_us": res.loop_stats.step_time_mean_s * 1e6, "window": window, "message": res.message}  # fmt: skip


def main(argv: list[str] | None = None) -> list[str]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config")
    ap.add_argument("--robot", required=True)
    ap.add_argument("--engine", default="mujoco", choices=("mujoco", "pinocchio"))
    ap.add_argument("--controllers", default=",".join(CONTROLLERS))
    ap.add_argument("--set", action="append", default=[], help="a config override, as gid-sim --set")
    a = ap.parse_args(argv)
    have = {"task_qp": "proxsuite", "pink_gid": "pink"}
    labels = [c for c in a.controllers.split(",") if c and importlib.util.find_spec(have.get(c, "numpy"))]
    rows = [row(a.config, a.robot, c, a.engine, a.set) for c in labels]
    out = [f"| {a.robot}, {a.engine} | tail max ‖e_x‖ [m] | min joint-limit margin [rad] | min manipulability [m³] "
           "| peak \\|F\\| / effort | step() [µs] |", "|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        tail = f"{r['tail']:.2e}" if r["tail"] is not None else f"**{r['status']}**"
        out.append(f"| {r['controller']} | {tail} | {r['margin']:.3f} | {r['manipulability']:.4f} | {r['peak']:.2f} "
                   f"| {r['step_us']:.0f} |")  # fmt: skip
    print("\n".join(out))
    for r in rows:
        if r["status"] != "ok":
            print(f"{r['controller']}: {r['message']}")
    return out


if __name__ == "__main__":
    main()
