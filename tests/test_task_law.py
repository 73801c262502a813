"""The task-space law's objects (gid_pin/control/task/law.py) against finite differences of phi along the closed loop,
the feedforward guard's identity, and the null-control leaving phi_ddot alone."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.control import law as joint_law
from gid_pin.control.task import law
from gid_pin.dynamics.frames import frame_id, frame_state
from gid_pin.reference.task import Circle

A1, A2 = 30.0, 200.0


@pytest.fixture(scope="module")
def panda():
    cfg = load_config(ROOT / "configs" / "panda.yaml")
    return load_model(gp.find_robot("panda").urdf, cfg)


def _state(robot, seed):
    rng = np.random.default_rng(seed)
    lo, hi = robot.position_bounds()
    x = rng.uniform(np.maximum(lo, -2.5) + 0.2, np.minimum(hi, 2.5) - 0.2)
    return robot.configuration(x), rng.normal(0.0, 0.5, robot.nv), rng.normal(0.0, 3.0, robot.nv)


def _phi(robot, fid, ref, W, q, t):
    e = frame_state(robot, fid, q, np.zeros(robot.nv)).x - ref(t).x
    return float(e @ W @ e)


def _flow(robot, q, u, tau, h):
    """The model's state after h [s] (h < 0: before) under the constant controls tau (F = M tau held), RK4."""
    F = robot.mass_matrix(q) @ tau

    def f(q_, u_):
        return u_, robot.forward_dynamics(q_, u_, F)

    steps = 10
    dt = h / steps
    for _ in range(steps):
        k1 = f(q, u)
        k2 = f(robot.integrate(q, 0.5 * dt * k1[0]), u + 0.5 * dt * k1[1])
        k3 = f(robot.integrate(q, 0.5 * dt * k2[0]), u + 0.5 * dt * k2[1])
        k4 = f(robot.integrate(q, dt * k3[0]), u + dt * k3[1])
        q = robot.integrate(q, dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]))
        u = u + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return q, u


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_A_and_B_are_the_servo_constraint_along_the_closed_loop(panda, seed):
    """phi_ddot + a1 phi_dot + a2 phi = A tau - B (11)-(13) for any controls tau, with phi_dot and phi_ddot by central
    differences of phi along the model's motion under F = M tau (held; W not the identity; a moving reference)."""
    robot = panda
    fid = frame_id(robot, "panda_hand")
    q, u, tau = _state(robot, seed)
    W = np.array([[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 0.5]])
    ref = Circle([0.4, 0.1, 0.5], 0.1, 0.2, normal=(1, 0, 0))
    t, h = 0.7, 1e-4
    phis = []
    for s in (-h, 0.0, h):
        qs, _ = _flow(robot, q, u, tau, s) if s else (q, u)
        phis.append(_phi(robot, fid, ref, W, qs, t + s))
    phi_dot_fd = (phis[2] - phis[0]) / (2 * h)
    phi_ddot_fd = (phis[2] - 2 * phis[1] + phis[0]) / (h * h)
    fs = frame_state(robot, fid, q, u)
    r = ref(t)
    e_x, e_xd = fs.x - r.x, fs.x_dot - r.xd
    drift = np.linalg.solve(robot.mass_matrix(q), robot.coriolis(q, u) + robot.gravity(q))
    A = law.task_controls_coefficient(e_x, W, fs.J)
    B = law.task_controls_load(e_x, e_xd, W, fs.J, drift, fs.drift, r.xdd, A1, A2)
    phi = law.task_deviation(e_x, W)
    assert phi == pytest.approx(phis[1], rel=1e-12)
    assert law.task_deviation_rate(e_x, e_xd, W) == pytest.approx(phi_dot_fd, rel=1e-5)
    lhs = phi_ddot_fd + A1 * phi_dot_fd + A2 * phi
    assert lhs == pytest.approx(float(A @ tau) - B, rel=1e-5, abs=1e-6 * abs(phi_ddot_fd))


@pytest.mark.parametrize("seed", [0, 1])
def test_the_feedforward_guard_leaves_the_error_dynamics_law(panda, seed):
    """With tau = w + tau' (w the guard's feedforward), A tau - B = A tau' - B': (10) on the model is the error law
    A tau' = B' exactly (J J_# = I)."""
    robot = panda
    fid = frame_id(robot, "panda_hand")
    q, u, tau_e = _state(robot, seed)
    fs = frame_state(robot, fid, q, u)
    r = Circle([0.4, 0.1, 0.5], 0.1, 0.2)(0.3)
    W = np.diag([1.0, 2.0, 3.0])
    e_x, e_xd = fs.x - r.x, fs.x_dot - r.xd
    M = robot.mass_matrix(q)
    Minv = np.linalg.inv(M)
    drift = Minv @ (robot.coriolis(q, u) + robot.gravity(q))
    Js = law.dynamically_consistent_inverse(fs.J, Minv, 0.0)
    np.testing.assert_allclose(fs.J @ Js, np.eye(3), atol=1e-10)
    w = law.task_feedforward(drift, Js, fs.drift, r.xdd)
    A = law.task_controls_coefficient(e_x, W, fs.J)
    B = law.task_controls_load(e_x, e_xd, W, fs.J, drift, fs.drift, r.xdd, A1, A2)
    B_e = law.task_error_controls_load(e_x, e_xd, W, A1, A2)
    assert float(A @ (w + tau_e)) - B == pytest.approx(float(A @ tau_e) - B_e, rel=1e-9, abs=1e-9)


def test_the_null_control_does_not_reach_phi(panda):
    """A P y = 0 for any y, and A N a = 0, J N a = 0 for any a (N = I - J_# J): neither moves phi_ddot, and N a does
    not move the frame; N is a projector, M-orthogonal (M N = N^T M N); N_k = I - J^+ J is symmetric positive
    semi-definite and has A N_k = J N_k = 0 too."""
    robot = panda
    fid = frame_id(robot, "panda_hand")
    q, u, y = _state(robot, 4)
    fs = frame_state(robot, fid, q, u)
    e_x = np.array([0.03, -0.01, 0.02])
    A = law.task_controls_coefficient(e_x, np.eye(3), fs.J)
    P = joint_law.nullprojector(A)
    M = robot.mass_matrix(q)
    Js = law.dynamically_consistent_inverse(fs.J, np.linalg.inv(M), 0.0)
    N = law.task_nullprojector(fs.J, Js)
    scale = np.linalg.norm(A) * np.linalg.norm(y)
    assert abs(A @ P @ y) < 1e-14 * scale
    assert abs(A @ N @ y) < 1e-12 * scale
    np.testing.assert_allclose(fs.J @ N @ y, 0.0, atol=1e-12 * np.linalg.norm(y))
    np.testing.assert_allclose(N @ N, N, atol=1e-10)
    np.testing.assert_allclose(M @ N, N.T @ M @ N, atol=1e-9)
    # the potentials' projector: orthogonal, so -N_k grad V is a descent of V; and it moves neither the frame nor phi
    Nk = law.kinematic_nullprojector(fs.J, 0.0)
    np.testing.assert_allclose(Nk, Nk.T, atol=1e-12)
    assert np.linalg.eigvalsh(Nk).min() > -1e-12
    assert abs(A @ Nk @ y) < 1e-12 * scale
    np.testing.assert_allclose(fs.J @ Nk @ y, 0.0, atol=1e-12 * np.linalg.norm(y))


def test_with_the_default_jacobian_damping_the_projectors_hold_to_its_size_not_exactly(panda):
    """lambda = 1e-8 damps J_# and J^+ always: J N, A N, M N - N^T M N, J N_k and A N_k are of order 1e-8 .. 1e-6
    (relative) at random Panda poses (measured: at most 3e-7, 3e-7, 4e-7, 3e-7 and 1.1e-6 over 200 poses), not 0
    as with lambda = 0 (docs/task_space.md, "The null-control"); P, exact, is untouched by it: P A^T = 0."""
    fid = frame_id(panda, "panda_hand")
    worst = np.zeros(5)
    for seed in range(20):
        q, u, y = _state(panda, seed)
        fs = frame_state(panda, fid, q, u)
        M = panda.mass_matrix(q)
        e_x = np.array([0.03, -0.01, 0.02])
        A = law.task_controls_coefficient(e_x, np.eye(3), fs.J)
        N = law.task_nullprojector(fs.J, law.dynamically_consistent_inverse(fs.J, np.linalg.inv(M)))
        Nk = law.kinematic_nullprojector(fs.J)
        a = np.abs(A).max()
        worst = np.maximum(worst, [np.abs(fs.J @ N).max(), np.abs(A @ N).max() / a,
                                   np.abs(M @ N - N.T @ M @ N).max() / np.abs(M).max(), np.abs(fs.J @ Nk).max(),
                                   np.abs(A @ Nk).max() / a])  # fmt: skip
        P = joint_law.nullprojector(A)
        assert np.abs(P @ A).max() < 1e-14 * a  # P removes the part along A^T
    assert np.all(worst < 1e-5) and np.all(worst > 1e-10), worst


def test_y_never_reaches_phi_ddot_the_particular_part_fades_with_the_realisation(panda):
    """With the exact P of (16), A P = 0: the objectives change tau but not A tau, whatever the realisation
    (here a state 2 um off the path, where A A_s^+ < 0.999); what (10) misses is the particular part's,
    A tau' - B' = (A A_s^+ - 1) B'."""
    from gid_pin.control.task.objectives import Damping, JointLimits, Manipulability, Posture

    fid = frame_id(panda, "panda_hand")
    q, u, _ = _state(panda, 5)
    x = frame_state(panda, fid, q, u).x
    lo, hi = panda.position_bounds()
    bare = gp.TaskSpaceGIDController(panda, "panda_hand", gp.Hold(x - np.array([2e-6, 0.0, 0.0])),
                                     objectives=[Damping(2.0)], implementation="python")  # fmt: skip
    full = gp.TaskSpaceGIDController(panda, "panda_hand", gp.Hold(x - np.array([2e-6, 0.0, 0.0])),
                                     objectives=[Posture(panda.coordinates(q) + 0.3, 10.0), JointLimits(lo, hi),
                                                 Manipulability(30.0), Damping(2.0)], implementation="python")
    s0, s1 = bare(0.0, q, u), full(0.0, q, u)
    assert s1.realisation < 0.999, s1.realisation
    assert np.linalg.norm(s1.tau - s0.tau) > 1e-3 * np.linalg.norm(s0.tau)  # the objectives act
    assert abs(s1.A @ s1.tau - s0.A @ s0.tau) < 1e-9 * np.linalg.norm(s1.A) * np.linalg.norm(s1.tau)
    M = panda.mass_matrix(q)
    fs = frame_state(panda, fid, q, u)
    drift = np.linalg.solve(M, panda.coriolis(q, u) + panda.gravity(q))
    w = law.task_feedforward(drift, law.dynamically_consistent_inverse(fs.J, np.linalg.inv(M)), fs.drift, np.zeros(3))
    tau_p = s1.tau - w  # tau' = A_s^+ B' + P y
    assert abs(s1.B) > 0
    assert float(s1.A @ tau_p) - s1.B == pytest.approx((s1.realisation - 1.0) * s1.B, rel=1e-6)
