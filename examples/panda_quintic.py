"""Library use on another arm: the Franka Panda of example-robot-data tracks a quintic move.

    python examples/panda_quintic.py [--duration 3]

The fingers are locked, so the law runs on the 7 arm joints.
"""

from __future__ import annotations

import argparse

import numpy as np

import gid_pin as gp


def main(duration: float = 3.0) -> gp.SimulationResult:
    urdf = gp.find_robot("panda").urdf
    robot = gp.load_urdf(urdf, locked_joints={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    start = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])
    reference = gp.Quintic(start, start + 0.4, duration=2.0)
    params = gp.GIDParameters(Q=60 * np.eye(robot.nv), a1=7.0, a2=4.0, p=4, beta=0.6, delta=0.1)
    controller = gp.GIDController(robot, reference, params)
    q0 = robot.configuration(start + 0.1)  # start 0.1 rad off the reference on every joint
    res = gp.simulate(controller, q0, np.zeros(robot.nv), gp.SimulationOptions(duration=duration))
    print(f"{res.status}: |e_q| {res.e_q_norm[0]:.3f} -> {res.e_q_norm[-1]:.2e} rad after {res.final_time:g} s")
    return res


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=3.0)
    main(ap.parse_args().duration)
