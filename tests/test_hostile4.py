"""Hostile input, round 4 (the issue's causes 2-9, each with a test that failed on main at 4477d63): a MuJoCo
file's own timestep, identified.yaml read without the config loader's guards, --set values nested 5000 deep, a
URDF's reflected inertia that overflows, identify on a one-joint arm, identify's unbounded options, a CSV whose
spline overflows. The CLI cases use tests/test_hostile.py's harness: one line, exit 2, no traceback, nothing
written."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest
import test_hostile
from conftest import ROOT
from test_hostile import attack, rp_args

from gid_pin.dynamics.identified import read_identified
from gid_pin.errors import GIDError

arena = test_hostile.arena
RP_SAMPLED = ROOT / "configs" / "rp_sampled.yaml"


# ------------------------------------------------------------------ 2. a MuJoCo file's own timestep
@pytest.mark.parametrize("step, match", [("1e-300", "expected a step >= 1e-07 s"), ("0", "got 0.0"),
                                         ("nan", "MuJoCo: XML contains a 'NaN'"),
                                         ("1e-7", "past limits.MAX_STEPS")])  # fmt: skip
def test_a_mujoco_files_own_timestep_is_bounded(arena, capsys, step, match):
    pytest.importorskip("mujoco")
    franky_sim = pytest.importorskip("franky_sim")
    assets = Path(franky_sim.__file__).parent / "assets"
    xml = arena / "fr3.xml"
    xml.write_text((assets / "fr3.xml").read_text().replace('<option integrator="implicitfast"/>',
                                                            f'<option integrator="implicitfast" timestep="{step}"/>'))
    (arena / "meshes").symlink_to(assets / "meshes", target_is_directory=True)
    t0 = time.monotonic()
    err = attack(arena, capsys, ["--robot", "fr3", "--config", "fr3", "--out", arena / "new", "--set",
                                 "plant.engine=mujoco", "--set", f"plant.mjcf={xml}"])  # fmt: skip
    assert match in err and time.monotonic() - t0 < 30


# ------------------------------------------------------------------ 3. identified.yaml with the loader's guards
LAUGHS = "".join(f"{a}: &{a} [{', '.join([('*' + p) if p else '1'] * 9)}]\n" for a, p in
                 zip("abcdefghi", ["", *"abcdefgh"], strict=True))  # fmt: skip
IDENTIFIED = {
    "billion laughs": (LAUGHS + "joints: {theta: {armature: *i, viscous: 0, coulomb: 0}}\n",
                       "at most 20000 YAML nodes"),
    "brackets": ("[" * 100000, "YAML nested less deeply"),
    "nested": ("joints: " + "{a: " * 5000 + "1" + "}" * 5000, "YAML nested less deeply"),
    "400 digits": ("joints: {theta: {armature: " + "9" * 400 + ", viscous: 0, coulomb: 0}, "
                   "d: {armature: 0, viscous: 0, coulomb: 0}}", "expected a finite number, got an integer of about"),
    "duplicate": ("joints:\n  theta: {armature: 0, viscous: 0, coulomb: 0}\n"
                  "  theta: {armature: 1, viscous: 0, coulomb: 0}\n",
                  r"theta: expected .* each key once \(line 3 repeats"),
    "13 MB": ("joints:\n" + "".join(f"  j{i}: {{armature: 0, viscous: 0, coulomb: 0}}\n" for i in range(300000)),
              "of at most 1000000 bytes"),
}  # fmt: skip


@pytest.mark.parametrize("name", IDENTIFIED)
def test_identified_yaml_is_read_with_the_loaders_guards(tmp_path, name):
    text, match = IDENTIFIED[name]
    path = tmp_path / "identified.yaml"
    path.write_text(text)
    t0 = time.monotonic()
    with pytest.raises(GIDError, match=match) as info:
        read_identified(path, ["theta", "d"])
    assert time.monotonic() - t0 < 10 and len(str(info.value)) < 300 and "\n" not in str(info.value)


def test_identified_yaml_that_is_a_fifo_or_no_path_is_one_line(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(GIDError, match="a regular file"):
        read_identified(fifo, ["theta"])
    with pytest.raises(GIDError, match="robot.identified: expected the path of an identified.yaml, got None"):
        read_identified(None, ["theta"])


# ------------------------------------------------------------------ 4. --set values nested deep
def test_a_set_value_nested_5000_deep_is_one_line(arena, capsys):
    err = attack(arena, capsys, rp_args(arena, None, None, "--set", "controller.Q=" + "[" * 5000 + "]" * 5000))
    assert "YAML nested less deeply" in err


# ------------------------------------------------------------------ 5. a reflected inertia that overflows
def test_a_urdf_reflected_inertia_that_overflows_is_one_line_naming_the_joint(arena, capsys):
    text = (ROOT / "urdf" / "rp.urdf").read_text().replace(
        '<axis xyz="0 -1 0"/>', '<axis xyz="0 -1 0"/>\n    <dynamics damping="0" friction="0" motor_inertia="1e200" '
        'gear_ratio="1e200"/>', 1)
    urdf = arena / "bad.urdf"
    urdf.write_text(text)
    err = attack(arena, capsys, rp_args(arena, urdf))
    assert "joint 'theta': <dynamics motor_inertia gear_ratio>: expected numbers" in err


# ------------------------------------------------------------------ 6. identify on a one-joint arm
def test_identify_runs_on_a_one_joint_arm(tmp_path, capsys):
    from gid_pin.cli import main

    rc = main(["identify", "--robot", "rp", "--config", str(RP_SAMPLED), "--out", str(tmp_path / "id"),
               "--duration", "3", "--set", "robot.locked_joints={d: 1.0}", "--set", "initial.q=[0.1]",
               "--set", "initial.u=[0.0]", "--base-parameters"])  # fmt: skip
    out = capsys.readouterr()
    assert rc == 0, out.err
    assert "theta" in (tmp_path / "id" / "identified.yaml").read_text()


# ------------------------------------------------------------------ 8. identify's options bounded
@pytest.mark.parametrize("option, match", [
    (["--harmonics", "1000000"], "--harmonics: expected 1 to 100, got 1000000"),
    (["--harmonics", "99999999999999999999"], "--harmonics: expected 1 to 100, got a larger number"),
    (["--base-frequency", "1e-320"], "--base-frequency: expected 0.001 to 10 Hz"),
    (["--duration", "1e6"], "--duration: expected at most 3600 s"),
])  # fmt: skip
def test_identifys_options_are_bounded(arena, capsys, option, match):
    err = attack(arena, capsys, ["identify", "--robot", "rp", "--config", RP_SAMPLED, "--out", arena / "prev",
                                 *option])  # fmt: skip
    assert match in err


# ------------------------------------------------------------------ 9. a CSV whose spline overflows
def test_a_csv_whose_rows_are_closer_than_min_dt_is_refused_naming_the_row(tmp_path):
    from gid_pin.reference.spline import read_csv_reference

    path = tmp_path / "a.csv"
    t = [k * 1e-300 for k in range(31)]
    path.write_text("t,theta,d\n" + "\n".join(f"{x!r},0.1,{2.8 + 1e297 * x!r}" for x in t))
    with pytest.raises(GIDError, match=r"row 3: expected a time at least 1e-07 s \(limits.MIN_DT\)"):
        read_csv_reference(path, ["theta", "d"], np.array([-7.0, 0.0]), np.array([7.0, 5.0]), np.array([10.0, 10.0]))


# ------------------------------------------------------------------ 10. MuJoCo's warnings and its reset state
def test_a_mujoco_plant_refuses_a_torque_that_is_not_finite_and_a_state_mujoco_reset(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    monkeypatch.chdir(tmp_path)
    import gid_pin as gp
    from gid_pin.sim.plants import MuJoCoPlant, PlantDiverged, PlantError, PlantSpec

    robot = gp.load_urdf(ROOT / "urdf" / "rp.urdf")
    plant = MuJoCoPlant(robot, ROOT / "urdf" / "rp.urdf", None, PlantSpec(engine="mujoco"))
    plant.reset(robot.neutral, np.zeros(2))
    with pytest.raises(PlantDiverged, match="the torque applied is not finite"):
        plant.advance(np.array([np.nan, 0.0]), 1e-3)
    with pytest.raises(PlantError, match="F: expected 2 torques"):
        plant.advance(np.ones(3), 1e-3)
    with pytest.warns(UserWarning, match="MuJoCo: "):  # MuJoCo's own warning, through Python's (no log file)
        with pytest.raises(PlantDiverged, match="MuJoCo reset the state after a bad acceleration"):
            plant.advance(np.array([1e300, 1e300]), 1e-3)  # it would have returned the reference pose
    assert list(tmp_path.iterdir()) == []  # no MUJOCO_LOG.TXT in the working directory


# ------------------------------------------------------------------ 7. identify's directory of another config
def test_identify_does_not_replace_another_configs_identification_without_force(tmp_path, capsys):
    from gid_pin.cli import main

    out = tmp_path / "id"
    base = ["identify", "--robot", "rp", "--out", str(out), "--duration", "3"]
    assert main([*base, "--config", str(RP_SAMPLED)]) == 0
    before = (out / "identified.yaml").read_bytes()
    other = tmp_path / "other.yaml"
    other.write_text(RP_SAMPLED.read_text())
    capsys.readouterr()
    assert main([*base, "--config", str(other)]) == 2
    err = capsys.readouterr().err
    assert "holds a run of another config (rp_sampled.yaml); pass --force" in err and err.count("\n") == 1
    assert (out / "identified.yaml").read_bytes() == before  # the earlier identification whole


# ------------------------------------------------------------------ 11, 12. --out a symbolic link, --out out/../x
def test_out_a_link_to_a_directory_is_written_through_and_the_link_kept(tmp_path, monkeypatch, capsys):
    from gid_pin.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real", target_is_directory=True)
    args = ["--robot", "rp", "--config", "rp", "--set", "simulation.duration=0.2", "--no-plots"]
    for _ in range(2):  # a new run, then a run over it
        assert main([*args, "--out", "link"]) == 0
    assert (tmp_path / "link").is_symlink() and (tmp_path / "real" / "summary.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]  # no staging left beside them
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    capsys.readouterr()
    assert main([*args, "--out", "dangling"]) == 2 and "a symbolic link to nothing" in capsys.readouterr().err


def test_out_through_a_missing_directory_is_refused_before_the_run(arena, capsys):
    err = attack(arena, capsys, rp_args(arena)[:-2] + ["--out", "missing/../x"])
    assert "missing is not a directory (a path through '..' needs it)" in err


# ------------------------------------------------------------------ 13. the library's functions take numbers only
def _library_cases(tmp_path):
    import gid_pin as gp
    from gid_pin.dynamics.armature import armature_of
    from gid_pin.dynamics.identified import with_identified
    from gid_pin.reference.excitation import FourierExcitation, excitation
    from gid_pin.reference.spline import SplineReference, read_csv_reference

    rp = gp.load_urdf(ROOT / "urdf" / "rp.urdf")
    ok = {"armature": 0.0, "viscous": 0.0, "coulomb": 0.0}
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    return {
        "with_identified nan": lambda: with_identified(rp, {"theta": {**ok, "armature": np.nan}, "d": ok}, "x.yaml"),
        "with_identified -100": lambda: with_identified(rp, {"theta": {**ok, "armature": -100.0}, "d": ok}, "x.yaml"),
        "spline 3-D": lambda: SplineReference([0.0, 1.0], np.zeros((2, 2, 2))),
        "spline r(nan)": lambda: SplineReference([0.0, 1.0], np.zeros((2, 2)))(float("nan")),
        "fourier nan": lambda: FourierExcitation([0, 0], [[np.nan], [0]], [[0], [0]], 0.1, 10),
        "excitation nan": lambda: excitation(np.zeros(2), -np.ones(2), np.ones(2), np.ones(2), float("nan")),
        "excitation -1": lambda: excitation(np.zeros(2), -np.ones(2), np.ones(2), np.ones(2), 10.0, harmonics=-1),
        "armature_of x": lambda: armature_of({"theta": "x", "d": 0.0}, ["theta", "d"]),
        "csv fifo": lambda: read_csv_reference(fifo, ["theta", "d"]),
        "csv None": lambda: read_csv_reference(None, ["theta", "d"]),
    }


@pytest.mark.parametrize("case", ["with_identified nan", "with_identified -100", "spline 3-D", "spline r(nan)",
                                  "fourier nan", "excitation nan", "excitation -1", "armature_of x", "csv fifo",
                                  "csv None"])  # fmt: skip
def test_the_librarys_functions_refuse_what_is_not_their_argument_in_one_line(tmp_path, case):
    t0 = time.monotonic()
    with pytest.raises(GIDError) as info:
        _library_cases(tmp_path)[case]()
    assert "\n" not in str(info.value) and time.monotonic() - t0 < 10
