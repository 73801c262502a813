"""The controller on the RP arm: the servo-constraint (10) realised, |e_u(t0)| = 1.26,
and what each reading of the paper changes."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import Q0, U0

import gid_pin as gp
from gid_pin.control import law
from gid_pin.errors import ParameterError
from gid_pin.sim.continuous import SimulationOptions, simulate


def servo_residual(ctrl, t, q, u, u_r):
    """(phi_dd + a1 phi_d + a2 phi, its scale), phi_dd from (9) with the plant's ABA acceleration."""
    robot = ctrl.robot
    s = ctrl(t, q, u, u_r)
    ref = ctrl.reference(t)
    u_dot = robot.forward_dynamics(q, u, s.F)
    e_qd = u - ref.qd
    phi_dd = 2 * e_qd @ e_qd + 2 * s.e_q @ (u_dot - ref.qdd)
    a1, a2 = ctrl.params.a1, ctrl.params.a2
    terms = (phi_dd, a1 * s.phi_dot, a2 * s.phi)
    return sum(terms), max(abs(x) for x in terms), s


def test_exact_ccgi_realises_the_servo_constraint_10(rp_controller, rp_robot):
    ctrl = rp_controller(scaling="none")
    res = simulate(ctrl, rp_robot.configuration(Q0), U0, SimulationOptions(duration=0.5, dt=1e-3, log_interval=1e-3))
    assert res.status == "ok"
    assert res.phi.min() > 1.0  # the arc stays away from the singularity A = 0
    for k in range(0, len(res.t), 25):
        q = rp_robot.configuration(res.q[k])
        r, scale, _ = servo_residual(ctrl, res.t[k], q, res.u[k], res.u_r[k])
        assert abs(r) < 1e-9 * scale
    # and along the integrated arc: finite differences of the logged phi satisfy (10)
    h = 1e-3
    phi = res.phi
    phi_d = (phi[2:] - phi[:-2]) / (2 * h)
    phi_dd = (phi[2:] - 2 * phi[1:-1] + phi[:-2]) / h**2
    resid = phi_dd + 7.0 * phi_d + 4.0 * phi[1:-1]
    assert np.abs(resid).max() < 1e-4 * np.abs(phi_dd).max()


def test_dsgi_scales_the_servo_constraint_as_95(rp_controller, rp_robot):
    """With the DSGI, A tau_s = A A_s^+ B (95): the servo-constraint is realised only as e_u -> 0."""
    ctrl = rp_controller()
    q, u = rp_robot.configuration(Q0), U0
    u_r = ctrl.initial_reference_velocity()
    r, scale, s = servo_residual(ctrl, 0.0, q, u, u_r)
    A_s = law.dsgi(s.A, s.e_u, 4)
    expected = (float(s.A @ A_s) - 1.0) * s.B  # A tau_s - B
    assert r == pytest.approx(expected, rel=1e-9)
    assert abs(r) > 0.1 * scale  # at t0 the DSGI departs from (10) noticeably


def test_initial_velocity_error_is_the_papers_1_26(rp_controller, rp_robot):
    ctrl = rp_controller()
    s = ctrl(0.0, rp_robot.configuration(Q0), U0, ctrl.initial_reference_velocity())
    assert np.linalg.norm(s.e_u) == pytest.approx(1.26, abs=0.005)
    ctrl_d = rp_controller(reference_velocity="desired")
    s_d = ctrl_d(0.0, rp_robot.configuration(Q0), U0, np.zeros(2))
    np.testing.assert_allclose(s_d.u_r, ctrl.reference(0.0).qd)


@pytest.mark.parametrize("nullspace_gain", ["projected", "literal"])
def test_literal_gain_leaks_into_the_servo_constraint(rp_controller, rp_robot, nullspace_gain):
    ctrl = rp_controller(nullspace_gain=nullspace_gain)
    t = 1.0
    ref = ctrl.reference(t)
    for offset, damped in ((np.array([0.1, -0.05]), True), (np.array([0.8, 0.5]), False)):
        q = rp_robot.configuration(ref.q + offset)
        u = ref.qd + np.array([0.3, -0.2])
        s = ctrl(t, q, u, ref.qd)
        assert s.damped is damped
        leak = float(s.A @ s.tau) - float(s.A @ law.dsgi(s.A, s.e_u, 4)) * s.B
        if nullspace_gain == "projected":
            assert abs(leak) < 1e-10
        else:
            assert abs(leak) > 1e-3


def test_kronecker_and_closed_form_give_the_same_control(rp_controller, rp_robot):
    a, b = rp_controller(), rp_controller(sylvester="kronecker")
    rng = np.random.default_rng(0)
    for _ in range(10):
        t = rng.uniform(0, 10)
        ref = a.reference(t)
        q = rp_robot.configuration(ref.q + rng.normal(scale=0.3, size=2))
        u, u_r = rng.normal(size=2), rng.normal(size=2)
        sa, sb = a(t, q, u, u_r), b(t, q, u, u_r)
        np.testing.assert_allclose(sa.F, sb.F, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(sa.u_r_dot, sb.u_r_dot, rtol=1e-9, atol=1e-9)


def test_gain_satisfies_the_lyapunov_equation_69(rp_controller, rp_robot):
    """Outside the damped region X solves P~ X + X P~ = -(P_dot + P Q - 4 P M^-1 C_m)."""
    ctrl = rp_controller()
    t = 0.5
    ref = ctrl.reference(t)
    q = rp_robot.configuration(ref.q + np.array([0.9, -0.4]))
    u, u_r = np.array([0.2, 0.1]), np.array([0.5, -0.3])
    s = ctrl(t, q, u, u_r)
    assert not s.damped
    A = s.A
    P, Pt = law.nullprojector(A), law.perturbed_nullprojector(A, 0.9)
    Pdot = law.nullprojector_rate(A, 2 * (u - ref.qd))
    Minv_Cm = np.linalg.solve(rp_robot.mass_matrix(q), rp_robot.coriolis_jacobian(q, u_r))
    R = Pdot + P @ (60 * np.eye(2)) - 4 * P @ Minv_Cm
    np.testing.assert_allclose(Pt @ s.X + s.X @ Pt, -R, atol=1e-10)


def test_bad_parameters_raise_the_librarys_error(rp_robot):
    from gid_pin.control.controller import GIDController, GIDParameters
    from gid_pin.errors import GIDError
    from gid_pin.reference.trajectories import PaperRPReference

    with pytest.raises(GIDError, match="nullspace_gain: expected one of projected, literal"):
        GIDParameters(Q=np.eye(2), nullspace_gain="both")
    with pytest.raises(GIDError, match="Q: expected a 2x2 matrix"):
        GIDController(rp_robot, PaperRPReference(), GIDParameters(Q=np.eye(3)))


def test_reset_and_step_run_the_law_in_a_users_loop(rp_controller):
    """step() returns F of the law at the controller's own u_r and advances u_r by Euler on (41)."""
    c = rp_controller()
    q, u = c.robot.configuration([-np.pi / 2, 2.8]), np.array([0.4, -0.2])
    with pytest.raises(ParameterError, match="reset"):
        c.step(0.0, q, u, 1e-3)
    c.reset(0.0, q, u)
    u_r0 = c.reference_velocity
    assert np.array_equal(u_r0, c.reference(0.0).qd)
    F = c.step(0.0, q, u, 1e-3)
    direct = c(0.0, q, u, u_r0)
    assert np.array_equal(F, direct.F) and c.last is not None
    assert np.allclose(c.reference_velocity, u_r0 + 1e-3 * direct.u_r_dot, rtol=0, atol=1e-15)
    with pytest.raises(ParameterError, match="dt"):
        c.step(1e-3, q, u, 0.0)
    with pytest.raises(gp.GIDError, match="expected 2 values"):
        c.step(1e-3, q, u[:1], 1e-3)


def test_a_loop_of_steps_tracks_like_the_simulator(rp_controller):
    """Ticks at 1 ms with a semi-implicit Euler plant follow the RK4 run closely (an O(dt) method against RK4)."""
    c = rp_controller()
    q0, u0 = c.robot.configuration([-np.pi / 2, 2.8]), np.array([0.4, -0.2])
    dt, T = 1e-3, 4.0
    ref_run = gp.simulate(c, q0, u0, gp.SimulationOptions(duration=T, dt=dt))
    c.reset(0.0, q0, u0)
    q, u = q0.copy(), u0.copy()
    for k in range(round(T / dt)):
        F = c.step(k * dt, q, u, dt)
        u = u + dt * c.robot.forward_dynamics(q, u, F)
        q = c.robot.integrate(q, dt * u)
    e_loop = np.linalg.norm(c.robot.difference(c.robot.configuration(c.reference(T).q), q))
    assert e_loop < 0.5 * ref_run.e_q_norm[0]  # the error fell
    assert abs(e_loop - ref_run.e_q_norm[-1]) < 1e-4 * ref_run.e_q_norm[0]  # measured: 1.3e-6 rad apart


def test_step_refuses_non_finite_forces(rp_controller):
    c = rp_controller()
    q, u = c.robot.configuration([-np.pi / 2, 2.8]), np.array([0.4, -0.2])
    c.reset(0.0, q, u)
    before = c.reference_velocity
    with pytest.raises(gp.GIDError, match="non-finite forces"):  # finite state, forces past the floats' range
        c.step(0.0, q, np.array([1e200, 0.0]), 1e-3)
    assert np.array_equal(c.reference_velocity, before)  # nothing was updated
    with pytest.raises(gp.ParameterError, match="^u: expected 2 finite numbers"):  # a state that is not finite
        c.step(0.0, q, np.array([np.nan, 0.0]), 1e-3)
    assert np.array_equal(c.reference_velocity, before)


@pytest.mark.parametrize("sylvester", ["closed_form", "kronecker"])
@pytest.mark.parametrize("scale", [1.0, 0.05])  # |A| = 1.6 (the CCNP (16)) and 0.08 < beta (damped, (109))
def test_the_null_control_gain_solves_its_lyapunov_equation_on_both_sides_of_beta(scale, sylvester):
    """null_control_gain: X solves P~_d X + X P~_d = -R of (69) with R = P_dot + P Q - 4 P M^-1 C_m (68), where
    P, P_dot and P~_d are the damped forms (109) inside |A| < beta and (16), (24) outside; reported as damped."""
    from gid_pin.control.controller import null_control_gain

    rng = np.random.default_rng(3)
    prm = gp.GIDParameters(Q=np.diag([3.0, 5.0, 7.0]), beta=0.6, delta=0.1, sylvester=sylvester)
    A = scale * np.array([1.2, -0.8, 0.7])
    A_dot = rng.normal(size=3)
    Minv_Cm = rng.normal(size=(3, 3))
    X, damped = null_control_gain(prm, A, A_dot, Minv_Cm)
    assert damped == (scale < 1.0)
    if damped:
        P, P_dot = law.damped_nullprojector(A, prm.beta), law.damped_nullprojector_rate(A, A_dot, prm.beta)
    else:
        P, P_dot = law.nullprojector(A), law.nullprojector_rate(A, A_dot)
    R = P_dot + P @ prm.Q - 4.0 * P @ Minv_Cm
    Pt = law.damped_perturbed_nullprojector(A, prm.h, prm.beta)
    np.testing.assert_allclose(Pt @ X + X @ Pt, -R, atol=1e-12 * np.abs(R).max())
