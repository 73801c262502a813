"""Hostile input, round 3 (its 11 causes, each with a test that failed on main at 9965b21): a mesh leak by package
name, a hang, an out-of-bounds read in the compiled task core, terminal escapes, hostile summary.json files, a
TypeError, a dropped robustness case, an unbounded duration, task frames that cannot move, untyped task-controller
arguments, and signals during start-up.  The CLI cases use tests/test_hostile.py's harness: one line, exit 2, no
traceback, nothing written."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import test_hostile
from conftest import ROOT
from test_hostile import SECRET, attack, rp_args

import gid_pin as gp
from gid_pin.errors import ParameterError

PANDA = ["--robot", "panda"]
arena = test_hostile.arena  # the harness's fixture: a working directory holding a previous run


# ------------------------------------------------------------------ 1. a mesh leak by package name
def test_a_urdf_cannot_make_an_ancestor_its_mesh_root_by_naming_it(tmp_path):
    """package://<an ancestor's name>/secret.obj: no package.xml there, so no package, and the HTML holds no secret."""
    proj = tmp_path / "proj"
    arm = proj / "robots" / "x"
    arm.mkdir(parents=True)
    (proj / "secret").mkdir()
    (proj / "secret" / "creds.obj").write_text(f"# {SECRET}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    text = (ROOT / "urdf" / "rp.urdf").read_text().replace(
        '</link>\n\n  <joint name="d"', '<visual><geometry><mesh filename="package://proj/secret/creds.obj"/>'
        '</geometry></visual></link>\n\n  <joint name="d"', 1)  # fmt: skip
    urdf = arm / "arm.urdf"
    urdf.write_text(text)
    robot = gp.load_urdf(urdf)
    assert all(not str(d).startswith(str(proj.resolve()) + "/") or d == arm for d in map(str, robot.package_dirs))
    from gid_pin.viz.scene import check_meshes

    with pytest.raises(gp.URDFError, match="cannot be found"):
        check_meshes(robot)


# ------------------------------------------------------------------ 2. a hang
@pytest.mark.parametrize("value", ["1e-300", "1e-12"])
def test_a_tiny_plant_step_is_refused(arena, capsys, value):
    attack(arena, capsys, rp_args(arena, None, None, "--set", "simulation.mode=sampled", "--set",
                                  f"simulation.plant_dt={value}"), 2, r"plant_dt.* expected a step >= 1e-07")


def test_the_plant_steps_of_a_run_are_bounded(arena, capsys):
    attack(arena, capsys, rp_args(arena, None, None, "--set", "simulation.mode=sampled", "--set",
                                  "simulation.plant_dt=1e-7", "--set", "simulation.duration=100"), 2,
           r"at most 200000000 plant steps")  # fmt: skip


def test_the_api_refuses_a_tiny_plant_step():
    with pytest.raises(ParameterError, match="plant_dt: expected a step >= 1e-07"):
        gp.PlantSpec(plant_dt=1e-300)


# ------------------------------------------------------------------ 3. out-of-bounds reads in the compiled task core
@pytest.fixture(scope="module")
def ur5():
    return gp.load_urdf(gp.find_robot("ur5").urdf)


def _circle(robot):
    from gid_pin.dynamics.frames import frame_id, frame_position

    x0 = np.array([0.1, -1.0, 1.5, -1.5, -1.5, 0.1])
    return gp.Circle(frame_position(robot, frame_id(robot, "tool0"), robot.configuration(x0)), 0.1, 0.2)


@pytest.mark.parametrize("make", [
    lambda r: __import__("gid_pin.control.task.objectives", fromlist=["Posture"]).Posture(np.zeros(2)),
    lambda r: __import__("gid_pin.control.task.objectives", fromlist=["JointLimits"]).JointLimits(
        r.position_bounds()[0][:2], r.position_bounds()[1][:2]),
])  # fmt: skip
def test_an_objective_of_another_size_is_refused_before_the_core(ur5, make):
    with pytest.raises(ParameterError, match=r"expected 6 "):
        gp.TaskSpaceGIDController(ur5, "tool0", _circle(ur5), objectives=[make(ur5)])


def test_a_nan_nominal_posture_is_refused():
    from gid_pin.control.task.objectives import Posture

    with pytest.raises(ParameterError, match="posture.nominal: expected finite numbers"):
        Posture(np.array([0.0, np.nan, 0.0]))


def test_the_core_refuses_a_size_it_does_not_expect_whatever_the_caller(ur5):
    from gid_pin.control import native

    if not native.available():
        pytest.skip(native.reason())
    m = native.module()
    text, vec, W = ur5.model.saveToString(), np.array([30, 200, 4, 0, 1e-14, 20, 3, 1e-8]), np.eye(3)
    lo, hi = ur5.position_bounds()
    with pytest.raises(ValueError, match="nominal posture needs nv"):
        m.TaskCore(text, 10, vec, W, np.zeros(2), 10.0, lo, hi, np.zeros(0), 2.0)
    with pytest.raises(ValueError, match="joint bounds need nv"):
        m.TaskCore(text, 10, vec, W, np.zeros(0), 0.0, lo[:2], hi[:2], np.array([0.1, 0.3, 1e-3]), 2.0)
    with pytest.raises(ValueError, match="the frame is not one of the model's"):
        m.TaskCore(text, 10_000, vec, W, np.zeros(0), 0.0, lo, hi, np.zeros(0), 2.0)


# ------------------------------------------------------------------ 4. and 5. a tampered run directory
def _tampered(tmp_path, summary: bytes):
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_bytes(summary)
    (run / "trajectory.csv").write_text("t\n0.0\n")
    return run


@pytest.mark.parametrize("summary, needle", [
    (json.dumps({"urdf": "\x1b]0;pwned\x07x.urdf", "config": "c.yaml"}).encode(), r"expected a printable path"),
    (json.dumps({"urdf": "a\x00b", "config": "c.yaml"}).encode(), r"expected a printable path"),
    (b"[" * 100_000 + b"]" * 100_000, r"expected JSON nested less deeply"),
    (b'{"urdf": "\xff\xfe", "config": "x"}', r"expected UTF-8 text"),
])  # fmt: skip
def test_view_of_a_tampered_run_is_one_line_with_nothing_echoed(tmp_path, capsys, summary, needle):
    run = _tampered(tmp_path, summary)
    rc = main_view(run)
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert "\x1b" not in err and "\x07" not in err and "\x00" not in err and "pwned" not in err
    assert __import__("re").search(needle, err), err


def main_view(run):
    from gid_pin.cli import main

    return main(["view", str(run), "--html", str(run.parent / "x.html")])


def test_a_run_into_a_directory_with_a_deep_summary_replaces_it(tmp_path, capsys):
    from gid_pin.cli import main

    run = _tampered(tmp_path, b"[" * 100_000 + b"]" * 100_000)
    rc = main(["--robot", "rp", "--config", "rp", "--set", "simulation.duration=0.05", "--set",
               "simulation.tolerance=10", "--out", str(run), "--quiet", "--no-plots"])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    assert json.loads((run / "summary.json").read_text())["status"] == "ok"


# ------------------------------------------------------------------ 6. a list where a type goes
def test_a_list_as_the_task_paths_type_is_one_line(arena, capsys):
    attack(arena, capsys, [*PANDA, "--config", "panda_task", "--out", arena / "prev", "--set",
                           "task.reference={type: [circle]}"], 2, r"at type: expected one of circle")  # fmt: skip


# ------------------------------------------------------------------ 7. and 8. the robustness matrix's options
def test_a_case_the_arm_cannot_size_is_refused_up_front(arena, capsys):
    attack(arena, capsys, ["robustness", "--robot", "ur5", "--config", "default", "--cases", "payload_rated",
                           "--serial", "--out", arena / "prev"], 2, r"--cases payload_rated: expected robot.rated_pay")


def test_the_matrix_duration_is_bounded_like_every_other(arena, capsys):
    attack(arena, capsys, ["robustness", "--robot", "rp", "--config", "rp_sampled", "--duration", "1e7", "--serial",
                           "--out", arena / "prev"], 2, r"--duration: expected .* at most 1e\+06")  # fmt: skip


# ------------------------------------------------------------------ 9. a task frame the joints cannot move
@pytest.mark.parametrize("frame, needle", [("universe", "the links the joints move; no joint moves that one"),
                                           ("base_link", "no joint moves that one"),
                                           ("shoulder_pan_joint", "a joint's name"),
                                           ("shoulder_link", "rank 0")])  # fmt: skip
def test_a_task_frame_that_does_not_move_in_3d_is_refused(arena, capsys, frame, needle):
    attack(arena, capsys, ["--robot", "ur5", "--config", "ur5_task", "--out", arena / "prev", "--set",
                           f"task.frame={frame}"], 2, needle)  # fmt: skip


def test_the_library_refuses_a_frame_the_joints_cannot_move_in_3d(ur5):
    ctl = gp.TaskSpaceGIDController(ur5, "shoulder_link", _circle(ur5))
    with pytest.raises(ParameterError, match="rank 0"):
        ctl.reset(0.0, ur5.neutral, np.zeros(6))
    with pytest.raises(ParameterError, match="no joint moves that one"):
        gp.TaskSpaceGIDController(ur5, "universe", _circle(ur5))


# ------------------------------------------------------------------ 10. the task controller's argument types
@pytest.mark.parametrize("kwargs, needle", [
    ({"reference": gp.Sinusoid(np.zeros(6), 0.1, 0.1)}, "reference: expected a task path"),
    ({"reference": None}, "reference: expected a task path"),
    ({"params": "fast"}, "params: expected TaskParameters or None"),
    ({"objectives": [object()]}, "objectives: expected objectives with name"),
    ({"objectives": 3}, "objectives: expected a list of objectives"),
    ({"frame": 7}, "frame: expected a link name"),
])  # fmt: skip
def test_task_controller_arguments_of_the_wrong_type_are_a_parameter_error(ur5, kwargs, needle):
    args = {"robot": ur5, "frame": "tool0", "reference": _circle(ur5), **kwargs}
    with pytest.raises(ParameterError, match=needle):
        gp.TaskSpaceGIDController(**args)


# ------------------------------------------------------------------ 11. signals during start-up
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted (Ctrl-C)"),
                                             (signal.SIGTERM, 143, "terminated (SIGTERM)")])  # fmt: skip
def test_a_signal_during_start_up_is_one_line(tmp_path, sig, code, word):
    proc = subprocess.Popen([sys.executable, "-m", "gid_pin.cli", "--robot", "rp", "--config", "rp", "--out",
                             str(tmp_path / "run")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.15)  # the heavy imports take about a second
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == code, (out, err)
    assert len(err.strip().splitlines()) == 1 and word in err and "Traceback" not in err, err
    assert not (tmp_path / "run").exists()
