"""Guards (gid_pin.control.guards): the law bounded and continuous at its own target, e_q = 0."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import RP_URDF

import gid_pin as gp
from gid_pin.config.config import load_config
from gid_pin.control import guards, law
from gid_pin.reference.trajectories import Sinusoid

GUARDED = ("floor", "error_damping", "feedforward", "handoff")


def test_handoff_weight_is_a_c1_step_from_epsilon_to_twice_epsilon():
    eps = 1e-3
    assert guards.handoff_weight(0.0, eps) == 0.0 and guards.handoff_weight(eps, eps) == 0.0
    assert guards.handoff_weight(2 * eps, eps) == 1.0 and guards.handoff_weight(1.0, eps) == 1.0
    assert guards.handoff_weight(1.5 * eps, eps) == pytest.approx(0.5)
    h = 1e-9
    for x in (eps, 2 * eps):  # the slope is 0 at both ends: the blend is C^1
        slope = (guards.handoff_weight(x + h, eps) - guards.handoff_weight(x - h, eps)) / (2 * h)
        assert abs(slope) < 1e-3 / eps


def test_error_controls_load_is_b_without_its_feedforward_term():
    rng = np.random.default_rng(0)
    e, ed, drift, qdd = rng.normal(size=(4, 5))
    B = law.controls_load(e, ed, drift, qdd, 7.0, 4.0)
    assert guards.error_controls_load(e, ed, 7.0, 4.0) == pytest.approx(B - 2 * e @ (drift + qdd), rel=1e-12)


def _controller(robot, ref, guard, **kw):
    n = robot.nv
    return gp.GIDController(robot, ref, gp.GIDParameters(Q=60 * np.eye(n), a1=7.0, a2=4.0, guard=guard, **kw))


@pytest.fixture(scope="module")
def rp():
    robot = gp.load_urdf(RP_URDF)
    return robot, Sinusoid(offset=[0.3, 2.0], amplitude=[0.4, 0.3], frequency=0.2, phase=[0.0, 1.0])


def _spread(ctrl, robot, ref, t, r, rng, k=24):
    """Largest difference of F over k directions of e_q on the sphere |e_q| = r (u = u_r = qd_r)."""
    x = ref(t)
    Fs = []
    for _ in range(k):
        d = rng.normal(size=robot.nv)
        q = robot.configuration(x.q + r * d / np.linalg.norm(d))
        Fs.append(ctrl(t, q, x.qd, x.qd).F)
    Fs = np.array(Fs)
    return float(np.max(np.linalg.norm(Fs[:, None] - Fs[None, :], axis=-1))), Fs.mean(axis=0)


@pytest.mark.parametrize("guard", GUARDED)
def test_each_guard_is_continuous_at_e_q_zero(rp, guard):
    """On shrinking spheres of e_q the forces converge: their spread over directions goes to 0."""
    robot, ref = rp
    ctrl = _controller(robot, ref, guard)
    rng = np.random.default_rng(1)
    spreads = [_spread(ctrl, robot, ref, 1.3, r, rng)[0] for r in (1e-2, 1e-4, 1e-6, 1e-8)]
    assert spreads[-1] < 1e-4 * max(1.0, spreads[0]), spreads
    assert all(b <= a * 1.01 + 1e-9 for a, b in zip(spreads, spreads[1:], strict=False)), spreads


def test_the_unguarded_law_is_discontinuous_at_e_q_zero(rp):
    """The paper's law, as printed: F on a sphere of radius 1e-8 still depends on the direction at O(1)."""
    robot, ref = rp
    spread, _ = _spread(_controller(robot, ref, "none"), robot, ref, 1.3, 1e-8, np.random.default_rng(1))
    assert spread > 1.0  # [N m]: the direction e_q / |e_q| decides the force, however small e_q is


@pytest.mark.parametrize("guard", ("feedforward", "handoff"))
def test_feedforward_guards_give_computed_torque_at_the_goal(rp, guard):
    """At e_q = 0, e_qd = 0 the command is the inverse dynamics of the reference, M qdd_r + C + G."""
    robot, ref = rp
    x = ref(0.7)
    q = robot.configuration(x.q)
    import pinocchio as pin

    F = _controller(robot, ref, guard)(0.7, q, x.qd, x.qd).F
    np.testing.assert_allclose(F, pin.rnea(robot.model, robot.data, q, x.qd, x.qdd), atol=1e-9)


def test_feedforward_guard_realises_the_servo_constraint_on_the_error_dynamics(rp):
    """A tau' = (A A_s^+) B': the null-space part never acts on (10), the particular part realises it."""
    robot, ref = rp
    ctrl = _controller(robot, ref, "feedforward")
    rng = np.random.default_rng(2)
    for _ in range(5):
        t = float(rng.uniform(0, 5))
        x = ref(t)
        q, u = robot.configuration(x.q + 0.3 * rng.normal(size=2)), x.qd + rng.normal(size=2)
        s = ctrl(t, q, u, u + 0.1 * rng.normal(size=2))
        w = -robot.forward_dynamics(q, u, np.zeros(2)) + x.qdd  # M^-1 (C + G) + qdd_r
        B_e = guards.error_controls_load(s.e_q, u - x.qd, 7.0, 4.0)
        assert s.A @ (s.tau - w) == pytest.approx(s.realisation * B_e, rel=1e-9, abs=1e-12)
        nrm2, scale = s.A @ s.A, np.sum(np.abs(s.e_u) ** 4)  # the DSGI's |e_u|_4^4 and the floor rho_0
        assert s.realisation == pytest.approx(nrm2 / (nrm2 + scale + 1e-6), rel=1e-12)


def test_guard_parameters_are_checked():
    with pytest.raises(gp.GIDError, match="guard"):
        gp.GIDParameters(Q=np.eye(2), guard="magic")
    for name in ("rho_0", "kappa", "epsilon"):
        with pytest.raises(gp.GIDError, match=name):
            gp.GIDParameters(Q=np.eye(2), **{name: 0.0})


# ------------------------------------------------------------------ started on the reference

def _on_reference(config, robot_name, guard, mode, duration, extra=()):
    cfg = load_config(config, [f"controller.guard={guard}", f"simulation.mode={mode}",
                               f"simulation.duration={duration}", *extra])  # fmt: skip
    urdf = RP_URDF if robot_name == "rp" else gp.find_robot(robot_name).urdf
    robot = gp.load_urdf(urdf, cfg.locked_joints)
    run = cfg.build(robot)
    x = run.controller.reference(0.0)
    run.q0, run.u0 = robot.configuration(x.q), x.qd.copy()
    return run.simulate()


DEFAULT_GUARD = gp.GIDParameters(Q=np.eye(1)).guard
#: the paper's reading of u_r, (41), which configs/ur5.yaml and configs/rp_sampled.yaml leave for u_r = q_r_dot
PRINTED = ("controller.reference_velocity=integrated",)
ARMS = [("rp", "rp.yaml"), ("ur5", "ur5.yaml"), ("panda", "panda.yaml")]


@pytest.mark.parametrize("arm, config", ARMS)
def test_started_on_the_reference_the_default_guard_stays_there(arm, config):
    """q0 = q_r(0), u0 = qd_r(0), continuous mode, 10 s: |e_q| <= 1e-6 all along."""
    from conftest import ROOT

    res = _on_reference(ROOT / "configs" / config, arm, DEFAULT_GUARD, "continuous", 10.0)
    assert res.status == "ok" and res.final_time == pytest.approx(10.0), res.message
    assert res.e_q_norm.max() <= 1e-6, res.e_q_norm.max()


@pytest.mark.parametrize("arm, config", ARMS)
def test_the_unguarded_law_leaves_the_reference_within_milliseconds(arm, config):
    """The paper's law as printed (guard: none, u_r integrated from (41)), started on the reference: a documented
    regression. (configs/ur5.yaml reads u_r = q_r_dot: with it the unguarded law runs the 0.5 s without diverging.)"""
    from conftest import ROOT

    res = _on_reference(ROOT / "configs" / config, arm, "none", "continuous", 0.5, PRINTED)
    assert res.status == "diverged" and res.final_time < 0.01, (res.status, res.final_time)


def test_a_sampled_loop_near_convergence_is_bounded_with_the_default_guard_and_runs_away_without():
    """UR5 at 1 kHz from 1e-4 rad off the reference, 3 s: the default guard stays near it; none, the law as printed
    (u_r of (41)), does not."""
    from conftest import ROOT

    out = {}
    for guard in (DEFAULT_GUARD, "none"):
        printed = PRINTED if guard == "none" else ()
        cfg = load_config(ROOT / "configs" / "ur5.yaml", [f"controller.guard={guard}", "simulation.duration=3",
                                                           *printed])  # fmt: skip
        robot = gp.load_urdf(gp.find_robot("ur5").urdf)
        run = cfg.build(robot)
        x = run.controller.reference(0.0)
        run.q0, run.u0 = robot.configuration(x.q + 1e-4 / np.sqrt(6)), x.qd.copy()
        out[guard] = run.simulate()
    ok, bad = out[DEFAULT_GUARD], out["none"]
    assert ok.status == "ok" and ok.e_q_norm.max() < 1e-2, (ok.message, ok.e_q_norm.max())
    assert bad.status == "diverged" and bad.final_time < 1.0, bad.message  # the watchdog, or u_r running away
