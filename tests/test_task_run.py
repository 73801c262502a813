"""``gid-sim --config TASK_CONFIG``: the files of a task run, the path in the HTML playback, errors of a task config."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from gid_pin.cli import main
from gid_pin.viz.plots import TASK_PLOT_FILES

PANDA_TASK = ROOT / "configs" / "panda_task.yaml"
#: the path's points (PATH_COLOUR), as the browser draws them
MAGENTA = (217, 25, 191)


@pytest.fixture(scope="module")
def panda_task_run(tmp_path_factory):
    """What the issue's Done-when types, 4 s of it: gid-sim --robot panda --config configs/panda_task.yaml --html."""
    out = tmp_path_factory.mktemp("task") / "run"
    argv = ["--robot", "panda", "--config", str(PANDA_TASK), "--out", str(out), "--html", str(out / "play.html"),
            "--set", "simulation.duration=4"]  # fmt: skip
    assert main(argv) == 0
    return out


def test_a_task_run_writes_x_and_x_r_beside_q_and_names_the_frame(panda_task_run, capsys):
    out = panda_task_run
    with open(out / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    for col in ("t", "q[panda_joint1]", "F[panda_joint7]", "x[0]", "x[1]", "x[2]", "x_r[0]", "x_r[1]", "x_r[2]",
                "phi", "e_x_norm", "margin", "manipulability", "objective[posture]", "objective[joint_limits]"):
        assert col in head, col
    data = np.array(rows[1:], dtype=float)
    x, x_r = data[:, [head.index(f"x[{i}]") for i in range(3)]], data[:, [head.index(f"x_r[{i}]") for i in range(3)]]
    np.testing.assert_allclose(np.linalg.norm(x - x_r, axis=1), data[:, head.index("e_x_norm")], atol=1e-15)
    assert np.linalg.norm(x[0] - x_r[0]) == pytest.approx(0.05, abs=1e-9)  # the start 5 cm off the path
    summ = json.loads((out / "summary.json").read_text())
    assert summ["status"] == "ok" and summ["frame"] == "panda_hand" and summ["controller"] == "gid"
    assert summ["tail_max_task_error_norm"] < 5e-4
    for name in TASK_PLOT_FILES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert sorted(summ["files"]) == sorted(["trajectory.csv", "summary.json", *TASK_PLOT_FILES, "play.html"])


def test_the_html_playback_draws_the_path_in_chromium(panda_task_run, tmp_path):
    """The target path's points are drawn (magenta: measured 1.5e-4 of the frame), beside the arm."""
    from browser import Page, colour_fraction, require_chromium

    require_chromium()
    with Page((panda_task_run / "play.html").as_uri()) as page:
        shot = page.screenshot_until(lambda s: colour_fraction(s, MAGENTA) > 5e-5, "the path", tmp_path / "task.png")
    assert colour_fraction(shot, MAGENTA) > 5e-5
    assert colour_fraction(shot, (235, 235, 235), tol=20) > 1e-3  # the Panda's white links


def test_a_joint_space_playback_draws_no_path(tmp_path):
    """The control: the same colour is absent from the RP arm's playback."""
    from browser import Page, colour_fraction, require_chromium
    from conftest import RP_CONFIG, RP_URDF

    require_chromium()
    path = tmp_path / "rp.html"
    assert main(["--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--html", str(path), "--out", str(tmp_path / "r"),
                 "--set", "simulation.duration=1", "--no-plots", "--quiet"]) == 0  # fmt: skip
    with Page(path.as_uri()) as page:
        shot = page.screenshot_until(lambda s: colour_fraction(s, (38, 89, 217)) > 2e-3, "the arm")
    assert colour_fraction(shot, MAGENTA) == 0.0


def test_a_bad_task_config_is_exit_2_one_line_and_nothing_written(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(PANDA_TASK.read_text().replace("frame: panda_hand", "frame: panda_hnd"))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "gid_pin.cli", "--robot", "panda", "--config", str(cfg), "--out",
                           str(out)], capture_output=True, text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert f"{cfg}: task.frame: expected a link of" in proc.stderr and "got 'panda_hnd'" in proc.stderr
    assert not out.exists()


def test_gid_sim_view_replays_a_task_run_with_its_path(panda_task_run, tmp_path, capsys):
    """gid-sim view RUN_DIR --html on a task run: its x_r is drawn (no joint reference to ghost); a non-finite x_r
    in the file is refused in one line."""
    from browser import Page, colour_fraction, require_chromium

    html = tmp_path / "again.html"
    assert main(["view", str(panda_task_run), "--html", str(html)]) == 0
    require_chromium()
    with Page(html.as_uri()) as page:
        page.screenshot_until(lambda s: colour_fraction(s, MAGENTA) > 5e-5, "the path")
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(panda_task_run, bad)
    lines = (bad / "trajectory.csv").read_text().splitlines()
    head = lines[0].split(",")
    row = lines[5].split(",")
    row[head.index("x_r[1]")] = "nan"
    lines[5] = ",".join(row)
    (bad / "trajectory.csv").write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["view", str(bad), "--html", str(tmp_path / "bad.html")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "trajectory.csv: expected finite q, x, x_r and increasing times t" in err, err
    assert not (tmp_path / "bad.html").exists()


def test_a_pose_task_run_logs_its_orientation_error(tmp_path, capsys):
    out = tmp_path / "pose"
    assert main(["--robot", "panda", "--config", str(PANDA_TASK), "--out", str(out), "--no-plots", "--set",
                 "task.kind=pose", "--set", "simulation.duration=1"]) == 0  # fmt: skip
    assert "max |e_o|" in capsys.readouterr().out
    with open(out / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    col = rows[0].index("orientation_error")
    e_o = np.array([float(r[col]) for r in rows[1:]])
    assert e_o[0] < 1e-12 and np.all(np.isfinite(e_o))  # held from the start
    summ = json.loads((out / "summary.json").read_text())
    assert summ["tail_max_orientation_error"] == pytest.approx(np.max(e_o[len(e_o) // 2 :]), rel=0.1)


@pytest.mark.parametrize("command", ["design", "sweep"])
def test_design_and_sweep_of_a_task_config_are_a_one_line_error(tmp_path, capsys, command):
    assert main([command, "--robot", "panda", "--config", str(PANDA_TASK), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"gid-sim {command} studies the joint-space law" in err, err
    assert not (tmp_path / "o").exists()
