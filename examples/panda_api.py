"""The controller in your own loop: the Franka Panda of example-robot-data at 1 kHz.

    python examples/panda_api.py [--duration 10]

Only the library API: load the arm by name (fingers locked), build the controller from
parameters, then at every tick ``F = controller.step(t, q, u, dt)``, with the plant
advanced by this script (semi-implicit Euler on Pinocchio's ABA) as a real robot or
another simulator would be.

The controller is gid_pin's default, the ``feedforward`` guard (docs/robustness.md, "Bounded at the
goal"), with Q = 8 I as in configs/panda.yaml.  Measured (python examples/panda_api.py
--duration 14): |e_q| falls from 0.53 to 2.3e-4 rad at 14 s (between 6e-5 and 2.4e-4 from
8.7 s on).  The law as printed (``--guard none``, with the Q = 200 I this example used before
the guards) falls to 3.9e-6 rad at 9.36 s, then the sampled loop runs away and step()'s
watchdog refuses 277 N m on joint 5 (limit 12) at 9.545 s on this machine; on another CPU
it reached 2.78e-6 rad at 9.24 s without running away by 14 s (near e_q = 0 the law as
printed amplifies rounding, so those times are machine-dependent).
"""

from __future__ import annotations

import argparse

import numpy as np

import gid_pin as gp


def main(duration: float = 6.0, dt: float = 1e-3, guard: str = "feedforward", Q: float = 8.0) -> dict:
    entry = gp.find_robot("panda")
    robot = gp.load_urdf(entry.urdf, locked_joints={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    reference = gp.Sinusoid(
        offset=[0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8], amplitude=0.4, frequency=0.1, phase=np.arange(7) * 0.9
    )
    params = gp.GIDParameters(Q=Q * np.eye(robot.nv), a1=6.0, a2=8.0, p=4, beta=0.6, delta=0.1, guard=guard)
    controller = gp.GIDController(robot, reference, params)

    q = robot.configuration(reference(0.0).q + 0.2)  # 0.2 rad off on every joint
    u = np.zeros(robot.nv)
    controller.reset(0.0, q, u)
    errors, peak = [], np.zeros(robot.nv)
    diverged = None
    for k in range(round(duration / dt)):
        t = k * dt
        try:
            F = controller.step(t, q, u, dt)  # [N m]
        except gp.GIDError as exc:  # the watchdog, or non-finite forces: never send them to an arm
            diverged = str(exc)
            break
        u = u + dt * robot.forward_dynamics(q, u, F)  # the plant: semi-implicit Euler
        q = robot.integrate(q, dt * u)
        errors.append(float(np.linalg.norm(controller.last.e_q)))
        peak = np.maximum(peak, np.abs(F))
    k_min = int(np.argmin(errors))
    out = {"e_q_initial": errors[0], "e_q_final": errors[-1], "peak_force": peak, "e_q_min": errors[k_min],
           "t_min": k_min * dt, "e_q_max_after_min": max(errors[k_min:]), "diverged": diverged}  # fmt: skip
    print(f"|e_q| {errors[0]:.3f} -> {errors[-1]:.2e} rad after {len(errors) * dt:g} s at {1 / dt:g} Hz")
    print(f"smallest |e_q| {errors[k_min]:.2e} rad at {k_min * dt:.2f} s, "
          f"largest after it {out['e_q_max_after_min']:.2e} rad")  # fmt: skip
    if diverged:
        print(f"diverged: {diverged}")
    print("peak |F| [N m]: " + ", ".join(f"{j} {f:.3g}" for j, f in zip(robot.joint_names, peak, strict=True)))
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=6.0)
    ap.add_argument("--guard", default="feedforward", help="controller.guard (none: the law as printed)")
    ap.add_argument("--Q", type=float, default=None, help="Q = c I (default 8, or 200 with --guard none)")
    a = ap.parse_args()
    main(a.duration, guard=a.guard, Q=a.Q if a.Q is not None else (200.0 if a.guard == "none" else 8.0))
