"""The pose task (a position path and an orientation held, gid_pin/control/task/law.py's orientation_error and its
derivatives): the derivatives against finite differences and Pinocchio's Hlog3, A and B (and B' of the feedforward
guard) against finite differences of phi, and the closed loop of configs/panda_task.yaml with task.kind: pose."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import PANDA_FRAME, PANDA_X0, ROOT, panda_circle

import gid_pin as gp
from gid_pin.config.config import from_mapping, load_config, load_model
from gid_pin.control.task import law
from gid_pin.control.task.controller import TaskParameters, TaskSpaceGIDController
from gid_pin.dynamics.frames import frame_id, frame_pose_state
from gid_pin.errors import ConfigError, ParameterError
from gid_pin.reference.task import OrientationHold


@pytest.mark.parametrize("scale", [0.7, 1e-3, 1e-7, 0.0])
def test_the_orientation_errors_derivatives_against_finite_differences(scale):
    """e_o(t) = log3(exp(omega t) R_e) (the frame turning at omega, R_r held): e_o_dot = L omega, and with omega
    constant e_o_ddot = L_dot omega, down to R_e = I (where Pinocchio's Hlog3 is NaN)."""
    rng = np.random.default_rng(3)
    R = pin.exp3(scale * rng.normal(size=3)) if scale else np.eye(3)
    omega = rng.normal(size=3)

    def e(t):
        return law.orientation_error(pin.exp3(omega * t) @ R, np.eye(3))

    h = 1e-4
    np.testing.assert_allclose(law.orientation_error_jacobian(R) @ omega, (e(h) - e(-h)) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(law.orientation_error_drift(R, omega), (e(h) - 2 * e(0) + e(-h)) / h**2, atol=2e-6)
    if scale >= 0.1:  # where Hlog3 is accurate: the same derivative
        w = R.T @ omega
        np.testing.assert_allclose(law.orientation_error_drift(R, omega), pin.Hlog3(R, w) @ w, atol=1e-12)


def _pose_controller(panda, guard, R_tilt=(0.1, -0.2, 0.05)):
    fid = frame_id(panda, PANDA_FRAME)
    R0 = frame_pose_state(panda, fid, panda.configuration(PANDA_X0), np.zeros(7)).R
    ref = OrientationHold(panda_circle(panda), R0 @ pin.exp3(np.array(R_tilt)))
    return TaskSpaceGIDController(panda, PANDA_FRAME, ref, TaskParameters(guard=guard, W=np.diag([1.0, 2.0, 1.0])),
                                  [])  # fmt: skip


def _phi_along(panda, ctl, q, u, ud, t0, h):
    """phi at t0 + h along q(t) = q (+) (u t + ud t^2 / 2), with the controller's own W and reference."""
    fid = frame_id(panda, PANDA_FRAME)
    qh = panda.integrate(q, u * h + 0.5 * ud * h * h)
    p = frame_pose_state(panda, fid, qh, np.zeros(7))
    ref = ctl.reference
    e = np.concatenate([p.x - ref(t0 + h).x, law.orientation_error(p.R, ref.rotation)])
    return float(e @ ctl.W @ e)


@pytest.mark.parametrize("guard", ["none", "feedforward"])
def test_A_and_B_realise_the_servo_constraint_on_phi(panda, guard):
    """At a state off the path, for any controls tau: phi_ddot + a1 phi_dot + a2 phi = A tau - B (guard none,
    (11)-(13)), and = A (tau - w) - B' under the feedforward guard (tau = w + tau'); phi_ddot by finite differences
    (measured 1e-7 relative)."""
    ctl = _pose_controller(panda, guard)
    rng = np.random.default_rng(2)
    q = panda.configuration(np.array(PANDA_X0) + 0.1 * rng.normal(size=7))
    u, t0 = 0.3 * rng.normal(size=7), 0.7
    s = ctl(t0, q, u)
    assert s.A.shape == (7,) and len(s.e_x) == 6
    M = panda.mass_matrix(q)
    drift = np.linalg.solve(M, panda.coriolis(q, u) + panda.gravity(q))
    for _ in range(3):
        tau = rng.normal(size=7)
        h = 1e-4
        phis = [_phi_along(panda, ctl, q, u, tau - drift, t0, k * h) for k in (-1, 0, 1)]
        lhs = (phis[2] - 2 * phis[1] + phis[0]) / h**2 + ctl.params.a1 * s.phi_dot + ctl.params.a2 * s.phi
        w = _feedforward(ctl, t0, q, u) if guard == "feedforward" else np.zeros(7)
        rhs = s.A @ (tau - w) - s.B
        assert abs(lhs - rhs) <= 1e-5 * max(1.0, abs(rhs)), (lhs, rhs)
    assert phis[1] == pytest.approx(s.phi, rel=1e-12)


def _feedforward(ctl, t, q, u):
    """w of the feedforward guard: the controls that keep e_ddot = 0 (tau minus A_s^+ B' minus P y)."""
    s = ctl(t, q, u)
    P = np.eye(7) - np.outer(s.A, s.A) / (s.A @ s.A)
    return s.tau - s.A_s * s.B - P @ s.y


def test_the_pose_config_holds_the_hands_orientation_on_the_circle():
    """configs/panda_task.yaml with task.kind: pose, 4 s on the Pinocchio plant (its compensation and the URDF's
    friction in the model): the hand on the circle within 5e-4 m and its start orientation within 1e-3 rad over the
    last 2 s (measured 1.2e-6 m and 7.2e-7 rad over 2.5 s of 5 s)."""
    cfg = load_config(ROOT / "configs" / "panda_task.yaml", ["task.kind=pose", "simulation.duration=4"])
    robot = load_model(gp.find_robot("panda").urdf, cfg)
    run = cfg.build(robot)
    assert run.controller.inner.pose and run.controller.inner.core is None  # the pose task runs the Python law
    res = run.simulate()
    assert res.status == "ok", res.message
    tail = res.t >= res.final_time - 2.0
    assert res.tail_max(2.0) < 5e-4 and np.max(res.orientation_error[tail]) < 1e-3
    assert res.orientation_error[0] == pytest.approx(0.0, abs=1e-12)  # held from the start


def test_a_tilted_orientation_is_reached():
    """task.orientation: {rpy: ...}: the hand turns 0.30 rad from its start onto it, within 1e-3 rad by 3 s (measured
    2.0e-7 rad)."""
    cfg = load_config(ROOT / "configs" / "panda_task.yaml", ["task.kind=pose", "simulation.duration=3",
                                                              "task.orientation={rpy: [3.14159, 0.2, 0.0]}"])
    robot = load_model(gp.find_robot("panda").urdf, cfg)
    res = cfg.build(robot).simulate()
    assert res.status == "ok", res.message
    assert res.orientation_error[0] > 0.1 and res.orientation_error[-1] < 1e-3


@pytest.mark.parametrize("change, needle", [
    ({"orientation": "start"}, "task.orientation: expected task.kind: pose"),
    ({"kind": "pose", "orientation": {"rpy": [0, 0]}}, "task.orientation.rpy: expected a list of 3 numbers"),
    ({"kind": "pose", "orientation": "now"}, "task.orientation: expected start"),
    ({"kind": "pose", "W": [[1, 0], [0, 1]]}, "task.W: expected a number > 0 (W = number * I) or a 3x3 (the "),
])  # fmt: skip
def test_a_bad_pose_task_is_a_one_line_error(change, needle):
    task = {"frame": PANDA_FRAME, "origin": "start",
            "reference": {"type": "hold", "point": [0, 0, 0]}, **change}  # fmt: skip
    with pytest.raises(ConfigError) as info:
        from_mapping({"task": task, "controller": {"type": "gid"}, "initial": {"q": list(PANDA_X0)}})
    assert needle in str(info.value) and "\n" not in str(info.value), str(info.value)


def test_a_pose_task_is_the_gids_only():
    task = {"frame": PANDA_FRAME, "kind": "pose", "reference": {"type": "hold", "point": [0, 0, 0]}}
    with pytest.raises(ConfigError, match="controller.type: expected gid for a pose task"):
        from_mapping({"task": task, "controller": {"type": "operational_space"}})
    with pytest.raises(ParameterError, match="rotation matrix"):
        OrientationHold(panda_circle, np.eye(3) * 2)
