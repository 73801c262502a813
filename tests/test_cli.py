"""gid-sim end to end: files written, summary keys, exit codes, one-line errors without traceback."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml
from conftest import ROOT, RP_CONFIG, RP_URDF

from gid_pin.cli import main
from gid_pin.sim.output import read_trajectory, trajectory_header


def short_config(tmp_path, duration=0.205, **sim):
    """The paper's example cut short; its verdict's tolerance wide (a 0.2 s run is still far from its reference)."""
    data = yaml.safe_load(RP_CONFIG.read_text())
    data["simulation"].update(duration=duration, **{"tolerance": 10.0, **sim})
    p = tmp_path / "short.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_gid_sim_writes_trajectory_and_summary(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["--urdf", str(RP_URDF), "--config", str(short_config(tmp_path)), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "status            ok" in printed
    header, data = read_trajectory(out / "trajectory.csv")
    assert header == trajectory_header(["theta", "d"])
    assert header[:7] == ["t", "q[theta]", "u[theta]", "u_r[theta]", "q_r[theta]", "qd_r[theta]", "F[theta]"]
    assert header[-3:] == ["phi", "e_u_norm", "realisation"]
    np.testing.assert_allclose(data[:, 0], np.r_[np.arange(0, 0.205, 0.01), 0.205], atol=1e-12)
    np.testing.assert_allclose(data[0, 1], -np.pi / 2)
    summ = json.loads((out / "summary.json").read_text())
    for key in ("status", "final_time", "final_error_norm", "final_velocity_error_norm", "rms_error",
                "max_abs_force", "steps", "wall_time_s"):  # fmt: skip
        assert key in summ
    assert summ["status"] == "ok" and summ["final_time"] == pytest.approx(0.205)
    assert set(summ["max_abs_force"]) == {"theta", "d"}
    assert summ["max_abs_force"]["theta"] == pytest.approx(np.abs(data[:, 6]).max())
    e_q = np.hypot(data[-1, 1] - data[-1, 4], data[-1, 7] - data[-1, 10])
    assert summ["final_error_norm"] == pytest.approx(e_q, rel=1e-9)


def test_default_out_dir_is_runs_config_name_and_robot_name(tmp_path, monkeypatch):
    cfg = short_config(tmp_path, duration=0.01)
    monkeypatch.chdir(tmp_path)
    assert main(["--urdf", str(RP_URDF), "--config", str(cfg), "--quiet"]) == 0
    assert (tmp_path / "runs" / "short-rp" / "summary.json").is_file()  # the URDF's name differs: both
    same = cfg.with_name("rp.yaml")
    cfg.rename(same)
    assert main(["--urdf", str(RP_URDF), "--config", str(same), "--quiet"]) == 0
    assert (tmp_path / "runs" / "rp" / "summary.json").is_file()  # rp.urdf with rp.yaml: runs/rp


def test_divergence_exits_1_and_still_writes(tmp_path, capsys):
    out = tmp_path / "out"
    cfg = short_config(tmp_path, duration=2.0, divergence_threshold=2.0)
    assert main(["--urdf", str(RP_URDF), "--config", str(cfg), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "diverged" in err and "runaway u" in err
    assert json.loads((out / "summary.json").read_text())["status"] == "diverged"


@pytest.mark.parametrize(
    "edit, urdf_text, needle",
    [
        (lambda d: d["controller"].__setitem__("a1", -7), None, "controller.a1: expected a finite number > 0, got -7"),
        (
            lambda d: (
                d["robot"].__setitem__("locked_joints", {"elbow": 0})
                if "robot" in d
                else d.__setitem__("robot", {"locked_joints": {"elbow": 0}})
            ),
            None,
            "robot.locked_joints: expected joints of",
        ),  # fmt: skip
        (None, "<robot name='x'><link name='a'></robot>", "not well-formed XML"),
        (None, RP_URDF.read_text().replace('<mass value="7"/>', '<mass value="seven"/>'), "link 'arm2'"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, edit, urdf_text, needle):
    data = yaml.safe_load(RP_CONFIG.read_text())
    if edit:
        edit(data)
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(data))
    urdf = RP_URDF
    if urdf_text:
        urdf = tmp_path / "bad.urdf"
        urdf.write_text(urdf_text)
    out = tmp_path / "out"
    assert main(["--urdf", str(urdf), "--config", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gid-sim: error: ") and needle in err, err
    assert not out.exists()


def test_console_script_error_has_no_traceback(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("reference: {type: sinusoid}\n")
    proc = subprocess.run(
        [sys.executable, "-m", "gid_pin.cli", "--urdf", str(RP_URDF), "--config", str(cfg)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().count("\n") == 0
    assert str(cfg) in proc.stderr and "controller: expected this section to be present" in proc.stderr


def test_set_overrides_a_config_key(tmp_path):
    out = tmp_path / "out"
    cfg = short_config(tmp_path, duration=0.01)
    args = ["--urdf", str(RP_URDF), "--config", str(cfg), "--out", str(out), "--quiet"]
    assert main([*args, "--set", "controller.nullspace_gain=literal", "--set", "simulation.duration=0.02"]) == 0
    assert json.loads((out / "summary.json").read_text())["final_time"] == pytest.approx(0.02)


@pytest.mark.parametrize(
    "item, needle",
    [("controller.a1=-1", "--set controller.a1=-1: expected a finite number > 0, got -1"),
     ("a1=7", "section.key=value"),
     ("controller.bogus=1", "--set controller.bogus=1: expected a known key of controller"),
     ("controller.gaurd=none", "did you mean 'guard'?"),
     ("controller.Q=-2", "--set controller.Q=-2: expected a number > 0"),
     ("controller.Q=x", "a constant expression like 2*pi (unknown name 'x' in 'x'; known names: pi, e, sin")],
)  # fmt: skip
def test_bad_set_is_a_config_error_that_names_the_set(tmp_path, capsys, item, needle):
    """A bad --set is located at the --set, not in the file (which holds another value)."""
    cfg = short_config(tmp_path, duration=0.01)
    assert main(["--urdf", str(RP_URDF), "--config", str(cfg), "--set", item]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1, err


def _located(items: list[str], needle: str) -> str:
    """Where the error of needle ("KEY: expected ...") is reported: the --set that gave KEY, or KEY in the file."""
    key, _, rest = needle.partition(": ")
    for item in items:
        dotted = item.partition("=")[0]
        if key == dotted or key.startswith((dotted + ".", dotted + "[")):
            sub = key[len(dotted) :].lstrip(".")
            return f"--set {item}: " + (f"at {sub}: " if sub else "") + rest
    return needle


def test_plant_urdf_from_the_config(tmp_path):
    heavy = tmp_path / "rp_heavy.urdf"
    heavy.write_text(RP_URDF.read_text().replace('<mass value="7"/>', '<mass value="8"/>'))
    data = yaml.safe_load(RP_CONFIG.read_text())
    data["simulation"]["duration"] = 0.5
    data["robot"] = {"plant_urdf": "rp_heavy.urdf"}  # relative to the config file
    cfg = tmp_path / "mismatch.yaml"
    cfg.write_text(yaml.safe_dump(data))
    args = ["--urdf", str(RP_URDF), "--config", str(cfg), "--quiet"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b"), "--set", "robot.plant_urdf=null"]) == 0
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert a["final_error_norm"] != pytest.approx(b["final_error_norm"], rel=1e-6)


def test_plant_urdf_with_other_joints_is_refused(tmp_path, capsys):
    other = tmp_path / "other.urdf"
    other.write_text(RP_URDF.read_text().replace('name="d"', 'name="slide"'))
    data = yaml.safe_load(RP_CONFIG.read_text())
    data["robot"] = {"plant_urdf": str(other)}
    cfg = tmp_path / "bad_plant.yaml"
    cfg.write_text(yaml.safe_dump(data))
    assert main(["--urdf", str(RP_URDF), "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "robot.plant_urdf: expected the joints ['theta', 'd']" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("name,config", [("panda", "panda.yaml"), ("ur5", "ur5.yaml")])
def test_panda_and_ur5_converge_from_their_configs_in_the_continuous_mode(tmp_path, name, config):
    """The continuous-time law (RK4, the law at every stage); the sampled loop is the robustness matrix's."""
    out = tmp_path / name
    argv = ["--robot", name, "--config", str(ROOT / "configs" / config), "--out", str(out), "--quiet",
            "--set", "simulation.mode=continuous"]  # fmt: skip
    assert main(argv) == 0
    summ = json.loads((out / "summary.json").read_text())
    assert summ["status"] == "ok" and summ["final_time"] == pytest.approx(10.0)
    assert summ["final_error_norm"] < 1e-3


def test_unknown_robot_name_lists_the_valid_names(capsys):
    assert main(["--robot", "pandaa", "--config", str(RP_CONFIG)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "'pandaa'" in err and "panda" in err and "ur5" in err


def test_robots_subcommand_lists_what_loads(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    assert "ur5                            6  loads" in out
    assert "panda" in out and "mimics 'panda_finger_joint1'" in out
    assert ("shipped with gid_pin: --robot rp (the paper's RP arm); --config default, fr3, fr3_task, fr3_waypoints, "
            "panda, panda_task, rp, rp_sampled, ur5, ur5_task") in out


def test_robot_and_urdf_are_exclusive(capsys):
    with pytest.raises(SystemExit) as ex:
        main(["--robot", "ur5", "--urdf", str(RP_URDF), "--config", str(RP_CONFIG)])
    assert ex.value.code == 2


def test_plots_and_html_from_a_run_and_replayed_from_its_directory(tmp_path):
    out, html = tmp_path / "run", tmp_path / "rp.html"
    args = ["--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--set", "simulation.duration=0.5", "--out", str(out)]
    assert main([*args, "--quiet", "--html", str(html), "--fps", "20"]) == 0
    for name in ("coordinates.png", "velocities.png", "forces.png", "errors.png", "realisation.png"):
        assert (out / name).stat().st_size > 5000
    assert "MeshCat.Viewer" in html.read_text()
    replay = tmp_path / "replay.html"
    assert main(["view", str(out), "--html", str(replay), "--t-span", "0,0.25", "--fps", "20"]) == 0
    assert "MeshCat.Viewer" in replay.read_text() and replay.stat().st_size < html.stat().st_size  # fewer frames
    out2 = tmp_path / "run2"
    assert main(["--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--set", "simulation.duration=0.1",
                 "--out", str(out2), "--quiet", "--no-plots"]) == 0  # fmt: skip
    assert not list(out2.glob("*.png"))


@pytest.mark.parametrize(
    "extra,expected",
    [(["--t-span", "1"], "--t-span"), (["--fps", "0"], "--fps"), (["--html", "/nonexistent/dir/x.html"], "--html")],
)
def test_bad_playback_options_fail_before_the_run(tmp_path, capsys, extra, expected):
    out = tmp_path / "never"
    assert main(["--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert expected in err and err.count("\n") == 1
    assert not out.exists()


def test_view_of_something_that_is_not_a_run(tmp_path, capsys):
    assert main(["view", str(tmp_path)]) == 2
    assert "no summary.json" in capsys.readouterr().err


@pytest.mark.parametrize(
    "items, needle",
    [
        (["simulation.mode=hybrid"], "simulation.mode: expected one of continuous, sampled"),
        (["simulation.mode=sampled", "simulation.control_rate=0"],
         "simulation.control_rate: expected a finite number > 0"),
        (["simulation.mode=sampled", "simulation.control_rate=333"], "simulation.log_interval: expected a whole"),
        (["simulation.mode=sampled", "simulation.plant_dt=-1"], "simulation.plant_dt: expected a number > 0"),
        (["simulation.mode=sampled", "plant.engine=bullet"], "plant.engine: expected one of pinocchio, mujoco"),
        (["plant.engine=mujoco"], "plant.engine: expected pinocchio in the continuous mode"),
        (["loop.delay=1"], "loop: expected no loop section in the continuous mode"),
        (["simulation.mode=sampled", "loop.delay=-1"], "loop.delay: expected a whole number >= 0"),
        (["simulation.mode=sampled", "loop.noise_q=[1, 2, 3]"], "loop.noise_q: expected a list of 2 numbers"),
        (["simulation.mode=sampled", "loop.saturation=[10, -1]"], "loop.saturation[1]: expected a number >= 0"),
        (["simulation.mode=sampled", "plant.payload={link: arm2}"], "plant.payload: expected a mapping with link"),
        (["simulation.mode=sampled", "plant.payload={link: hand, mass: 1}"], "plant.payload.link: expected a link of"),
        (["simulation.mode=sampled", "plant.payload={link: arm2, mass: 1, where: 0}"], "plant.payload.where"),
        (["simulation.mode=sampled", "plant.mass_scale=0"], "plant.mass_scale: expected a number > 0"),
        (["controller.type=lqr"], "controller.type: expected one of gid, computed_torque, pd_gravity"),
        (["controller.type=computed_torque", "controller.kp=[1]"], "controller.kp: expected a list of 2 numbers"),
        (["controller.watchdog_force_factor=0"], "controller.watchdog_force_factor: expected a number > 0"),
    ],
)
def test_new_keys_validate_like_the_old_ones(tmp_path, capsys, items, needle):
    cfg = short_config(tmp_path, duration=0.01)
    out = tmp_path / "out"
    argv = ["--urdf", str(RP_URDF), "--config", str(cfg), "--out", str(out)]
    for item in items:
        argv += ["--set", item]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gid-sim: error: ") and _located(items, needle) in err, err
    assert not out.exists()


def test_sampled_run_on_mujoco_writes_the_loop_summary(tmp_path, capsys):
    pytest.importorskip("mujoco")
    out = tmp_path / "out"
    cfg = short_config(tmp_path, duration=0.2)
    argv = ["--urdf", str(RP_URDF), "--config", str(cfg), "--out", str(out), "--no-plots",
            "--set", "simulation.mode=sampled", "--set", "plant.engine=mujoco",
            "--set", "simulation.control_rate=500", "--set", "simulation.log_interval=0.01"]  # fmt: skip
    assert main(argv) == 0
    summ = json.loads((out / "summary.json").read_text())
    assert summ["status"] == "ok" and summ["loop"]["ticks"] == 100 and summ["loop"]["step_time_mean_s"] > 0
    assert set(summ["loop"]["peak_command"]) == {"theta", "d"}
    assert "sampled loop      100 ticks at 500 Hz, mujoco plant" in capsys.readouterr().out


def test_an_off_track_run_says_so_and_check_makes_it_exit_4(tmp_path, capsys):
    """2 s of the paper's example (2.4 rad off at the start): status off-track, a WARNING line naming the worst
    joint, exit 0; with --check, exit 4 and one line on stderr; files written either way."""
    argv = ["--robot", "rp", "--config", "rp", "--set", "simulation.duration=2", "--no-plots", "--out",
            str(tmp_path / "run")]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "status            off-track" in out and "WARNING           off-track: " in out and "worst: theta" in out
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["verdict"]["within"] is False
    assert main([*argv, "--check", "--quiet", "--set", "simulation.tolerance=0.001"]) == 4
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gid-sim: off-track: ")
    assert main([*argv, "--check", "--quiet", "--set", "simulation.tolerance=5"]) == 0


def test_a_plant_whose_friction_shortens_its_steps_says_so(tmp_path, capsys):
    """The z1's URDF friction (stiff through its gripper's 3e-4 kg m^2): the run prints the plant's RK4 steps and
    summary.json has them; the UR5 (no friction) neither."""
    out = tmp_path / "z1"
    argv = ["--robot", "z1", "--config", "default", "--set", "simulation.duration=0.05", "--no-plots",
            "--set", "simulation.tolerance=10", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    pl = json.loads((out / "summary.json").read_text())["plant"]
    assert pl["engine"] == "pinocchio" and pl["rk4_step_s"]["start"] < pl["plant_dt"]
    assert f"plant step        {pl['rk4_step_s']['start']:.3g} s at the start" in printed, printed
    assert main(["--robot", "ur5", "--config", "default", "--set", "simulation.duration=0.05", "--no-plots",
                 "--set", "simulation.tolerance=10", "--out", str(tmp_path / "ur5")]) == 0  # fmt: skip
    assert "plant step" not in capsys.readouterr().out
    assert json.loads((tmp_path / "ur5" / "summary.json").read_text()).get("plant") is None
