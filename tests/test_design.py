"""The design procedure on the RP arm against the paper's closed forms (124), (125), (116)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import Q0, RP_CONFIG, RP_URDF, U0

from gid_pin.dynamics.rp_arm import RPArm
from gid_pin.studies.design import (
    Box,
    design_report,
    domain_of_attraction_estimate,
    inf_mass_matrix_eigenvalue,
    reference_velocity_bound,
    servo_constraint_roots,
    sup_coriolis_jacobian_norm,
)

V = math.pi**2 / 6  # the paper's bound on |u_r1| and |u_r2|
PAPER_Q_BOX = Box(np.array([-math.pi, 0.0]), np.array([math.pi, 3.5]))  # |q2| <= 3.5 m
PAPER_U_BOX = Box(np.array([-V, -V]), np.array([V, V]))


def test_servo_constraint_roots():
    roots, over = servo_constraint_roots(7, 4)
    np.testing.assert_allclose(sorted(roots.real), sorted([(-7 - math.sqrt(33)) / 2, (-7 + math.sqrt(33)) / 2]))
    assert over
    roots, over = servo_constraint_roots(1, 4)
    assert not over and np.all(np.abs(roots.imag) > 0)


def test_sampled_sup_is_the_analytic_sup_of_125_over_the_papers_box(rp_robot):
    analytic = RPArm().coriolis_jacobian_norm([0.0, 3.5], [V, V])  # (125) is monotone: the corner
    found = sup_coriolis_jacobian_norm(rp_robot, PAPER_Q_BOX, PAPER_U_BOX, samples=500, seed=1)
    assert found.value >= analytic - 1e-6
    assert found.value <= analytic + 1e-9  # sampling never exceeds the true sup
    assert found.q[1] == pytest.approx(3.5)


def test_inf_lambda_min_M_is_m2(rp_robot):
    found = inf_mass_matrix_eigenvalue(rp_robot, PAPER_Q_BOX, samples=200)
    assert found.value == pytest.approx(7.0, abs=1e-9)


def test_domain_estimate_85_is_the_quadratic_remainder(rp_robot):
    """C is quadratic in u, so the remainder g of (58) is C(q0, e_u(t0))."""
    arm = RPArm()
    q0 = rp_robot.configuration(Q0)
    u_r0 = np.array([V, 0.0])
    e_u0, e_ug = domain_of_attraction_estimate(rp_robot, q0, U0, u_r0, sup_sigma=50.0)
    assert e_u0 == pytest.approx(1.26, abs=0.005)
    assert e_ug == pytest.approx(np.linalg.norm(arm.coriolis(Q0, U0 - u_r0)) / 100.0, rel=1e-12)


def test_reference_velocity_bound_of_the_rp_reference(rp_controller):
    vb = reference_velocity_bound(rp_controller().reference, 12.0)
    assert vb[0] == pytest.approx(V, rel=1e-9)  # |q_r1_dot| peaks at t = 0, 12 s
    assert 0 < vb[1] < V  # the paper's pi^2/6 bounds |q_r2_dot| loosely


def test_design_report_on_the_papers_example(rp_controller, rp_robot):
    ctrl = rp_controller()
    r = design_report(ctrl, rp_robot.configuration(Q0), U0, 40.0, velocity_bound=[V, V], samples=300)
    sup = RPArm().coriolis_jacobian_norm([0.0, 3.5], [V, V])
    assert r.gamma_min == pytest.approx(2 * sup, rel=1e-6)
    assert r.gamma_ok == (100 > r.gamma_min)
    assert r.Q_threshold == pytest.approx(2 * 100 / 7, rel=1e-9)
    assert r.Q_ok == (60 > r.Q_threshold)
    assert r.in_domain == (r.e_u0_norm < r.e_u_gamma_norm)


def test_sampled_data_index_and_the_discrete_damping_it_stands_for():
    """dt lambda_max(Q)/2 = k dt of a held damping; with one tick of delay it is stable below 1, real below 1/4."""
    from gid_pin.studies.design import SAMPLED_INDEX_MAX, sampled_data_index

    Q = np.diag([100.0, 2000.0])
    assert sampled_data_index(Q, 1000.0) == pytest.approx(1.0)
    assert sampled_data_index(Q, 500.0) == pytest.approx(2.0)

    def delayed(kdt, n=400):  # u_k+1 = u_k - k dt u_k-1, from u = 1, 1
        u = [1.0, 1.0]
        for _ in range(n):
            u.append(u[-1] - kdt * u[-2])
        return np.array(u)

    assert np.abs(delayed(0.9)[-50:]).max() < 1e-3 and np.abs(delayed(1.1)[-50:]).max() > 1e3
    assert np.all(delayed(SAMPLED_INDEX_MAX) > 0)  # no tick-to-tick sign flips at the accepted limit
    assert np.any(delayed(0.3) < 0)  # complex roots just above it


def test_design_reports_the_rate_limit(capsys, tmp_path):
    from gid_pin.cli import main

    assert main(["design", "--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--out", str(tmp_path),
                 "--set", "design.samples=50", "--set", "simulation.control_rate=100",
                 "--set", "controller.Q=60"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "sampled loop at 100 Hz: dt lambda_max(Q) / 2 = 0.3 > 0.25" in out and "c <= 50" in out


def test_the_rate_bound_of_the_servo_bandwidth_keeps_its_phase_margin():
    """At omega = bandwidth_for_rate the loop (2 omega s + omega^2) / s^2 with the dead time (d + 1/2) dt of the
    hold and the delay has exactly 45 deg of phase margin (measured on its frequency response)."""
    from gid_pin.studies.design import PHASE_MARGIN_DEG, bandwidth_for_rate

    for rate, delay in ((1000.0, 0), (1000.0, 1), (500.0, 2)):
        w = bandwidth_for_rate(rate, delay)
        tau = (delay + 0.5) / rate
        s = 1j * np.logspace(-1, 5, 200_001)
        L = (2 * w * s + w * w) / s**2 * np.exp(-s * tau)
        k = int(np.argmin(np.abs(np.abs(L) - 1.0)))
        margin = 180.0 + np.degrees(np.angle(L[k]))
        assert margin == pytest.approx(PHASE_MARGIN_DEG, abs=0.05), (rate, delay, margin)
    assert bandwidth_for_rate(1000.0, 0) == pytest.approx(531.6, abs=0.1)
    assert bandwidth_for_rate(1000.0, 1) == pytest.approx(531.6 / 3, abs=0.1)


def test_the_effort_bound_is_where_the_first_command_meets_the_limits(rp_robot):
    import gid_pin as gp
    from gid_pin.studies.design import bandwidth_for_effort

    ref = gp.PaperRPReference(1.0)
    w = bandwidth_for_effort(rp_robot, ref, rp_robot.configuration(Q0), U0, 500.0)
    assert w == pytest.approx(1.74, abs=0.01)  # the paper's start: 2.4 rad off its reference
    r = ref(0.0)
    e, ed = rp_robot.difference(rp_robot.configuration(r.q), rp_robot.configuration(Q0)), U0 - r.qd
    q0 = rp_robot.configuration(Q0)
    G = rp_robot.gravity(q0)

    def peak(om):
        F = rp_robot.coriolis(q0, U0, G) + G + rp_robot.mass_matrix(q0) @ (r.qdd - 2 * om * ed - om * om * e)
        return float(np.max(np.abs(F) / rp_robot.effort_limits()))

    assert peak(w) <= 1.0 < peak(1.01 * w)


@pytest.mark.parametrize("guard, applies", [("feedforward", False), ("none", True)])
def test_design_judges_81_and_83_only_where_the_guard_applies_them(capsys, tmp_path, guard, applies):
    from gid_pin.cli import main

    assert main(["design", "--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--out", str(tmp_path),
                 "--set", "design.samples=50", "--set", f"controller.guard={guard}"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if "(81)" in ln or "(83)" in ln]
    assert lines and all(("does not apply under guard feedforward" in ln) != applies for ln in lines[1:]), out
    step7 = next(ln for ln in out.splitlines() if ln.startswith("step 7"))
    assert ("does not apply under guard feedforward" in step7) != applies, step7
    assert (" in D" in step7 or "NOT in the estimated domain D" in step7) == applies, step7
    assert "gains   servo bandwidth omega = 0.6277 1/s" in out and "the effort limits omega <= 1.74" in out
