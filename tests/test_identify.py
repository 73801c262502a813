"""Identification (gid_pin/studies/identify.py, gid-sim identify): the fit recovers known armature and friction of a
Pinocchio plant to the difference's O(dt^2), and franky-sim's MuJoCo FR3 (and one with other numbers) within the
targets; the identified model predicts a held-out run's torque; a config with robot.identified gets that model;
data that cannot identify is one line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.studies import identify as idf

#: fr3.xml's joints (franky_sim/assets/fr3.xml)
FR3 = {"armature": [0.195] * 4 + [0.074] * 3, "viscous": [0.21] * 7, "coulomb": [1.137] * 4 + [0.763, 0.44, 0.248]}


def _excitation_run(config, urdf, overrides, seed=0, duration=10.0):
    cfg = load_config(config, ["simulation.mode=sampled", f"simulation.duration={duration}",
                               "simulation.log_interval=0.001", *overrides])  # fmt: skip
    cfg.data["reference"] = {"type": "excitation", "seed": seed}
    cfg.validate_structure()
    robot = load_model(urdf, cfg)
    res = cfg.build(robot).simulate()
    assert res.status == "ok", res.message
    return res, robot


def _errors(ident, truth):
    return {k: np.array([getattr(f, k) / truth[k][j] - 1 for j, f in enumerate(ident.joints.values())])
            for k in truth}  # fmt: skip


@pytest.fixture(scope="module")
def ur5_plant_run():
    truth = {"armature": [0.1, 0.2, 0.05, 0.02, 0.03, 0.01], "viscous": [0.5, 0.8, 0.3, 0.1, 0.2, 0.05],
             "coulomb": [1.0, 2.0, 0.5, 0.3, 0.2, 0.1]}  # fmt: skip
    res, robot = _excitation_run(ROOT / "configs" / "ur5.yaml", gp.find_robot("ur5").urdf,
                                 [f"plant.armature={truth['armature']}", f"plant.viscous_friction={truth['viscous']}",
                                  f"plant.coulomb_friction={truth['coulomb']}"])  # fmt: skip
    return res, robot, truth


@pytest.mark.parametrize("inertial", [False, True])
def test_the_fit_recovers_a_pinocchio_plants_armature_and_friction(ur5_plant_run, inertial):
    """The plant is the URDF with known armature, viscous and Coulomb friction (tanh, v_c 0.01: sign-like above
    0.2 rad/s): recovered to the held torque's O(dt^2) (measured: 4e-5, 6e-6, 1.3e-6 relative at most, each joint
    fitted alone; with the inertial fit 2e-5, 8e-6, 1.2e-6)."""
    res, robot, truth = ur5_plant_run
    err = _errors(idf.fit(res, robot, inertial=inertial, min_speed=0.2), truth)
    assert np.max(np.abs(err["armature"])) < 2e-4, err
    assert np.max(np.abs(err["viscous"])) < 1e-4, err
    assert np.max(np.abs(err["coulomb"])) < 1e-4, err


#: the plant of the inertial fits' tests: the URDF's bodies x1.2, known armature and friction
HEAVY = {"armature": [0.1, 0.2, 0.05, 0.02, 0.03, 0.01], "viscous": [0.5, 0.8, 0.3, 0.1, 0.2, 0.05],
         "coulomb": [1.0, 2.0, 0.5, 0.3, 0.2, 0.1]}  # fmt: skip
HEAVY_PLANT = [f"plant.{k}={HEAVY[v]}" for k, v in (("armature", "armature"), ("viscous_friction", "viscous"),
                                                     ("coulomb_friction", "coulomb"))] + ["plant.mass_scale=1.2"]
#: the observer of the configs before 2026-12-24 (10 ms of lag): what the model misses shows in the tail
SLOW_OBSERVER = ["controller.observer_gain=150", "controller.observer_filter=300"]


@pytest.fixture(scope="module")
def ur5_heavy_run():
    """10 s of excitation on that plant."""
    return _excitation_run(ROOT / "configs" / "ur5.yaml", gp.find_robot("ur5").urdf, HEAVY_PLANT)


def test_the_base_fit_recovers_a_pinocchio_plants_base_parameters(ur5_heavy_run):
    """A plant whose bodies are not the URDF's (masses and inertias x1.2) and with known armature and friction, 10 s of
    excitation: the base fit (inertial="base") recovers the plant's base parameters, each scaled by its column's norm
    at random states, within 1e-5 of the largest (measured 1.9e-7), and predicts the plant's torque at random states
    within 1e-5 (2.8e-7); the fit near the URDF's bodies does not (9.3e-5, 1.8e-4: its prior holds the bodies back).
    The physically consistent fit (inertial="consistent") recovers them as well as the base fit (measured 3.8e-7,
    6.2e-7), and all its bodies are bodies, where three of the base fit's are not."""
    from gid_pin.dynamics import base_parameters as bp
    from gid_pin.dynamics.consistency import pseudo_inertia

    truth = HEAVY
    res, robot = ur5_heavy_run
    b = bp.base_parameters(robot)
    n = robot.nv
    theta0 = bp.urdf_parameters(robot)
    plant = np.concatenate([1.2 * theta0[: 10 * n], truth["armature"], truth["viscous"], truth["coulomb"]])
    W = np.vstack([bp.regressor(robot, bp.rigid_body_model(robot), bp.rigid_body_model(robot).createData(),
                                x, v, a) for x, v, a in np.random.default_rng(5).uniform(-3, 3, (30, 3, n))])[:, b.base]
    scale = np.linalg.norm(W, axis=0)
    errors = {}
    for mode in ("base", "prior", "consistent"):
        ident = idf.fit(res, robot, inertial=mode, min_speed=0.2)
        theta = np.concatenate([theta0[: 10 * n] + ident.inertial.ravel(),
                                *[[getattr(f, k) for f in ident.joints.values()] for k in truth]])  # fmt: skip
        d = b.reduce(theta) - b.reduce(plant)
        errors[mode] = (np.max(np.abs(d) * scale) / np.max(np.abs(b.reduce(plant)) * scale),
                        np.linalg.norm(W @ d) / np.linalg.norm(W @ b.reduce(plant)))  # fmt: skip
        if mode == "base":
            assert ident.base["rank"] == b.rank and len(ident.base["base"]) == b.rank
        # each fitted body's consistency margin, from its pseudo-inertia (measured, not asserted: three of the base
        # fit's bodies are none)
        bodies = theta0[: 10 * n].reshape(n, 10) + ident.inertial
        for j, body in zip(robot.joint_names, bodies, strict=True):
            eig = np.linalg.eigvalsh(pseudo_inertia(body))
            assert ident.consistency[j] == pytest.approx(eig[0] / abs(eig[-1]), rel=1e-9)
        if mode == "consistent":
            assert all(v >= -1e-12 for v in ident.consistency.values()), ident.consistency
            assert set(ident.body_parameters) == set(robot.joint_names)
        elif mode == "base":
            assert min(ident.consistency.values()) < -1e-3, ident.consistency  # what "consistent" adds
    assert errors["base"][0] < 1e-5 and errors["base"][1] < 1e-5, errors
    assert errors["consistent"][0] < 1e-5 and errors["consistent"][1] < 1e-5, errors
    assert errors["prior"][1] > 10 * errors["base"][1], errors


def _fr3_xml():
    franky_sim = pytest.importorskip("franky_sim")
    return Path(franky_sim.__file__).parent / "assets" / "fr3.xml"


def _mjcf_runs(xml, duration=8.0, held_out=True):
    over = ["plant.engine=mujoco", f"plant.mjcf={xml}"]
    fr3 = gp.find_robot("fr3").urdf
    res, robot = _excitation_run(ROOT / "configs" / "fr3.yaml", fr3, over, 0, duration)
    held = _excitation_run(ROOT / "configs" / "fr3.yaml", fr3, over, 1, duration / 2)[0] if held_out else None
    return res, held, robot


@pytest.fixture(scope="module")
def fr3_runs():
    """8 s of excitation on fr3.xml, and 4 s of another for the validation."""
    return _mjcf_runs(_fr3_xml())


def _within_targets(ident, truth):
    err = _errors(ident, truth)
    assert np.max(np.abs(err["armature"])) < 0.10, err
    assert np.max(np.abs(err["viscous"])) < 0.25, err
    assert np.max(np.abs(err["coulomb"])) < 0.10, err


def test_franky_sims_mujoco_fr3_is_identified_within_the_targets(fr3_runs):
    """fr3.xml as the plant (plant.mjcf, no network), 8 s of excitation: every joint's armature within 10 %, damping
    within 25 %, frictionloss within 10 % of the file's, and a held-out run's torque predicted within 5 % of its RMS
    (measured on 30 s: 1.4 %, 4.5 %, 0.1 % at most, the prediction 0.05 %)."""
    res, held, robot = fr3_runs
    ident = idf.fit(res, robot)
    _within_targets(ident, FR3)
    v = idf.validate(ident, held, robot)
    assert v["relative_rms_error"] < 0.05 and v["relative_rms_error_urdf_bodies"] < 0.05, v


def test_a_mujoco_plant_with_other_numbers_is_identified_too(tmp_path):
    """The same file with the armature x1.5, the damping x2 and the frictionloss x0.6: recovered within the targets
    (the fit is not tuned to fr3.xml's numbers)."""
    src = _fr3_xml()
    text = src.read_text()

    def scaled(attr, factor):
        return lambda m: f'{attr}="{float(m.group(1)) * factor:.6g}"'

    for attr, factor in (("armature", 1.5), ("damping", 2.0), ("frictionloss", 0.6)):
        text = re.sub(rf'{attr}="([0-9.]+)"', scaled(attr, factor), text)
    xml = src.parent / "test_fr3_other.xml"  # beside the original: its meshes resolve the same way
    try:
        xml.write_text(text)
    except OSError:
        pytest.skip("franky_sim's assets are not writable here")
    try:
        res, _, robot = _mjcf_runs(xml, 6.0, held_out=False)
    finally:
        xml.unlink()
    truth = {"armature": [1.5 * a for a in FR3["armature"]], "viscous": [2.0 * b for b in FR3["viscous"]],
             "coulomb": [0.6 * c for c in FR3["coulomb"]]}  # fmt: skip
    _within_targets(idf.fit(res, robot), truth)


def test_a_config_with_robot_identified_predicts_the_plants_torque_better_than_the_urdfs(fr3_runs, tmp_path):
    """identified.yaml into the controller's model (robot.identified): on a held-out run, the model's inverse
    dynamics (armature, friction; the URDF's bodies) is closer to the torque the plant took than the URDF's (its
    motor_inertia x gear_ratio^2, damping 0.003, friction 0.2): RMS 0.24 against 0.90 N m."""
    res, held, robot = fr3_runs
    ident = idf.fit(res, robot)
    idf.write_yaml(ident, tmp_path / "identified.yaml", {"test": True})
    cfg = load_config(ROOT / "configs" / "fr3.yaml", [f"robot.identified={tmp_path / 'identified.yaml'}"])
    model = load_model(gp.find_robot("fr3").urdf, cfg)
    run = cfg.build(model)
    ctl_model = run.controller.robot
    np.testing.assert_allclose(ctl_model.model.armature, [ident.joints[j].armature for j in model.joint_names])
    summary = run.model_summary()  # summary.json's model: the file, and what it gave each joint
    assert summary["identified"] == str(tmp_path / "identified.yaml")
    assert summary["joints"]["fr3_joint7"]["coulomb"] == pytest.approx(ident.joints["fr3_joint7"].coulomb)
    assert run.plant_base is model  # the simulated plant stays the URDF's
    x, u, a, F = idf.samples(held, model)

    def error(m):
        pred = np.array([m.mass_matrix(m.configuration(x[k])) @ a[k] + m.coriolis(m.configuration(x[k]), u[k])
                         + m.gravity(m.configuration(x[k])) + np.asarray(m.model.damping) * u[k]
                         + np.asarray(m.model.friction) * np.sign(u[k]) for k in range(0, len(u), 20)])  # fmt: skip
        return float(np.sqrt(np.mean((F[::20] - pred) ** 2)))

    assert error(ctl_model) < 0.5 * error(model), (error(ctl_model), error(model))  # measured 0.24 against 0.90 N m


def test_robot_identified_gives_a_controller_the_consistent_fits_bodies(ur5_heavy_run, tmp_path):
    """identified.yaml of the consistent fit holds the bodies; a config naming it gives the controller's model those
    inertias (the plant stays the URDF's), and on the heavy plant (bodies x1.2) its GID ends 10 x closer than with
    the URDF's bodies and the identified joints, with the observer of 10 ms (K_O 150, filter 300; measured, 10 s:
    max |e_q| over the last 2 s 8.2e-6 against 2.0e-4 rad; 30 s, gid-sim: |e_q(T)| 8.5e-7 against 2.3e-4).  The
    config's 5 ms observer (400, 400) catches more of the bodies' error itself: 9.2e-6 against 8.7e-5 (9.5 x)."""
    res, robot = ur5_heavy_run
    ident = idf.fit(res, robot, inertial="consistent", min_speed=0.2)
    idf.write_yaml(ident, tmp_path / "identified.yaml", {"test": True})
    import yaml

    data = yaml.safe_load((tmp_path / "identified.yaml").read_text())
    joints_only = {k: v for k, v in data.items() if k != "bodies"}
    (tmp_path / "joints.yaml").write_text(yaml.safe_dump(joints_only))
    tails = {}
    for name in ("identified.yaml", "joints.yaml"):
        cfg = load_config(ROOT / "configs" / "ur5.yaml", [f"robot.identified={tmp_path / name}", *HEAVY_PLANT,
                                                          *SLOW_OBSERVER])  # fmt: skip
        model = load_model(gp.find_robot("ur5").urdf, cfg)
        run = cfg.build(model)
        ctl = run.controller.robot.model
        for k, j in enumerate(model.joint_names, start=1):
            want = np.array([data["bodies"][j][p] for p in bp_names()]) if name == "identified.yaml" else \
                model.model.inertias[k].toDynamicParameters()
            np.testing.assert_allclose(ctl.inertias[k].toDynamicParameters(), want, rtol=1e-12, atol=1e-15)
        assert run.plant_base is model
        out = run.simulate()
        assert out.status == "ok", out.message
        tails[name] = float(np.max(np.linalg.norm(out.e_q[out.t >= out.t[-1] - 2.0], axis=1)))
    assert tails["identified.yaml"] < 0.1 * tails["joints.yaml"], tails


def bp_names():
    from gid_pin.dynamics.base_parameters import BODY_PARAMETERS

    return BODY_PARAMETERS


def test_an_identified_yaml_whose_body_is_no_body_is_one_line(tmp_path):
    import yaml

    robot = gp.load_urdf(gp.find_robot("ur5").urdf)
    body = dict(zip(bp_names(), robot.model.inertias[1].toDynamicParameters().tolist(), strict=True))
    data = {"joints": {j: {"armature": 0.1, "viscous": 0.0, "coulomb": 0.0} for j in robot.joint_names},
            "bodies": {j: dict(body) for j in robot.joint_names}}  # fmt: skip
    data["bodies"]["elbow_joint"]["m"] = -1.0
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(data))
    cfg = load_config(ROOT / "configs" / "ur5.yaml", [f"robot.identified={tmp_path / 'bad.yaml'}"])
    with pytest.raises(gp.GIDError, match=r"robot.identified.*bodies.elbow_joint: no mass distribution"):
        cfg.build(load_model(gp.find_robot("ur5").urdf, cfg))
    data["bodies"]["elbow_joint"]["m"] = "heavy"
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(gp.GIDError, match=r"bodies.elbow_joint.m: expected a finite number, got 'heavy'"):
        cfg.build(load_model(gp.find_robot("ur5").urdf, cfg))


def test_data_that_cannot_identify_is_one_line(ur5_plant_run):
    res, robot, _ = ur5_plant_run
    still = gp.SimulationResult(**{**res.__dict__, "u": res.u.copy()})
    still.u[:, 2] = 0.0
    with pytest.raises(idf.IdentificationError, match=r"joint 'elbow_joint' moved .* \(it never moves\)"):
        idf.fit(still, robot)
    bad = gp.SimulationResult(**{**res.__dict__, "F": res.F.copy()})
    bad.F[50, 1] = np.nan
    with pytest.raises(idf.IdentificationError, match=r"the run's F is not finite"):
        idf.fit(bad, robot)
    sparse = gp.SimulationResult(**{**res.__dict__, "t": res.t[::10], "q": res.q[::10], "u": res.u[::10],
                                    "F": res.F[::10]})  # fmt: skip
    with pytest.raises(idf.IdentificationError, match=r"the run has \d+ rows for its \d+ ticks: log every tick"):
        idf.fit(sparse, robot)  # every 10th tick: evenly spaced, but not a row a tick
    sparse.t = np.concatenate([sparse.t[:-1], [sparse.t[-1] + 0.0123]])
    with pytest.raises(idf.IdentificationError, match=r"not evenly spaced \(rows \d+ and \d+, at t = "):
        idf.fit(sparse, robot)


def test_gid_sim_identify_writes_its_files_and_identifies_a_task_configs_arm(tmp_path, capsys):
    from gid_pin.cli import main

    rc = main(["identify", "--robot", "ur5", "--config", "ur5", "--duration", "4", "--out", str(tmp_path / "id"),
               "--set", "plant.armature=0.05"])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 0, out
    assert {p.name for p in (tmp_path / "id").iterdir()} >= {"identified.yaml", "identify.json", "identify.png"}
    import yaml

    data = yaml.safe_load((tmp_path / "id" / "identified.yaml").read_text())
    assert set(data["joints"]) == set(gp.load_urdf(gp.find_robot("ur5").urdf).joint_names)
    assert all(set(v) == {"armature", "viscous", "coulomb"} for v in data["joints"].values())
    assert data["validation"]["relative_rms_error"] < 0.05
    assert json.loads((tmp_path / "id" / "identify.json").read_text())["seed"] == 0
    assert "held-out excitation" in out and "robot: {identified:" in out
    rc = main(["identify", "--robot", "ur5", "--config", "ur5", "--duration", "4", "--out", str(tmp_path / "b"),
               "--base-parameters"])  # fmt: skip
    out = capsys.readouterr().out
    base = yaml.safe_load((tmp_path / "b" / "identified.yaml").read_text())["base_parameters"]
    assert rc == 0 and base["rank"] == 52 and "base parameters: 52 of 78" in out and "fitted bodies:" in out, out
    assert base["base"][0]["parameter"].startswith("armature(shoulder_pan_joint)")
    rc = main(["identify", "--robot", "ur5", "--config", "ur5", "--duration", "4", "--out", str(tmp_path / "c"),
               "--consistent"])  # fmt: skip
    out = capsys.readouterr().out
    data = yaml.safe_load((tmp_path / "c" / "identified.yaml").read_text())
    assert rc == 0 and set(data["bodies"]) == set(data["joints"]) and data["bodies_consistency"]["consistent"], out
    assert "physically consistent by construction" in out and "with the URDF's bodies" not in out, out
    rc = main(["identify", "--robot", "ur5", "--config", "ur5", "--duration", "4", "--out", str(tmp_path / "o"),
               "--optimise", "--no-inertial"])  # fmt: skip
    out = capsys.readouterr().out
    exc = json.loads((tmp_path / "o" / "identify.json").read_text())["excitation"]
    assert rc == 0 and exc["optimised"] and exc["condition"] < exc["condition_before"], (exc, out)
    assert f"optimised from {exc['condition_before']:.3g}" in out, out
    with pytest.raises(SystemExit) as exc:  # argparse's own usage error
        main(["identify", "--robot", "ur5", "--config", "ur5", "--no-inertial", "--base-parameters"])
    assert exc.value.code == 2 and "not allowed with" in capsys.readouterr().err
    rc = main(["identify", "--robot", "panda", "--config", "panda_task", "--duration", "3", "--out",
               str(tmp_path / "t")])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 0 and "excitation: tracked by computed_torque (a task config: its controller gid" in out, out
    rc = main(["identify", "--robot", "ur5", "--config", "ur5", "--seed", "3", "--validation-seed", "3"])
    assert rc == 2 and "another seed" in capsys.readouterr().err
