"""The controller in your own loop: the Franka Panda of example-robot-data at 1 kHz.

    python examples/panda_api.py [--duration 10]

Only the library API: load the arm by name (fingers locked), build the controller from
parameters, then at every tick ``F = controller.step(t, q, u, dt)``, with the plant
advanced by this script (semi-implicit Euler on Pinocchio's ABA) as a real robot or
another simulator would be.

Q is 200 I here, not the 2000 I of configs/panda.yaml that (81) asks for: the nullspace
gain is X ~ -Q/2 [1/s], and an explicit Euler plant at 1 kHz with X ~ -1000 goes unstable.

Measured limit of such a loop (python examples/panda_api.py --duration 14): |e_q| falls
to 6.7e-6 rad at 8.96 s, then the sampled loop runs away, and at 9.50 s step() refuses
the non-finite forces.  With Q = 60 I the same happens at 5 kHz and in the ``desired`` reading; the
continuous-time RK4 of gid_pin.simulate, which evaluates the law at every stage, has not
shown it (its Panda error settles at 7-8e-5 rad).  The default duration stops before that.
"""

from __future__ import annotations

import argparse

import numpy as np

import gid_pin as gp


def main(duration: float = 6.0, dt: float = 1e-3) -> dict:
    entry = gp.find_robot("panda")
    robot = gp.load_urdf(entry.urdf, locked_joints={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    reference = gp.Sinusoid(
        offset=[0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8], amplitude=0.4, frequency=0.1, phase=np.arange(7) * 0.9
    )
    params = gp.GIDParameters(Q=200 * np.eye(robot.nv), a1=6.0, a2=8.0, p=4, beta=0.6, delta=0.1)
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
        except gp.GIDError as exc:  # non-finite forces: never send them to an arm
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
    main(ap.parse_args().duration)
