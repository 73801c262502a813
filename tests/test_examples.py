"""The examples run as they are (shortened)."""

from __future__ import annotations

import runpy

import numpy as np
from conftest import ROOT


def test_panda_example_runs_and_reduces_the_error():
    mod = runpy.run_path(str(ROOT / "examples" / "panda_quintic.py"))
    res = mod["main"](duration=0.5)
    assert res.status == "ok"
    assert res.e_q_norm[-1] < res.e_q_norm[0]
    assert len(res.joint_names) == 7


def test_docs_library_snippet_runs():
    block = (ROOT / "docs" / "index.md").read_text().split("## Library use", 1)[1]
    code = block.split("```python\n", 1)[1].split("```", 1)[0]
    code = code.replace("duration=5.0", "duration=0.05").replace('"urdf/rp.urdf"', repr(str(ROOT / "urdf" / "rp.urdf")))
    exec(compile(code, "docs/index.md", "exec"), {})  # the docs' own code, not config data


def test_api_examples_run_and_reduce_the_error():
    panda = runpy.run_path(str(ROOT / "examples" / "panda_api.py"))["main"](duration=1.0)
    assert panda["e_q_final"] < 0.6 * panda["e_q_initial"]
    res = runpy.run_path(str(ROOT / "examples" / "ur5_api.py"))["main"](duration=1.0)
    assert res.status == "ok" and res.e_q_norm[-1] < 0.6 * res.e_q_norm[0]


def test_docs_api_example_runs_as_a_loop():
    block = (ROOT / "docs" / "index.md").read_text().split("<!-- api-example -->", 1)[1]
    code = block.split("```python\n", 1)[1].split("```", 1)[0]
    assert "controller.step(" in code and "controller.reset(" in code
    scope: dict = {}
    exec(compile(code.replace("range(3000)", "range(300)"), "docs/index.md", "exec"), scope)  # the docs' own code
    e = float(np.linalg.norm(scope["controller"].last.e_q))
    assert e < 0.49  # 0.49 rad at t = 0


def test_family_script_locks_what_blocks_loading_and_classifies(tmp_path):
    fam = runpy.run_path(str(ROOT / "examples" / "family.py"))
    readme = tmp_path / "README.md"
    readme.write_text("before\n<!-- family-table -->\nold\n<!-- /family-table -->\nafter\n")
    rows = fam["main"](["--only", "panda,bravo7_gripper", "--duration", "0.2", "--jobs", "1", "--readme", str(readme)])
    by = {r["robot"]: r for r in rows}
    assert by["panda"]["locked"] == ["panda_finger_joint1", "panda_finger_joint2"]
    assert by["panda"]["lock_reasons"] == ["mimic"] and by["bravo7_gripper"]["lock_reasons"] == ["no mass"]
    for engine in ("pinocchio", "mujoco"):  # the config's sampled loop on both plants
        cell = by["panda"]["cells"][engine]
        assert cell["result"] == "off-track" and cell["tail_max"] > 0.1  # 0.2 s is too short, and the table says so
    text = readme.read_text()
    assert text.startswith("before\n") and text.endswith("after\n") and "old" not in text
    assert "| panda | 7 | 2 (mimic) | 0.529 | off-track, " in text
    cell = by["panda"]["cells"]["pinocchio"]
    assert f"off-track, {cell['tail_max']:.2e} / {cell['e_q_final']:.2e} (panda_joint" in text
    assert by["bravo7_gripper"]["cells"]["pinocchio"]["worst_ratio"] > 1  # joint2 at 1.69 x its limit, said
    cont = fam["main"](["--only", "panda", "--duration", "0.2", "--jobs", "1", "--mode", "continuous"])
    assert set(cont[0]["cells"]) == {"continuous"}


def test_paper_rp_example_runs_from_the_shipped_files():
    main = runpy.run_path(str(ROOT / "examples" / "paper_rp.py"))["main"]
    res = main(duration=40.0)
    assert res.status == "ok" and res.e_q_norm[-1] < 1e-3


def test_the_task_circle_example_runs():
    """examples/task_circle.py, shortened: the Panda's hand on the circle (Pinocchio plant), GID and OSC."""
    main = runpy.run_path(str(ROOT / "examples" / "task_circle.py"))["main"]
    for controller in ("gid", "osc"):
        out = main("panda", controller, "pinocchio", 3.0)
        assert out["status"] == "ok" and out["tail_max_e_x"] < 5e-4, out


def test_the_task_table_example_prints_a_row_per_controller(capsys):
    """examples/task_table.py, shortened (1 s, Pinocchio plant): the GID and OSC rows of configs/panda_task.yaml."""
    main = runpy.run_path(str(ROOT / "examples" / "task_table.py"))["main"]
    rows = main([str(ROOT / "configs" / "panda_task.yaml"), "--robot", "panda", "--engine", "pinocchio",
                 "--controllers", "gid,operational_space+none", "--set", "simulation.duration=1"])  # fmt: skip
    assert rows[0].startswith("| panda, pinocchio | tail max ‖e_x‖ [m] |") and len(rows) == 4
    assert rows[2].startswith("| gid | ") and rows[3].startswith("| operational_space+none | ")
    for r in rows[2:]:
        cells = r.split("|")[2:-1]
        assert float(cells[0]) < 0.05 and float(cells[1]) > 0.1 and float(cells[3]) < 1.0  # bounded, inside limits


def test_the_identify_example_tracks_better_with_the_identified_model(tmp_path):
    """examples/identify_then_track.py as it runs (10 s): the identified model's tail is below a tenth of the
    URDF model's on the same plant (measured: 1.2e-6 against 1.1e-4 rad; at 3 s, 1.6e-5 against 9.1e-5, the
    identified run's transient not yet over)."""
    out = runpy.run_path(str(ROOT / "examples" / "identify_then_track.py"))["main"](10.0, str(tmp_path / "id"))
    assert out["held_out"] < 1e-3 and out["identified"] < 0.1 * out["urdf"]
    assert (tmp_path / "id" / "identified.yaml").is_file()


def test_armature_margin_example_the_kinetic_term_costs_the_gid_its_margin():
    """examples/armature_margin.py, shortened (8 s, the last 3): at 3 x the armature case's rotor inertia the GID
    with (13)'s kinetic term leaves the track from a 0.071 rad start; without it, and computed torque, track; on the
    reference the GID tracks too (in this model the term costs the region of attraction)."""
    mod = runpy.run_path(str(ROOT / "examples" / "armature_margin.py"))
    track, laws = mod["track"], mod["LAWS"]
    off, t_off = track(laws["gid"], 3.0, duration=8.0, window=3.0)
    assert not np.isfinite(off) and t_off < 8.0
    for name in ("gid_no_kinetic", "computed_torque"):
        tail, _ = track(laws[name], 3.0, duration=8.0, window=3.0)
        assert tail < 1e-4, name
    on_ref, _ = track(laws["gid"], 3.0, duration=8.0, e0=(0.0, 0.0), window=3.0)
    assert on_ref < 1e-4
    nominal, _ = track(laws["gid"], 0.0, duration=8.0, window=3.0)
    assert nominal < 1e-5


def test_kinetic_term_example_runs_the_same_law_and_changes_it_with_no_kinetic(tmp_path):
    """examples/kinetic_term.py: without the flag its reference path is gid-sim's law (the same final error); with
    --no-kinetic the law differs."""
    import json
    import subprocess
    import sys

    args = ["--robot", "rp", "--config", "rp_sampled", "--set", "simulation.duration=0.5"]
    finals = {}
    for name, cmd in {
        "gid-sim": [sys.executable, "-m", "gid_pin.cli"],
        "reference": [sys.executable, str(ROOT / "examples" / "kinetic_term.py")],
        "no-kinetic": [sys.executable, str(ROOT / "examples" / "kinetic_term.py"), "--no-kinetic"],
    }.items():
        out = tmp_path / name
        subprocess.run([*cmd, *args, "--out", str(out)], check=True, capture_output=True, cwd=ROOT)
        summary = json.loads((out / "summary.json").read_text())
        assert summary["status"] != "diverged", name
        finals[name] = summary["final_error_norm"]
    assert abs(finals["reference"] - finals["gid-sim"]) <= 1e-9 * finals["gid-sim"]
    assert abs(finals["no-kinetic"] - finals["gid-sim"]) > 1e-3 * finals["gid-sim"]
