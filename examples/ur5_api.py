"""A whole run from the library: the UR5 of example-robot-data, and its typed result.

    python examples/ur5_api.py [--duration 10]

Only the library API: load by name, build a controller from parameters, simulate with
RK4 at 1 ms, read the arrays and the summary off the :class:`gid_pin.SimulationResult`.
"""

from __future__ import annotations

import argparse

import numpy as np

import gid_pin as gp


def main(duration: float = 10.0) -> gp.SimulationResult:
    robot = gp.load_urdf(gp.find_robot("ur5").urdf)
    reference = gp.Sinusoid(
        offset=[0.0, -1.2, 1.4, -1.6, -1.57, 0.0], amplitude=0.4, frequency=0.1, phase=np.arange(6) * 0.5
    )
    params = gp.GIDParameters(Q=400 * np.eye(robot.nv), a1=6.0, a2=8.0, gamma=2.5, p=4, beta=0.6, delta=0.1)
    controller = gp.GIDController(robot, reference, params)
    q0 = robot.configuration([0.1, -1.0, 1.5, -1.5, -1.5, 0.1])
    res = gp.simulate(controller, q0, np.zeros(robot.nv), gp.SimulationOptions(duration=duration, dt=1e-3))
    s = res.summary()
    print(f"{s['status']}: |e_q| {res.e_q_norm[0]:.3f} -> {s['final_error_norm']:.2e} rad after {s['final_time']:g} s")
    print("peak |F| [N m]: " + ", ".join(f"{j} {f:.3g}" for j, f in s["max_abs_force"].items()))
    return res


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=10.0)
    main(ap.parse_args().duration)
