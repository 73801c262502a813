"""gid-sim robustness: the matrix of controllers x cases, its files and its table."""

from __future__ import annotations

import json

import pytest
from conftest import RP_CONFIG, RP_URDF

from gid_pin.cli import main
from gid_pin.studies.robustness import CASE_NAMES, RobustnessResult, cases, failure_cause, markdown

RP_SAMPLED = RP_CONFIG.parent / "rp_sampled.yaml"


def test_the_cases_are_the_issue_s_matrix():
    assert CASE_NAMES == ("nominal_1kHz", "nominal_500Hz", "nominal_2kHz", "noise", "mass_x1.2", "mass_x0.8",
                          "payload_1kg", "payload_rated", "friction", "armature", "dry_friction", "com_shift", "push",
                          "pickup", "saturation", "delay_1", "realistic")  # fmt: skip
    by_name = {c.name: c for c in cases("tool", 3.0, [87.0, 12.0])}
    assert "plant.payload={link: tool, mass: 1.0}" in by_name["payload_1kg"].overrides
    assert "plant.payload={link: tool, mass: 3}" in by_name["payload_rated"].overrides
    assert "plant.payload={link: tool, mass: 3, at: 10}" in by_name["pickup"].events
    assert "simulation.control_rate=500" in by_name["nominal_500Hz"].overrides
    # friction of realistic size: viscous 0.5 % and Coulomb 1 % of each joint's effort limit
    assert "plant.coulomb_friction=[0.87, 0.12]" in by_name["friction"].overrides
    assert "plant.viscous_friction=[0.435, 0.06]" in by_name["friction"].overrides
    # what the URDF does not say, at the FR3's size: armature 2.5e-3 kg m^2 per N m, dry friction 1.3 %, damping 0.25 %
    assert "plant.armature=[0.2175, 0.03]" in by_name["armature"].overrides
    assert "plant.coulomb_friction=[1.131, 0.156]" in by_name["dry_friction"].overrides
    assert "plant.viscous_friction=[0.2175, 0.03]" in by_name["dry_friction"].overrides
    assert "plant.coulomb_velocity=0.001" in by_name["dry_friction"].overrides
    realistic = set(by_name["realistic"].overrides)
    assert set(by_name["armature"].overrides[1:]) < realistic and set(by_name["dry_friction"].overrides[1:]) < realistic
    assert "plant.push={link: tool, force: [20, 0, 0], start: 5, duration: 0.2}" in by_name["push"].events
    # without a rated payload or effort limits, the cases that need them are left out
    names = {c.name for c in cases("tool")}
    assert not {"payload_rated", "friction", "armature", "dry_friction", "realistic"} & names and "pickup" in names


def test_failure_causes_read_from_messages():
    assert failure_cause("the controller refused at t = 1 s: watchdog at t = 1 s: |F| = 3 at joint") == (
        "watchdog: F bound"
    )  # no "|" in a Markdown table cell
    assert failure_cause("runaway u (|u| > 1e+06) at t = 2 s") == "runaway u"


def test_robustness_writes_json_table_and_plot(tmp_path, capsys):
    out = tmp_path / "rob"
    argv = ["robustness", "--urdf", str(RP_URDF), "--config", str(RP_SAMPLED), "--out", str(out), "--duration",
            "0.3", "--cases", "nominal_1kHz,saturation", "--controllers", "gid,computed_torque",
            "--serial"]  # fmt: skip
    assert main(argv) == 0
    data = json.loads((out / "robustness.json").read_text())
    assert [(o["controller"], o["case"]) for o in data["outcomes"]] == [
        ("gid", "nominal_1kHz"), ("gid", "saturation"), ("computed_torque", "nominal_1kHz"),
        ("computed_torque", "saturation")]  # fmt: skip
    for o in data["outcomes"]:
        assert o["bounded"] and o["final_time"] == pytest.approx(0.3) and o["e_q_at"]["1"] is None
        # the step times are measured (the mean is no bound on the p99: one stall of the machine lifts the mean alone)
        assert o["chatter"] > 0 and o["step_time_p99_s"] > 0 and o["step_time_mean_s"] > 0
    sat = data["outcomes"][1]
    assert max(sat["peak_force"]) <= 1000 + 1e-9  # saturated at the RP's effort limit
    table = (out / "robustness.md").read_text()
    assert table.count("| gid |") == 2 and "Bounded runs: gid 2/2, computed_torque 2/2." in table
    assert (out / "robustness.png").stat().st_size > 10_000
    assert table in capsys.readouterr().out
    assert markdown(RobustnessResult.from_dict(data)) == table  # the JSON holds the whole table
    import runpy

    from conftest import ROOT

    lines = runpy.run_path(str(ROOT / "examples" / "guard_table.py"))["rows"](out / "robustness.json")
    assert len(lines) == 2 and lines[0].startswith("| rp | gid, guard feedforward (the config's) | 2/2 |"), lines
    mod = runpy.run_path(str(ROOT / "examples" / "model_error_table.py"))
    robot, by = mod["load"](out / "robustness.json")
    rows = mod["table"](robot, by)
    assert rows[0] == "| rp: case | gid | computed_torque |" and rows[2].startswith("| nominal_1kHz | ")
    assert any(r.startswith("| largest peak") for r in rows)


@pytest.mark.parametrize(
    "extra, needle",
    [(["--cases", "nominal,x"], "--cases: expected comma-separated names"),
     (["--controllers", "mpc"], "--controllers: expected"), (["--duration", "inf"], "--duration"),
     (["--jobs", "0"], "--jobs")],
)  # fmt: skip
def test_bad_robustness_options_are_one_line(tmp_path, capsys, extra, needle):
    out = tmp_path / "rob"
    assert main(["robustness", "--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and not out.exists()


def test_a_task_config_s_matrix_runs_the_task_controllers_and_reports_e_x(tmp_path, capsys):
    """configs/panda_task.yaml in the matrix: its default controllers are the task GID and its peers; a joint-space
    label is refused with the task ones named; the table's error is e_x [m]; the push case's recovery is measured."""
    from conftest import ROOT

    from gid_pin.studies.robustness import DEFAULT_TASK_CONTROLLERS, controller_labels, default_controllers

    cfg = ROOT / "configs" / "panda_task.yaml"
    assert set(default_controllers(True)) <= set(DEFAULT_TASK_CONTROLLERS) <= set(controller_labels(True))
    assert "computed_torque" not in controller_labels(True) and "operational_space" not in controller_labels()
    out = tmp_path / "rob"
    assert main(["robustness", "--robot", "panda", "--config", str(cfg), "--out", str(out), "--controllers",
                 "computed_torque"]) == 2  # fmt: skip
    assert "--controllers: expected comma-separated names from gid, operational_space" in capsys.readouterr().err
    argv = ["robustness", "--robot", "panda", "--config", str(cfg), "--out", str(out), "--duration", "0.4",
            "--cases", "nominal_1kHz,push", "--controllers", "gid,operational_space+none", "--serial"]  # fmt: skip
    assert main(argv) == 0
    data = json.loads((out / "robustness.json").read_text())
    assert data["error"] == "e_x"
    assert [(o["controller"], o["case"]) for o in data["outcomes"]] == [
        ("gid", "nominal_1kHz"), ("gid", "push"), ("operational_space+none", "nominal_1kHz"),
        ("operational_space+none", "push")]  # fmt: skip
    for o in data["outcomes"]:
        assert o["bounded"] and o["final_time"] == pytest.approx(0.4)  # the last row is the final state
        assert o["tail_max"] == pytest.approx(0.05, rel=1e-6)  # the start, 5 cm off, inside the window
    gid = data["outcomes"][0]
    assert gid["estimates"] is not None and "coulomb" in gid["estimates"]  # the config's compensation reports
    assert data["outcomes"][1]["recovery_s"] is None  # the push would come at 5 s, after the end: not measured
    table = (out / "robustness.md").read_text()
    assert "| controller | case | result | ‖e_x‖ 1 s |" in table


def test_by_default_a_case_the_arm_cannot_size_is_left_out_and_said(tmp_path, capsys):
    """The RP arm has no robot.rated_payload: without --cases its matrix runs every other case and says which it
    left out (asked for by name, the case is a one-line error: tests/test_hostile3.py)."""
    out = tmp_path / "m"
    argv = ["robustness", "--robot", "rp", "--config", "rp_sampled", "--duration", "0.2", "--controllers", "gid",
            "--serial", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "left out: payload_rated (it needs robot.rated_payload [kg]" in printed
    data = json.loads((out / "robustness.json").read_text())
    cases = [o["case"] for o in data["outcomes"]]
    assert "payload_rated" not in cases and {"armature", "dry_friction", "realistic"} <= set(cases)


def test_engine_flag_counts_for_a_key_that_asks_for_its_engine(tmp_path, capsys):
    """--engine mujoco with --set plant.mujoco_friction=soft (a MuJoCo key): the flag is the engine the key sees
    (it was refused: "expected plant.engine: mujoco, got 'pinocchio'"), and the run is on MuJoCo."""
    pytest.importorskip("mujoco")
    out = tmp_path / "rob"
    argv = ["robustness", "--urdf", str(RP_URDF), "--config", str(RP_SAMPLED), "--out", str(out), "--duration",
            "0.2", "--cases", "nominal_1kHz", "--controllers", "gid", "--engine", "mujoco", "--set",
            "plant.mujoco_friction=soft", "--serial"]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    assert json.loads((out / "robustness.json").read_text())["engine"] == "mujoco"
