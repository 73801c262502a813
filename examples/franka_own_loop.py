"""Your own 1 kHz loop on a Franka (or franky-sim): the library's controller, the arm as a context manager.

    franky-sim -s mujoco --hostname 127.0.0.1 &
    python examples/franka_own_loop.py --host 127.0.0.1 --duration 5

``with gp.FrankaPlant(robot, spec) as arm`` connects and starts libfranka's torque control with the arm where it
is; whatever ends the block (its end, an exception, Ctrl-C, SIGTERM) brings the arm to rest and releases it.
``arm.clock`` is the robot's time (lost periods included): a tick later than the 1 ms that ``step`` was told is
handed to ``controller.elapse``, so that u_r and the observer integrate the time that really passed, and the
guard of :mod:`gid_pin.sim.robot_guard` (the stall rule, the error bound) ends the loop. ``arm.report()`` is what
summary.json's ``plant`` holds. The controller is configs/fr3.yaml's: its reference about franky-sim's home pose.
"""

from __future__ import annotations

import argparse

import numpy as np

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.shipped import config_path

PERIOD = 1e-3  #: the robot's period [s]


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--duration", type=float, default=5.0, help="[s] of the robot's clock")
    args = p.parse_args(argv)
    cfg = load_config(config_path("fr3"))
    robot = load_model(gp.find_robot("fr3").urdf, cfg)
    controller = gp.controller(robot, cfg)  # the default GID with its observer and learnt Coulomb friction
    spec = gp.PlantSpec(engine="franka", host=args.host)
    guard = spec.guard()  # plant.max_stall, plant.max_error
    worst = 0.0
    with gp.FrankaPlant(robot, spec) as arm:
        start = robot.coordinates(arm.q)
        off = np.abs(start - controller.reference(0.0).q).max()
        if off > 0.05:
            raise SystemExit(f"the arm is {off:.3g} rad from the reference's start: move it to {cfg.name}'s initial.q")
        controller.reset(arm.clock, arm.q, arm.u)
        t_last = arm.clock
        while arm.clock < args.duration:
            t = arm.clock
            if t - t_last > PERIOD * 1.000001:  # a late tick: the rest of the gap, integrated
                controller.elapse(t - t_last - PERIOD)
            why = guard.stall(t, t - t_last) or guard.error(t, controller.last)
            if why:
                print(why)
                break
            t_last = t
            F = controller.step(t, arm.q, arm.u, PERIOD)  # [N m]; the plant sends F - G(q), its rate limited
            arm.advance(F, PERIOD)
            if t > args.duration - 1.0:
                worst = max(worst, float(np.linalg.norm(controller.last.e_q)))
    report = arm.report()
    print(f"max |e_q| over the last second {worst:.3e} rad; {report['ticks']} ticks, {report['lost_ticks']} lost; "
          f"{report['stop']}")
    return {"worst": worst, **report}


if __name__ == "__main__":
    main()
