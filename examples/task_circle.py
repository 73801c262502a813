"""The task-space numbers of docs/task_space.md: an arm's frame on a circle, each controller, one plant, one line each.

    python examples/task_circle.py --robot panda --engine mujoco                     # GID, 30 s
    python examples/task_circle.py --robot panda --controller osc --omega 10
    python examples/task_circle.py --robot panda --objectives posture,limits,manipulability --engine pinocchio
    python examples/task_circle.py --robot ur5 --mass-scale 1.2 --compensation observer
    python examples/task_circle.py --robot panda --controller task_qp --engine pinocchio

The circle has 0.1 m radius and turns at 0.2 Hz in the y-z plane. Its start is 5 cm above the
frame (``panda_hand``, ``tool0``) at the arm's start (:data:`ARMS`). The
loop runs at 1 kHz, with the torque held over each tick. The printed figure is the largest |e_x|
over the last 10 s (or over the last half of a shorter run), with the smallest joint-limit margin,
the mean manipulability over the same window, and the wall time.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

import gid_pin as gp
from gid_pin.config.config import load_model
from gid_pin.control.task.objectives import JointLimits, Manipulability, Posture
from gid_pin.control.task.peers import CartesianImpedanceController, OperationalSpaceController
from gid_pin.dynamics.frames import frame_id, frame_position

ROOT = Path(__file__).resolve().parents[1]
#: the arm, its task frame, and its start: the Panda at configs/panda.yaml's reference offset, the UR5 at
#: configs/ur5.yaml's initial q [rad]
ARMS = {"panda": ("panda", "panda_hand", (0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8)),
        "ur5": ("ur5", "tool0", (0.1, -1.0, 1.5, -1.5, -1.5, 0.1))}  # fmt: skip


def main(robot: str = "panda", controller: str = "gid", engine: str = "mujoco", duration: float = 30.0,
         objectives: str = "", omega: float = 10.0, mass_scale: float = 1.0,
         compensation: str = "none") -> dict:  # fmt: skip
    config, frame, start = ARMS[robot]
    overrides = ["simulation.mode=sampled", f"plant.engine={engine}", f"plant.mass_scale={mass_scale}"]
    cfg = gp.load_config(ROOT / "configs" / f"{config}.yaml", overrides)
    arm = load_model(gp.find_robot(config).urdf, cfg)
    run = cfg.build(arm)
    q0, u0 = arm.configuration(start), np.zeros(arm.nv)
    x0 = frame_position(arm, frame_id(arm, frame), q0)
    circle = gp.Circle(x0 + np.array([0.0, 0.1, 0.05]), 0.1, 0.2, normal=(1, 0, 0))
    lo, hi = arm.position_bounds()
    chosen = {"posture": lambda: Posture(arm.coordinates(q0)), "limits": lambda: JointLimits(lo, hi),
              "manipulability": Manipulability}  # fmt: skip
    objs = [chosen[name]() for name in objectives.split(",") if name]
    gains = (omega * omega, 2.0 * omega)
    if controller == "gid":
        ctl = gp.TaskSpaceGIDController(arm, frame, circle, gp.TaskParameters(a1=3 * omega, a2=2 * omega * omega), objs)
    elif controller == "osc":
        ctl = OperationalSpaceController(arm, frame, circle, *gains)
    elif controller == "impedance":
        ctl = CartesianImpedanceController(arm, frame, circle, 200.0, 2.0 * np.sqrt(200.0))
    elif controller == "task_qp":
        from gid_pin.control.task.task_qp import TaskQPController

        ctl = TaskQPController(arm, frame, circle, *gains)
    else:
        raise SystemExit(f"--controller: expected gid, osc, impedance or task_qp, got {controller!r}")
    if compensation == "observer":
        ctl = gp.Compensated(ctl, [gp.MomentumObserver(arm, 150.0, 300.0)], gp.ModelFriction.of(arm))
    plant = run.make_plant() if engine == "mujoco" else gp.PinocchioPlant(
        arm, dataclasses.replace(run.plant_spec, plant_dt=1e-3))  # fmt: skip
    res = gp.simulate_sampled(ctl, plant, q0, u0, gp.SimulationOptions(duration=duration))
    window = min(10.0, 0.5 * res.final_time)
    tail = res.t >= res.final_time - window - 1e-9
    out = {"status": res.status, "tail_max_e_x": res.tail_max(window), "min_margin": float(np.min(res.margin)),
           "mean_manipulability": float(np.mean(res.manipulability[tail])), "wall_s": res.wall_time_s}  # fmt: skip
    print(f"{robot} {controller} {engine} objectives={objectives or '-'} mass x{mass_scale:g} "
          f"compensation={compensation}: {res.status}, tail max |e_x| = {out['tail_max_e_x']:.2e} m "
          f"(last {window:g} s), min margin {out['min_margin']:.3f}, mean manipulability "
          f"{out['mean_manipulability']:.4f}, {res.wall_time_s:.1f} s wall")  # fmt: skip
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", choices=sorted(ARMS), default="panda")
    ap.add_argument("--controller", default="gid", help="gid, osc, impedance or task_qp")
    ap.add_argument("--engine", choices=("mujoco", "pinocchio"), default="mujoco")
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--objectives", default="", help="comma-separated: posture, limits, manipulability")
    ap.add_argument("--omega", type=float, default=10.0, help="the bandwidth: GID a1 = 3 omega, a2 = 2 omega^2; "
                    "OSC and task_qp K_p = omega^2, K_d = 2 omega")  # fmt: skip
    ap.add_argument("--mass-scale", type=float, default=1.0)
    ap.add_argument("--compensation", choices=("none", "observer"), default="none")
    a = ap.parse_args()
    main(a.robot, a.controller, a.engine, a.duration, a.objectives, a.omega, a.mass_scale, a.compensation)
