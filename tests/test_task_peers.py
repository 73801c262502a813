"""The task-space peers (gid_pin/control/task/peers.py): OSC's closed loop on the model is e_x'' + K_d e_x' + K_p e_x
= 0, and both peers run the Panda circle with the step protocol of the task-space GID."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0, panda_circle

from gid_pin.control.task.peers import CartesianImpedanceController, OperationalSpaceController
from gid_pin.dynamics.frames import frame_state
from gid_pin.sim.plants import PinocchioPlant, PlantSpec

FRAME, X0 = PANDA_FRAME, list(PANDA_X0)
_circle = panda_circle


def test_osc_makes_the_task_error_a_linear_second_order_system(panda):
    """At a random state, the model's frame acceleration under OSC's F is x_r_ddot - K_d e_x_dot - K_p e_x (to the
    damping of Lambda)."""
    rng = np.random.default_rng(0)
    ctl = OperationalSpaceController(panda, FRAME, _circle(panda), 100.0, 20.0, null_stiffness=0.0)
    q = panda.configuration(np.array(X0) + rng.normal(0, 0.1, 7))
    u = rng.normal(0, 0.3, 7)
    ctl.reset(0.0, q, u)
    s = ctl(0.4, q, u)
    fs = frame_state(panda, ctl.fid, q, u)
    x_ddot = fs.J @ panda.forward_dynamics(q, u, s.F) + fs.drift
    ref = _circle(panda)(0.4)
    np.testing.assert_allclose(x_ddot, ref.xdd - 20.0 * s.e_xd - 100.0 * s.e_x, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("kind, bound", [(OperationalSpaceController, 5e-4), (CartesianImpedanceController, 5e-2)])
def test_the_peers_run_the_circle(panda, kind, bound):
    """4 s at 1 kHz on the Pinocchio plant: OSC (K_p = 100, K_d = 20) within the issue's 5e-4 m over the last 2 s;
    the impedance (franka_ros's example, K = 200 N/m, D = 2 sqrt(K)), a regulator without feedforward, within 5e-2
    (it lags the moving target: measured 1.9e-2 on MuJoCo)."""
    gains = (100.0, 20.0) if kind is OperationalSpaceController else (200.0, 2 * np.sqrt(200.0))
    ctl = kind(panda, FRAME, _circle(panda), *gains)
    plant = PinocchioPlant(panda, PlantSpec(plant_dt=1e-3))
    q, u = panda.configuration(X0), np.zeros(7)
    plant.reset(q, u)
    ctl.reset(0.0, q, u)
    e = []
    for k in range(4000):
        F = ctl.step(k * 1e-3, q, u, 1e-3)
        e.append(np.linalg.norm(ctl.last.e_x))
        plant.advance(F, 1e-3)
        q, u = plant.q, plant.u
    assert np.max(e[2000:]) < bound, np.max(e[2000:])


def test_task_qp_tracks_the_circle_within_its_bounds(panda):
    """TSID's formulation on ProxQP, 4 s at 1 kHz on the Pinocchio plant (K_p = 100, K_d = 20, posture weight 1e-3):
    within the issue's 5e-4 m over the last 2 s (measured 1.4e-4), the dynamics equality met (u_dot and tau of the
    QP agree with the model's forward dynamics), every torque within the effort limits."""
    pytest.importorskip("proxsuite")
    from gid_pin.control.task.task_qp import TaskQPController

    ctl = TaskQPController(panda, FRAME, _circle(panda), 100.0, 20.0)
    plant = PinocchioPlant(panda, PlantSpec(plant_dt=1e-3))
    q, u = panda.configuration(X0), np.zeros(7)
    plant.reset(q, u)
    ctl.reset(0.0, q, u)
    e, peak = [], 0.0
    for k in range(4000):
        F = ctl.step(k * 1e-3, q, u, 1e-3)
        if k == 1000:
            np.testing.assert_allclose(panda.forward_dynamics(q, u, F), ctl.last.tau, rtol=1e-5, atol=1e-4)
        peak = max(peak, float(np.max(np.abs(F) / panda.effort_limits())))
        e.append(np.linalg.norm(ctl.last.e_x))
        plant.advance(F, 1e-3)
        q, u = plant.q, plant.u
    assert np.max(e[2000:]) < 5e-4, np.max(e[2000:])
    assert peak <= 1.0 + 1e-6, peak
