"""gid-sim franka (gid_pin/sim/plants/franka_check.py) against franky-sim: the link check's figures account for
every period, the robot's model is set beside the URDF's (franky-sim's gravity a stand-in of zeros, said so), the
gripper homes, moves and grasps; bad arguments and a silent host are one line."""

from __future__ import annotations

import json

import pytest
from test_franka import _own_scheduling, franky  # noqa: F401 - fixtures

from gid_pin.cli import main


def test_the_link_check_accounts_for_every_period_and_sets_the_model_beside_the_urdfs(franky, capsys):  # noqa: F811
    assert main(["franka", "check", "--host", franky, "--duration", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    link, model = out["link"], out["model"]
    assert link["ticks"] + link["lost_ticks"] == pytest.approx(1000, abs=2) and link["lost_share"] < 0.1
    assert 0 < link["compute_time_s"]["p50"] <= link["compute_time_s"]["p99"] <= link["compute_time_s"]["max"]
    assert "brought to rest" in link["stop"]
    assert model["g"]["robot_all_zero"]  # franky-sim's Model: gravity zeros (measured), and the check says so
    assert model["M"]["max_abs_difference"] > 0 and model["M"]["relative"] < 1.0  # its M is the arm's, not ours


def test_the_gripper_homes_moves_and_grasps(franky, capsys):  # noqa: F811
    for action, expected in ((["home"], "home: done"), (["move", "--width", "0.02"], "move: done"),
                             (["grasp", "--width", "0.0", "--force", "30"], "grasped: True")):  # fmt: skip
        assert main(["franka", "gripper", "--host", franky, *action]) == 0
        assert expected in capsys.readouterr().out


@pytest.mark.parametrize("argv, match", [
    (["franka", "gripper", "--host", "127.0.0.1", "move"], "--width: expected 0 to 0.2, got None"),
    (["franka", "gripper", "--host", "127.0.0.1", "move", "--width", "0.5"], "--width: expected 0 to 0.2"),
    (["franka", "check", "--host", "127.0.0.1", "--duration", "-1"], "--duration: expected 0 to 600 s"),
])  # fmt: skip
def test_bad_arguments_are_one_line(capsys, argv, match):
    pytest.importorskip("pylibfranka")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1
