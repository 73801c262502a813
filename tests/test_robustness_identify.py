"""gid-sim robustness --identify (gid_pin/studies/robustness_identify.py): each case's arm identified first, its file
given to the case's controllers; cases of one arm share an identification; a failed one fails its cells."""

from __future__ import annotations

import json

import yaml
from conftest import RP_URDF

from gid_pin.cli import main
from gid_pin.studies.robustness import cases, make_specs
from gid_pin.studies.robustness_identify import IdentifyOutcome, given_identified, identify_specs


def _matrix(out, identify: bool, cases_: str, duration: float = 30.0, extra: tuple[str, ...] = ()):
    argv = ["robustness", "--robot", "rp", "--config", "rp_sampled", "--engine", "pinocchio", "--duration",
            str(duration), "--cases", cases_, "--controllers", "gid", "--serial", "--out", str(out),
            *extra]  # fmt: skip
    assert main([*argv, *(["--identify", "--identify-duration", "5"] if identify else [])]) == 0
    return json.loads((out / "robustness.json").read_text())


def test_an_identified_case_tracks_better_than_the_urdfs_model(tmp_path, capsys):
    """RP, plant masses x1.2 (Pinocchio, 30 s): with the case's arm identified the default GID's tail is below a
    tenth of the URDF model's, with the observer of 15 ms (K_O 100, filter 200; measured 1.5e-4 against 6.2e-3
    rad).  The config's 5 ms observer (400, 400) catches more of the masses' error itself: 1.7e-4 against 1.6e-3."""
    slow = ("--set", "controller.observer_gain=100", "--set", "controller.observer_filter=200")
    plain = _matrix(tmp_path / "plain", False, "mass_x1.2", extra=slow)
    ident = _matrix(tmp_path / "id", True, "mass_x1.2", extra=slow)
    assert "identified" not in plain and not (tmp_path / "plain" / "identified").exists()
    by = {o["case"]: o for o in ident["outcomes"]}
    assert all(o["bounded"] for o in ident["outcomes"])
    assert by["mass_x1.2"]["tail_max"] < 0.1 * plain["outcomes"][0]["tail_max"]
    assert [i["cases"] for i in ident["identified"]] == [["mass_x1.2"]]
    for i in ident["identified"]:
        assert i["identified"] and i["held_out_relative_rms_error"] < 0.01
    files = {p.name for p in (tmp_path / "id" / "identified").iterdir()}
    assert files == {"mass_x1.2.yaml"}
    heavy = yaml.safe_load((tmp_path / "id" / "identified" / "mass_x1.2.yaml").read_text())
    assert "plant.mass_scale=1.2" in heavy["source"]["overrides"] and heavy["source"]["cases"] == ["mass_x1.2"]
    assert heavy["source"]["inertial"] == "consistent" and "bodies" in heavy
    table = (tmp_path / "id" / "robustness.md").read_text()
    assert "Each case's arm identified first" in table and "| mass_x1.2 | " in table
    # a later matrix without --identify in the same directory does not keep the earlier files
    _matrix(tmp_path / "id", False, "nominal_1kHz", 0.2)
    assert not (tmp_path / "id" / "identified").exists()


def test_a_failed_identification_fails_its_cases_cells_with_its_message():
    effort = [1000.0, 1000.0]
    chosen = [c for c in cases("link2", None, effort) if c.name in ("nominal_1kHz", "push", "noise")]
    ids = identify_specs("u.urdf", "c.yaml", chosen, ["x.y=1"], "mujoco")
    assert [s.cases for s in ids] == [("nominal_1kHz", "push"), ("noise",)]
    assert ids[1].overrides[:3] == ("x.y=1", "simulation.mode=sampled", "plant.engine=mujoco")
    assert not any(o.startswith("plant.push") for s in ids for o in s.overrides)  # the push is an event, not the arm
    assert "loop.noise_q=1e-4" in ids[1].overrides
    cells = make_specs("u.urdf", "c.yaml", "link2", 1.0, "mujoco", ["gid", "computed_torque"],
                       ["nominal_1kHz", "push", "noise"], effort=effort)  # fmt: skip
    outcomes = [IdentifyOutcome(0, ids[0].cases, "joints: {}\n"), ids[1].failed("the excitation did not finish")]
    ready, failed = given_identified(cells, outcomes)
    assert sorted(s.case for s in ready) == ["nominal_1kHz", "nominal_1kHz", "push", "push"]
    assert all(s.identified == "joints: {}\n" for s in ready)
    assert sorted(failed) == [c.index for c in cells if c.case == "noise"]
    for o in failed.values():
        assert not o.bounded and o.message == "failed: the case's identification: the excitation did not finish"


def test_a_short_identification_is_one_line(tmp_path, capsys):
    assert main(["robustness", "--urdf", str(RP_URDF), "--config", "rp_sampled", "--identify",
                 "--identify-duration", "1", "--out", str(tmp_path / "r")]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--identify-duration: expected a time > 2.5" in err
    assert not (tmp_path / "r").exists()


def test_a_task_matrix_identifies_its_arm_under_computed_torque(tmp_path, capsys):
    """The Panda's task config, its `armature` case (2.5e-3 kg m^2 per N m of effort limit): the arm identified under
    computed torque (the task law cannot follow the joints' excitation), its armature recovered, the task GID run
    with the file."""
    out = tmp_path / "t"
    assert main(["robustness", "--robot", "panda", "--config", "panda_task", "--engine", "pinocchio", "--duration", "2",
                 "--cases", "armature", "--controllers", "gid", "--serial", "--identify", "--identify-duration", "3",
                 "--out", str(out)]) == 0  # fmt: skip
    result = json.loads((out / "robustness.json").read_text())
    assert result["outcomes"][0]["bounded"] and result["outcomes"][0]["case"] == "armature"
    data = yaml.safe_load((out / "identified" / "armature.yaml").read_text())
    assert data["source"]["excitation"]["controller"] == "computed_torque"
    assert data["source"]["excitation"]["task_controller"] == "gid"
    effort = [87, 87, 87, 87, 12, 12, 12]  # the Panda's effort limits [N m]
    fitted = [j["armature"] for j in data["joints"].values()]
    assert all(abs(a - 2.5e-3 * e) < 0.01 * 2.5e-3 * e for a, e in zip(fitted, effort, strict=True)), fitted
