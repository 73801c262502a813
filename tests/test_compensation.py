"""Compensation (gid_pin/control/compensation): the observer's residual, the integral action, the URDF's friction,
and the wrapper that gives every controller of the family the same correction."""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import ROOT, compiled_against_python

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.control.compensation import Compensated, IntegralAction, ModelFriction, ModelTerms, MomentumObserver
from gid_pin.sim.plants import PinocchioPlant, PlantSpec

UR5 = gp.find_robot("ur5").urdf
UR5_CONFIG = ROOT / "configs" / "ur5.yaml"


@pytest.fixture(scope="module")
def ur5():
    return gp.load_urdf(UR5)


def test_the_momentum_identity_the_observer_rests_on(ur5):
    """p = M(q) u obeys p_dot = tau + C^T(q, u) u - G(q) along the arm's motion (Pinocchio's C, M_dot = C + C^T):
    a central difference of p along an ABA trajectory against the right-hand side."""
    rng = np.random.default_rng(3)
    q, u, tau = ur5.configuration(rng.uniform(-1, 1, 6)), rng.uniform(-1, 1, 6), rng.uniform(-20, 20, 6)
    h = 1e-6

    def state(t):  # (q, u) at t, integrated from t = 0 in small RK4 steps with tau held
        qq, uu, n = q, u, 200
        s = t / n
        for _ in range(n):
            a1 = ur5.forward_dynamics(qq, uu, tau)
            a2 = ur5.forward_dynamics(ur5.integrate(qq, s / 2 * uu), uu + s / 2 * a1, tau)
            a3 = ur5.forward_dynamics(ur5.integrate(qq, s / 2 * (uu + s / 2 * a1)), uu + s / 2 * a2, tau)
            a4 = ur5.forward_dynamics(ur5.integrate(qq, s * (uu + s / 2 * a2)), uu + s * a3, tau)
            qq = ur5.integrate(qq, s / 6 * (uu + 2 * (uu + s / 2 * a1) + 2 * (uu + s / 2 * a2) + (uu + s * a3)))
            uu = uu + s / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        return qq, uu

    qp, up = state(h)
    p = lambda qq, uu: ur5.mass_matrix(qq) @ uu  # noqa: E731
    p_dot = (p(qp, up) - p(q, u)) / h
    terms = ModelTerms(ur5, q, u)
    rhs = tau + terms.C.T @ u - terms.G
    np.testing.assert_allclose(p_dot, rhs, atol=1e-4 * np.abs(rhs).max())
    # the form the observer sums: C^T u - G = M_dot u - n, n = C u + G (nonLinearEffects), M_dot u by differences
    M_dot_u = (ur5.mass_matrix(ur5.integrate(q, h * u)) - ur5.mass_matrix(ur5.integrate(q, -h * u))) / (2 * h) @ u
    np.testing.assert_allclose(terms.C.T @ u - terms.G, M_dot_u - terms.nle, atol=1e-6 * np.abs(terms.G).max())


class _Plain:
    """A test controller: gravity plus M(q) times a PD about a fixed posture, with the protocol's reset/step/last."""

    def __init__(self, robot, q_goal):
        self.robot, self.q_goal = robot, q_goal
        self.reference = gp.Sinusoid(robot.coordinates(q_goal), [0.0] * robot.nv, [0.0] * robot.nv,
                                     [0.0] * robot.nv)  # fmt: skip
        self.watchdog, self.last = None, None

    def reset(self, t0, q0, u0):
        self.last = None

    def step(self, t, q, u, dt):
        e = self.robot.difference(self.q_goal, q)
        F = self.robot.gravity(q) - self.robot.mass_matrix(q) @ (400.0 * e + 40.0 * u)
        self.last = gp.ControlStep(F / 1.0, F, u * 0, u * 0, e, u, float(e @ e), 0.0, 2 * e, e, 0.0,
                                   np.zeros((6, 6)), False, self.q_goal, u * 0)  # fmt: skip
        return F

    @property
    def reference_velocity(self):
        return np.zeros(self.robot.nv)


def test_the_observer_residual_converges_to_a_torque_the_model_does_not_know(ur5):
    """On a model of its own, a constant torque tau_d added at the plant's input: r -> tau_d at the rate K_O
    (the compensation is not applied, so only the estimate is measured)."""
    q0 = ur5.configuration([0.1, -1.0, 1.5, -1.5, -1.5, 0.1])
    ctrl = _Plain(ur5, q0)
    obs = MomentumObserver(ur5, gain=50.0)
    tau_d = np.array([3.0, -8.0, 5.0, 1.0, -0.5, 0.2])
    plant = PinocchioPlant(ur5, PlantSpec(plant_dt=2.5e-4))
    q, u = ur5.configuration([0.0, -1.1, 1.4, -1.6, -1.4, 0.0]), np.zeros(6)  # moving: the arm settles
    plant.reset(q, u)
    obs.reset(0.0, q, u)
    dt = 1e-3
    history = []
    for k in range(1500):
        F = ctrl.step(k * dt, q, u, dt)
        obs.correction(k * dt, ModelTerms(ur5, q, u), ctrl.last, dt)
        obs.sent(F)
        plant.advance(F + tau_d, dt)
        q, u = plant.q, plant.u
        history.append(obs.r.copy())
    r = np.array(history)
    err = np.abs(r - tau_d).max(axis=1)
    assert err[-1] < 1e-3 * np.abs(tau_d).max(), err[-1]  # converged (measured 2e-9 relative)
    # a first-order filter of bandwidth K_O: after 1/K_O = 20 ms about 1/e of the step is left
    assert 0.2 < err[19] / np.abs(tau_d).max() < 0.5, err[19]


def test_the_integral_action_removes_a_constant_torque_and_freezes_while_saturated(ur5):
    robot = ur5
    q0 = robot.configuration([0.1, -1.0, 1.5, -1.5, -1.5, 0.1])
    ctrl = _Plain(robot, q0)
    ia = IntegralAction(robot, gain=2000.0)
    tau_d = np.array([3.0, -8.0, 5.0, 1.0, -0.5, 0.2])
    plant = PinocchioPlant(robot, PlantSpec(plant_dt=1e-3))
    q, u = q0, np.zeros(6)
    plant.reset(q, u)
    ia.reset(0.0, q, u)
    for k in range(6000):
        F = ctrl.step(k * 1e-3, q, u, 1e-3) + ia.correction(k * 1e-3, ModelTerms(robot, q, u), ctrl.last, 1e-3)
        ia.sent(F)
        plant.advance(F + tau_d, 1e-3)
        q, u = plant.q, plant.u
    e = np.linalg.norm(robot.difference(q0, q))
    assert e < 1e-6, e  # the PD alone leaves about |M^-1 tau_d| / 400
    z = ia.z.copy()
    ia._effort = np.full(6, 1e-9)  # every joint "saturated": the integral stops
    ia.correction(6.0, ModelTerms(robot, q, u), ctrl.last._replace(e_q=np.ones(6)), 1e-3)
    ia.sent(np.ones(6))
    np.testing.assert_array_equal(ia.z, z)


def test_the_urdfs_friction_is_read_into_the_model():
    panda = gp.find_robot("panda").urdf
    assert 'damping="0.003"' in panda.read_text()
    robot = gp.load_urdf(panda, {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    f = ModelFriction.of(robot)
    np.testing.assert_allclose(f.viscous, 0.003)
    np.testing.assert_allclose(f(np.zeros(7)), 0.0)
    u = np.array([0.5, -0.5, 1.0, 0.0, 2.0, -3.0, 0.1])
    np.testing.assert_allclose(f(u), f.viscous * u + f.coulomb * np.tanh(u / 0.01))
    assert ModelFriction.of(gp.load_urdf(ROOT / "urdf" / "rp.urdf")) is None  # the paper's arm declares none
    assert ModelFriction.of(gp.load_urdf(UR5)) is None  # example-robot-data's UR5 too


def test_a_declared_damping_is_tracked_with_the_friction_in_the_model(tmp_path):
    """pybullet's KUKA iiwa declares damping 0.5 (issue "Model error": 0.49 rad off with the default config).
    Here the UR5 with <dynamics damping="0.5"/> on every joint: with the friction in the model the error is that of
    the undamped arm; without it, far larger."""
    urdf = tmp_path / "ur5_damped.urdf"
    text, n = re.subn(r'<dynamics damping="[^"]*"', '<dynamics damping="0.5"', UR5.read_text())
    assert n == 6
    urdf.write_text(text)
    errors = {}
    for mf in ("true", "false"):
        cfg = load_config(UR5_CONFIG, ["simulation.mode=sampled", "simulation.duration=6", "simulation.plant_dt=1e-3",
                                       "controller.compensation=none", f"controller.model_friction={mf}"])  # fmt: skip
        out = cfg.build(load_model(urdf, cfg)).simulate()
        errors[mf] = float(np.max(out.e_q_norm[out.t >= 4.0]))
    assert errors["true"] < 1e-3 and errors["false"] > 5 * errors["true"], errors  # measured 2.9e-4 and 8.5e-2


def _run(*overrides, duration=6.0):
    cfg = load_config(UR5_CONFIG, ["simulation.mode=sampled", f"simulation.duration={duration}",
                                   "simulation.plant_dt=1e-3", *overrides])  # fmt: skip
    robot = load_model(UR5, cfg)
    return cfg.build(robot)


def test_switched_off_the_controller_is_todays_bit_for_bit(ur5):
    """compensation none and no model friction: the run's controller is the bare GID controller itself, and a
    Compensated with nothing in it returns its F unchanged."""
    run = _run("controller.compensation=none", "controller.model_friction=false")
    assert isinstance(run.controller, gp.GIDController)
    wrapped = Compensated(_run("controller.compensation=none", "controller.model_friction=false").controller)
    bare = run.controller
    q, u = run.q0, run.u0
    bare.reset(0.0, q, u)
    wrapped.reset(0.0, q, u)
    for k in range(5):
        F1 = bare.step(k * 1e-3, q, u + 0.01 * k, 1e-3)
        F2 = wrapped.step(k * 1e-3, q, u + 0.01 * k, 1e-3)
        assert np.array_equal(F1, F2)


@pytest.mark.parametrize("kind", ["gid", "computed_torque"])
def test_with_masses_x1_2_the_observer_tracks_where_the_controller_alone_does_not(kind):
    """A sampled loop at 1 kHz, plant masses x1.2: the error at the end of 6 s with the observer, and without."""
    res = {}
    for comp in ("observer", "none"):
        run = _run(f"controller.type={kind}", f"controller.compensation={comp}", "plant.mass_scale=1.2")
        out = run.simulate()
        assert out.status == "ok", out.message
        res[comp] = float(np.max(out.e_q_norm[out.t >= 4.0]))
    assert res["observer"] < 2e-3, res  # measured: gid 6.1e-4 (none 0.10), computed torque 3.6e-4 (none 0.08)
    assert res["none"] > 10 * res["observer"], res


def test_the_compensation_keys_reach_the_mechanisms():
    run = _run("controller.compensation=[observer, integral]", "controller.observer_gain=70",
               "controller.observer_filter=none", "controller.integral_gain=12")  # fmt: skip
    obs, ia = run.controller.mechanisms
    assert isinstance(obs, MomentumObserver) and obs.gain == 70 and obs.filter is None
    assert isinstance(ia, IntegralAction) and ia.gain == 12
    run = _run("controller.compensation=integral")
    assert run.controller.mechanisms[0].gain == pytest.approx(10.0**3 / 16)  # omega = 10: omega^3 / 16
    from gid_pin.errors import ConfigWarning

    with pytest.warns(ConfigWarning, match="sampled mode only") as said:
        cont = load_config(UR5_CONFIG, ["simulation.mode=continuous"])
        assert not cont.compensation().mechanisms
        cont.build(load_model(UR5, cont))
    assert len(said) == 1  # said once, however often the config is read


def test_the_compiled_observer_gives_the_python_mechanisms_numbers():
    """Friction + observer in one C++ call (gid_pin._native.Observer) against the Python mechanisms, tick by tick
    along a sampled run of the Panda (whose URDF declares damping)."""
    from gid_pin.control import native

    if not native.available():
        pytest.skip(native.reason())
    cfg = load_config(ROOT / "configs" / "panda.yaml",
                      ["simulation.mode=sampled", "simulation.duration=0.3", "simulation.plant_dt=1e-3",
                       "plant.mass_scale=1.2"])  # fmt: skip
    robot = load_model(gp.find_robot("panda").urdf, cfg)
    fast, slow = cfg.build(robot).controller, cfg.build(robot).controller
    slow = Compensated(slow.inner, slow.mechanisms, slow.friction, implementation="python")
    assert fast._core is not None and slow._core is None and fast.friction is not None
    worst, q, u = compiled_against_python(fast, slow, cfg.build(robot), 300, 1e-3)
    assert worst < 1e-12, worst
    np.testing.assert_allclose(fast(0.3, q, u, fast.reference_velocity).F, slow(0.3, q, u, slow.reference_velocity).F,
                               rtol=1e-12, atol=1e-12)  # fmt: skip


def test_the_regressor_observer_explains_the_residual_of_a_known_parameter_change(ur5):
    """Phi delta = H[Y delta]: with the plant's last body 1 kg heavier (a point 5 cm off), Phi (theta0 - theta*)
    equals the observer's residual along the run (no estimate is applied: adaptation ~ 0)."""
    from gid_pin.control.compensation import AdaptivePayload
    from gid_pin.sim.plants import Payload, perturbed_model

    spec = PlantSpec(plant_dt=1e-3, payload=Payload("wrist_3_link", 1.0, (0.0, 0.0, 0.05)))
    plant = PinocchioPlant(ur5, spec)
    mech = AdaptivePayload(ur5, 150.0, None, 1e-12)
    j = ur5.model.njoints - 1
    delta = mech.theta0 - np.array(perturbed_model(ur5, spec).model.inertias[j].toDynamicParameters())
    run = _run("controller.compensation=none", "controller.model_friction=false")
    ctrl = Compensated(run.controller, [mech], implementation="python")
    q, u = run.q0, run.u0
    plant.reset(q, u)
    ctrl.reset(0.0, q, u)
    worst = 0.0
    for k in range(1500):
        F = ctrl.step(k * 1e-3, q, u, 1e-3)
        if k > 50:
            r = mech.observer.r
            worst = max(worst, float(np.abs(r - mech.Phi @ delta).max() / np.abs(r).max()))
        plant.advance(F, 1e-3)
        q, u = plant.q, plant.u
    # the two sums are the same first-order recursion, one driven by the applied torque through the plant and one by
    # the regressor: they agree to first order in the tick (measured 2.1e-3 of |r| at 1 ms)
    assert worst < 5e-3, worst


@pytest.mark.parametrize("mass", [1.0, 5.0])
def test_the_adaptive_law_recovers_a_known_payload(mass):
    """UR5, a sampled loop at 1 kHz, a payload the model does not know at the last link (5 cm off its frame): the
    estimated mass within 5 % by 12 s (the issue asks 10 % by 20 s), and the arm tracks."""
    run = _run("controller.compensation=adaptive", f"plant.payload={{link: wrist_3_link, mass: {mass}, "
               "offset: [0, 0, 0.05]}", duration=12.0)  # fmt: skip
    out = run.simulate()
    assert out.status == "ok", out.message
    est = run.controller.report()["adaptive"]
    assert abs(est["payload_mass_kg"] - mass) < 0.05 * mass, est["payload_mass_kg"]  # measured 0.99 and 4.94 at 10 s
    assert float(np.max(out.e_q_norm[out.t >= 8.0])) < 3e-3
    theta = np.array(est["parameters"])
    import pinocchio as pin

    body = pin.Inertia.FromDynamicParameters(theta)
    assert body.mass > 0 and np.all(np.linalg.eigvalsh(body.inertia) >= -1e-12)  # physical


def test_the_consistent_projection_keeps_a_body_physical():
    import pinocchio as pin

    from gid_pin.control.compensation.adaptive import consistent

    bad = np.array([-1.0, 0.1, 0.0, 0.0, -0.5, 0.0, 2.0, 0.0, 0.0, 0.1])  # negative mass, indefinite inertia
    body = pin.Inertia.FromDynamicParameters(consistent(bad))
    w = np.linalg.eigvalsh(body.inertia)
    assert body.mass > 0 and np.all(w >= -1e-12) and w[2] <= w[0] + w[1] + 1e-12
    box = pin.Inertia.FromBox(2.0, 0.3, 0.1, 0.05)  # a physical body (a 2 kg box, 12 cm off its frame) is left alone
    good = np.array(pin.Inertia(box.mass, np.array([0.1, -0.05, 0.04]), box.inertia).toDynamicParameters())
    np.testing.assert_allclose(consistent(good), good, atol=1e-12)


def test_the_model_coulomb_friction_is_fed_forward_at_the_reference_velocity_or_at_u():
    """controller.coulomb_on: c tanh(v / v_c) with v = q_r_dot (reference) or u (measured); b u in both."""
    b, c = np.array([1.0, 2.0]), np.array([0.5, 3.0])
    u, qd_r = np.array([0.0, -0.2]), np.array([0.3, 0.0])
    ref, meas = ModelFriction(b, c, 1e-2, "reference"), ModelFriction(b, c, 1e-2, "measured")
    np.testing.assert_allclose(ref(u, qd_r), b * u + c * np.tanh(qd_r / 1e-2))
    np.testing.assert_allclose(meas(u, qd_r), b * u + c * np.tanh(u / 1e-2))
    np.testing.assert_allclose(ref(u), meas(u))  # no reference velocity given: at u
    with pytest.raises(ValueError, match="on is one of reference, measured"):
        ModelFriction(b, c, 1e-2, "commanded")
    # the default per space: q_r_dot in joint space; u in task space, whose J_# x_r_dot has no self-motion
    assert load_config(UR5_CONFIG).compensation().coulomb_on == "reference"
    task = ROOT / "configs" / "ur5_task.yaml"
    assert load_config(task).compensation().coulomb_on == "measured"
    assert load_config(task, ["controller.coulomb_on=reference"]).compensation().coulomb_on == "reference"
    with pytest.raises(gp.ConfigError, match=r"controller\.coulomb_on=both: expected one of reference, measured"):
        load_config(UR5_CONFIG, ["controller.coulomb_on=both"])
    with pytest.raises(gp.ConfigError, match=r"plant\.mujoco_friction=soft: expected plant\.engine: mujoco"):
        load_config(UR5_CONFIG, ["plant.mujoco_friction=soft"])


@pytest.mark.parametrize("on", ["reference", "measured"])
def test_the_compiled_observer_feeds_the_coulomb_friction_forward_as_python_does(on):
    """The z1 (its URDF declares damping and friction on every joint) along a sampled run: the compiled observer with
    the Coulomb term at q_r_dot or at u gives the Python mechanisms' F, tick by tick."""
    from gid_pin.control import native

    if not native.available():
        pytest.skip(native.reason())
    cfg = load_config(ROOT / "configs" / "default.yaml",
                      ["simulation.duration=0.2", f"controller.coulomb_on={on}"])  # fmt: skip
    robot = load_model(gp.find_robot("z1").urdf, cfg)
    fast, slow = cfg.build(robot).controller, cfg.build(robot).controller
    slow = Compensated(slow.inner, slow.mechanisms, slow.friction, implementation="python")
    assert fast._core is not None and slow._core is None and fast.friction.on == on
    worst, _, _ = compiled_against_python(fast, slow, cfg.build(robot), 200, 1e-3)
    assert worst < 1e-10, worst
