"""``gid-sim`` with the GID's kinetic term of (13) removed: a diagnostic, not a reading of the paper.

    python examples/kinetic_term.py [--no-kinetic] GID-SIM-ARGUMENTS...

runs ``gid-sim GID-SIM-ARGUMENTS`` in this process with the joint-space GID evaluated on its reference path
(:meth:`gid_pin.control.controller.GIDController.reference_step`, the law composed of
:mod:`gid_pin.control.law`'s functions; the C++ and numba paths give the same law, and are set aside so that
the one function below reaches every tick).  With ``--no-kinetic`` the controls load of the error dynamics
(``guards.error_controls_load``, the ``feedforward`` guard's B') loses its term -2 |e_qd|^2:

    B' = -2 a1 e_q^T e_qd - a2 |e_q|^2   in place of   -2 |e_qd|^2 - 2 a1 e_q^T e_qd - a2 |e_q|^2.

Through A_s^+ the term is the acceleration -e_q |e_qd|^2 / |e_q|^2 that makes phi = |e_q|^2 follow (10)
exactly; without it (10) is not realised and the law's radial part is a PD.  docs/robustness.md ("The
armature margin is the kinetic term's and the scaling's") gives what it measured on the Panda, e.g.

    python examples/kinetic_term.py --no-kinetic --robot panda --config panda --set plant.engine=mujoco \\
        --set simulation.duration=30 --set controller.rho_0=1e-12 --set controller.reference_velocity=desired \\
        --set controller.Q=50 --set controller.observer_gain=150 --set controller.observer_filter=300 \\
        --set controller.scaling=none \\
        --set "plant.armature=[0.435,0.435,0.435,0.435,0.06,0.06,0.06]" --out runs/panda-no-kinetic
"""

from __future__ import annotations

import sys

from gid_pin.control import controller, guards


def without_kinetic(e_q, e_qd, a1: float, a2: float) -> float:
    """B' of guards.error_controls_load without -2 |e_qd|^2."""
    return float(-2.0 * a1 * e_q @ e_qd - a2 * e_q @ e_q)


def patch(no_kinetic: bool) -> None:
    """Every GID tick through reference_step; with ``no_kinetic`` its B' without the kinetic term."""
    controller.GIDController._native_core = lambda self: None
    controller.GIDController.__call__ = lambda self, t, q, u, u_r: self.reference_step(t, q, u, u_r)
    if no_kinetic:
        guards.error_controls_load = without_kinetic


def main(argv: list[str]) -> int:
    no_kinetic = "--no-kinetic" in argv
    patch(no_kinetic)
    from gid_pin.cli.app import main as gid_sim

    return gid_sim([a for a in argv if a != "--no-kinetic"])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
