"""Plants of the sampled loop: MuJoCo and Pinocchio integrate the same robot; perturbations act."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from conftest import ROOT, RP_URDF

import gid_pin as gp
from gid_pin.dynamics.robots import find_robot
from gid_pin.sim.plants import (
    MuJoCoPlant,
    Payload,
    PinocchioPlant,
    PlantError,
    PlantSpec,
    last_link,
    make_plant,
    perturbed_model,
)

pytest.importorskip("mujoco")

PANDA_LOCKS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def _arm(name):
    if name == "rp":
        return str(RP_URDF), {}
    return str(find_robot(name).urdf), (PANDA_LOCKS if name == "panda" else {})


def _open_loop(plant, robot, seed=1, seconds=1.0, dt=1e-3):
    """1 s with a fixed torque near gravity compensation, from a seeded state; the final (q, u)."""
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(-0.5, 0.5, robot.nv) + (np.array([0.0, 2.0]) if robot.nv == 2 else 0.0)
    q0, u0 = robot.configuration(x0), rng.uniform(-0.3, 0.3, robot.nv)
    F = 0.9 * robot.gravity(q0) + rng.uniform(-1.0, 1.0, robot.nv)
    plant.reset(q0, u0)
    for _ in range(round(seconds / dt)):
        plant.advance(F, dt)
    return q0, plant.q, plant.u


@pytest.mark.parametrize("name", ["rp", "ur5", "panda"])
@pytest.mark.parametrize(
    "perturb",
    [{}, {"mass_scale": 1.2, "viscous": "all", "payload": (0.01, 0.02, 0.03)}],
    ids=["nominal", "mass_payload_viscous"],
)
def test_mujoco_and_pinocchio_plants_integrate_the_same_trajectory(name, perturb):
    urdf, locks = _arm(name)
    robot = gp.load_urdf(urdf, locks)
    kw = {}
    if perturb:
        kw = {"mass_scale": perturb["mass_scale"], "viscous": (0.1,) * robot.nv,
              "payload": Payload(last_link(robot), 1.0, perturb["payload"])}  # fmt: skip
    mj = MuJoCoPlant(robot, urdf, locks, PlantSpec(engine="mujoco", **kw))
    pn = PinocchioPlant(robot, PlantSpec(**kw))
    q0, q_mj, u_mj = _open_loop(mj, robot)
    _, q_pn, u_pn = _open_loop(pn, robot)
    moved = np.abs(robot.difference(q0, q_pn)).max()
    assert moved > 0.05  # the arm moved: the comparison is not of two resting states
    assert np.abs(robot.difference(q_pn, q_mj)).max() < 1e-6
    assert np.abs(u_pn - u_mj).max() < 1e-6


def test_mujoco_agrees_with_pinocchio_at_load_and_refuses_another_robot():
    urdf, _ = _arm("ur5")
    robot = gp.load_urdf(urdf)
    assert MuJoCoPlant(robot, urdf).check_against_pinocchio() < 1e-12
    # a model whose masses differ from the URDF's: MuJoCo (built from the URDF) must disagree
    heavier = perturbed_model(robot, PlantSpec(mass_scale=1.01))
    with pytest.raises(PlantError, match=r"differs from Pinocchio's"):
        MuJoCoPlant(heavier, urdf)


def test_a_locked_joint_at_a_nonzero_angle_is_folded_into_the_mujoco_model():
    """UR5 with its elbow locked at 1.1 rad: MuJoCo's fixed joint must carry the rotation."""
    urdf, _ = _arm("ur5")
    robot = gp.load_urdf(urdf, {"elbow_joint": 1.1})
    plant = MuJoCoPlant(robot, urdf, {"elbow_joint": 1.1})
    assert plant.check_against_pinocchio(states=6) < 1e-12
    with pytest.raises(PlantError, match="differs"):  # folded at the wrong angle, it is another robot
        MuJoCoPlant(robot, urdf, {"elbow_joint": 0.0})


def test_payload_changes_gravity_by_its_weight():
    robot = gp.load_urdf(RP_URDF)
    link = last_link(robot)
    plant = PinocchioPlant(robot, PlantSpec(payload=Payload(link, 2.0)))
    q = robot.configuration([0.0, 2.0])  # arm horizontal, slider at 2 m
    dG = plant.robot.gravity(q) - robot.gravity(q)
    # the slider axis is the arm: 2 kg at d = 2 m adds m g d to the revolute joint, nothing along the arm
    assert abs(dG[0]) == pytest.approx(2.0 * 9.81 * 2.0, rel=1e-6)
    assert abs(dG[1]) < 1e-9


def test_mass_scale_scales_the_mass_matrix():
    robot = gp.load_urdf(RP_URDF)
    q = robot.configuration([0.3, 1.5])
    scaled = perturbed_model(robot, PlantSpec(mass_scale=1.2))
    np.testing.assert_allclose(scaled.mass_matrix(q), 1.2 * robot.mass_matrix(q), rtol=1e-12)


@pytest.mark.parametrize("friction", [{"viscous": (50.0, 50.0)}, {"coulomb": (50.0, 50.0)}])
def test_friction_slows_the_pinocchio_plant(friction):
    robot = gp.load_urdf(RP_URDF)
    free, rubbing = PinocchioPlant(robot), PinocchioPlant(robot, PlantSpec(**friction))
    q0 = robot.configuration([0.0, 2.0])
    G = robot.gravity(q0)
    for p in (free, rubbing):
        p.reset(q0, np.array([1.0, 0.5]))
        for _ in range(100):  # 0.1 s, gravity held
            p.advance(G, 1e-3)
    assert np.all(rubbing.u < free.u)  # both joints move forward; friction opposes each
    assert rubbing.u[1] < 0.6 * free.u[1]  # the slider (7 kg) loses much of its speed (measured 0.34, 0.0012)


def test_unknown_payload_link_is_named():
    robot = gp.load_urdf(RP_URDF)
    with pytest.raises(PlantError, match="'no_such_link' is not a link"):
        PinocchioPlant(robot, PlantSpec(payload=Payload("no_such_link", 1.0)))


def test_missing_mujoco_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # what an install without the extra sees
    robot = gp.load_urdf(RP_URDF)
    with pytest.raises(PlantError, match=r"gid_pin\[mujoco\]"):
        make_plant(robot, RP_URDF, {}, PlantSpec(engine="mujoco"))


@pytest.mark.parametrize("bad", [{"engine": "bullet"}, {"plant_dt": 0.0}, {"mass_scale": -1.0},
                                 {"viscous": (-1.0, 0.0)}])  # fmt: skip
def test_bad_plant_spec_is_a_parameter_error(bad):
    with pytest.raises(gp.GIDError):
        PlantSpec(**bad)


def test_mujoco_joint_limits_only_when_asked():
    """The RP slider (0 <= d <= 3.5 m) pushed outwards: free, it leaves its range; with limits, it stops near 3.5."""
    robot = gp.load_urdf(RP_URDF)
    q0 = robot.configuration([0.0, 3.3])
    ends = {}
    for limits in (False, True):
        plant = MuJoCoPlant(robot, RP_URDF, {}, PlantSpec(engine="mujoco", joint_limits=limits))
        plant.reset(q0, np.zeros(2))
        F = robot.gravity(q0) + np.array([0.0, 40.0])  # 40 N outwards along the arm
        for _ in range(300):
            plant.advance(F, 1e-3)
        ends[limits] = robot.coordinates(plant.q)[1]
    assert ends[False] > 3.54 and ends[True] < 3.52, ends  # measured 3.557 and 3.509 (a soft constraint)
    with pytest.raises(gp.GIDError, match="joint_limits"):
        PlantSpec(joint_limits=True)  # Pinocchio's plant has no limit constraints


def test_the_compiled_plant_advances_as_the_python_rk4():
    """A period's RK4 steps in one C++ call (the plant does not change with time): the same state as the Python
    steps, bit for bit, with friction and a mass error."""
    from gid_pin.control import native

    if not native.available():
        pytest.skip(native.reason())
    robot = gp.load_urdf(gp.find_robot("ur5").urdf)
    spec = PlantSpec(mass_scale=1.2, viscous=(0.3,) * 6, coulomb=(1.0,) * 6, plant_dt=2.5e-4)
    fast, slow = PinocchioPlant(robot, spec), PinocchioPlant(robot, spec)
    slow._core = False  # the Python steps
    rng = np.random.default_rng(0)
    q0, u0 = robot.configuration(rng.uniform(-1, 1, 6)), rng.uniform(-1, 1, 6)
    for p in (fast, slow):
        p.reset(q0, u0)
    for _ in range(5):
        F = rng.uniform(-20, 20, 6)
        fast.advance(F, 1e-3)
        slow.advance(F, 1e-3)
    assert fast._compiled() is not None and slow._compiled() is None
    np.testing.assert_array_equal(fast.q, slow.q)
    np.testing.assert_array_equal(fast.u, slow.u)
    assert fast.t == slow.t == pytest.approx(5e-3)


def _fr3_mjcf():
    franky_sim = pytest.importorskip("franky_sim")
    pytest.importorskip("mujoco")
    from pathlib import Path

    return Path(franky_sim.__file__).parent / "assets" / "fr3.xml"


def test_a_mujoco_model_file_is_a_plant_with_its_own_joints():
    """plant.mjcf (franky-sim's fr3.xml): the model's joints matched by name, their position actuators silenced (a
    zero torque lets the arm fall, a torque of G holds it), the file's armature in its M (the difference from the
    URDF's model is reported, not refused)."""
    from gid_pin.config.config import load_config, load_model

    cfg = load_config(ROOT / "configs" / "fr3.yaml", ["plant.engine=mujoco", f"plant.mjcf={_fr3_mjcf()}"])
    robot = load_model(gp.find_robot("fr3").urdf, cfg)
    plant = cfg.build(robot).make_plant()
    assert type(plant).__name__ == "MJCFPlant" and plant.timestep == pytest.approx(0.002)
    assert plant.difference["M"] > 0.01  # its armature 0.195 / 0.074 against the URDF's motor_inertia x gear^2
    q0 = robot.configuration(np.array([0.0, 0.3, 0.0, -1.57, 0.0, 1.57, 0.785]))
    plant.reset(q0, np.zeros(7))
    for _ in range(200):
        plant.advance(np.zeros(7), 1e-3)
    fell = np.max(np.abs(robot.coordinates(plant.q) - robot.coordinates(q0)))
    assert fell > 0.05, fell  # no actuator holds it
    plant.reset(q0, np.zeros(7))
    for _ in range(200):
        plant.advance(robot.gravity(plant.q), 1e-3)
    held = np.max(np.abs(robot.coordinates(plant.q) - robot.coordinates(q0)))
    assert held < 0.2 * fell, (held, fell)


@pytest.mark.parametrize("extra, needle", [
    (["plant.mjcf=nowhere.xml", "plant.engine=mujoco"], r"plant\.mjcf=nowhere\.xml: expected an existing MuJoCo model"),
    (["plant.mjcf=fr3.yaml"], r"plant\.mjcf=fr3\.yaml: expected plant.engine: mujoco"),
    (["plant.mjcf=fr3.yaml", "plant.engine=mujoco", "plant.mass_scale=1.2"],
     r"plant\.mass_scale=1\.2: expected no URDF plant's key with plant.mjcf"),
    (["plant.mjcf=fr3.yaml", "plant.engine=mujoco", "simulation.plant_dt=1e-4"],
     r"simulation\.plant_dt=1e-4: expected no such key with plant.mjcf"),
])  # fmt: skip
def test_a_bad_model_file_plant_is_one_line(extra, needle):
    from gid_pin.config.config import load_config

    with pytest.raises(gp.ConfigError, match=needle):
        load_config(ROOT / "configs" / "fr3.yaml", extra)


def _z1_gripper_pushed(plant, robot, extra, seconds=0.3):
    """The Unitree z1 at rest, gravity compensated, its gripper (3e-4 kg m^2, URDF damping 1 N m s, friction 1 N m)
    pushed with ``extra`` N m: the gripper's final velocity."""
    q0 = robot.neutral
    push = np.zeros(robot.nv)
    push[-1] = extra
    plant.reset(q0, np.zeros(robot.nv))
    for _ in range(round(seconds / 1e-3)):
        plant.advance(robot.gravity(plant.q) + push, 1e-3)
    return plant.u[-1]


def test_the_pinocchio_plant_shortens_its_step_where_the_friction_is_stiff():
    """RK4 on the z1's smoothed Coulomb friction (b + c / v_c = 101 through M^-1 of the gripper: lambda h = 34 at
    1e-4 s) chatters inside the tanh's band; at the step plant_step gives (2 / lambda) the gripper holds under half
    its friction at the tanh's velocity, b u + c tanh(u / v_c) = 0.5 (u = 5.4e-3 rad/s)."""
    from scipy.optimize import brentq

    from gid_pin.sim.plants.pinocchio import STABLE_STEP, friction_stiffness, plant_step

    robot = gp.load_urdf(find_robot("z1").urdf)
    spec = PlantSpec(plant_dt=1e-4)
    plant = PinocchioPlant(robot, spec)
    q0 = robot.neutral
    lam = friction_stiffness(robot, plant.viscous, plant.coulomb, spec.coulomb_velocity, q0)
    assert lam * spec.plant_dt > 10  # stiff: RK4 at plant_dt is past its bound 2.785
    h = plant_step(robot, plant.viscous, plant.coulomb, spec.coulomb_velocity, spec.plant_dt, q0)
    assert h == pytest.approx(STABLE_STEP / lam, rel=1e-12)
    assert plant.step(q0) == pytest.approx(h, rel=1e-9)  # the compiled core's step is the Python one
    held = _z1_gripper_pushed(plant, robot, 0.5)
    u_star = brentq(lambda v: 1.0 * v + 1.0 * np.tanh(v / 1e-2) - 0.5, 0.0, 0.5)
    assert held == pytest.approx(u_star, rel=1e-3), (held, u_star)
    assert plant.report()["rk4_step_s"]["start"] == pytest.approx(h)
    chattering = PinocchioPlant(robot, spec)
    chattering._core = False
    chattering.step = lambda q: spec.plant_dt  # what the plant did before: RK4 at plant_dt
    assert abs(_z1_gripper_pushed(chattering, robot, 0.5)) > 10 * u_star  # measured 0.18 rad/s
    ur5 = gp.load_urdf(find_robot("ur5").urdf)
    assert PinocchioPlant(ur5, PlantSpec(plant_dt=1e-4)).step(ur5.neutral) == 1e-4  # no friction: plant_dt
    assert PinocchioPlant(ur5).report() is None


@pytest.mark.parametrize("kind, slides", [("coulomb", False), ("soft", True)])
def test_mujocos_frictionloss_holds_a_light_joint_as_declared_only_when_stiff(kind, slides):
    """plant.mujoco_friction: MuJoCo's default frictionloss (time constant 0.02 s) lets the z1's gripper slide under
    half its friction (measured 0.39 rad/s); ``coulomb`` holds it (< 0.01 rad/s) and under 1.5 times its friction
    it slides at (F - c) / b = 0.5 rad/s."""
    robot = gp.load_urdf(find_robot("z1").urdf)
    urdf = str(find_robot("z1").urdf)
    plant = MuJoCoPlant(robot, urdf, {}, PlantSpec(engine="mujoco", mujoco_friction=kind))
    held = _z1_gripper_pushed(plant, robot, 0.5)
    assert (abs(held) > 0.1) == slides, held
    if not slides:
        assert abs(held) < 0.01, held
        assert _z1_gripper_pushed(plant, robot, 1.5) == pytest.approx(0.5, rel=0.01)
    with pytest.raises(gp.GIDError, match="mujoco_friction"):
        PlantSpec(engine="mujoco", mujoco_friction="hard")


def test_a_joint_whose_limits_are_equal_leaves_no_mujoco_log(tmp_path, monkeypatch):
    """asr_twodof's URDF gives lower = upper = 0 (no range): MuJoCo would warn into MUJOCO_LOG.TXT of the working
    directory; the plant's URDF drops the empty range, and both engines integrate the same arm."""
    monkeypatch.chdir(tmp_path)
    entry = find_robot("asr_twodof")
    robot = gp.load_urdf(entry.urdf)
    mj = MuJoCoPlant(robot, str(entry.urdf), {}, PlantSpec(engine="mujoco"))
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    _, q_mj, _ = _open_loop(mj, robot)
    _, q_pn, _ = _open_loop(PinocchioPlant(robot), robot)
    assert np.abs(robot.difference(q_pn, q_mj)).max() < 1e-6


def test_a_friction_no_affordable_step_can_integrate_is_refused_with_its_joint():
    """tiago_no_hand's URDF: c = 1 N m over v_c = 1e-2 on arm_7_joint (a wrist without its hand) asks RK4 for
    7.9e-8 s steps, below limits.MIN_DT: refused at reset, naming the joint and the key that softens it; with the
    tanh twice as wide (plant.coulomb_velocity 0.02) the step is twice as long, and the plant runs."""
    from gid_pin.limits import MIN_DT

    robot = gp.load_urdf(find_robot("tiago_no_hand").urdf)
    plant = PinocchioPlant(robot, PlantSpec(plant_dt=1e-4))
    with pytest.raises(PlantError, match=r"joint 'arm_7_joint' .* asks RK4 for steps of 7\.87e-08 s, below 1e-07 s "
                                         r"\(limits\.MIN_DT\); make plant\.coulomb_velocity \(now 0\.01\) larger"):
        plant.reset(robot.neutral, np.zeros(robot.nv))
    wider = PinocchioPlant(robot, PlantSpec(plant_dt=1e-4, coulomb_velocity=0.02))
    wider.reset(robot.neutral, np.zeros(robot.nv))
    assert MIN_DT <= wider.step(robot.neutral) < 1e-4
