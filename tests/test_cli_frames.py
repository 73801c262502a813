"""``gid-sim frames``: the links a task may track, with their Jacobian ranks."""

from __future__ import annotations

from conftest import RP_URDF

from gid_pin.cli import main


def _table(out: str) -> dict[str, tuple[str, int, int]]:
    rows = {}
    for line in out.splitlines()[1:]:
        link, joint, rank, best = line.split()
        rows[link] = (joint, int(rank), int(best))
    return rows


def test_rp_arm_lists_its_two_links_and_no_rank_3(capsys):
    assert main(["frames", "--urdf", str(RP_URDF)]) == 0
    rows = _table(capsys.readouterr().out)
    assert set(rows) == {"arm1", "arm2"}  # the base does not move
    assert rows["arm2"][0] == "d" and max(best for _, _, best in rows.values()) <= 2  # a planar arm


def test_ur5_tool_is_trackable_and_its_shoulder_is_not(capsys):
    assert main(["frames", "--robot", "ur5"]) == 0
    rows = _table(capsys.readouterr().out)
    assert rows["tool0"][2] == 3 and rows["shoulder_link"][2] == 0
    assert "base_link" not in rows and "world" not in rows
    # the best rank over poses is never below the rank at the neutral pose
    assert all(best >= rank for _, rank, best in rows.values())


def test_panda_needs_its_config_for_the_mimic_fingers(capsys):
    assert main(["frames", "--robot", "panda"]) == 2
    err = capsys.readouterr().err.strip()
    assert "mimics 'panda_finger_joint1'" in err and "\n" not in err
    assert main(["frames", "--robot", "panda", "--config", "panda"]) == 0
    rows = _table(capsys.readouterr().out)
    assert rows["panda_link7"][2] == 3
    assert rows["panda_leftfinger"][0] == "panda_joint7"  # a locked finger rides on the last joint


def test_robots_says_warnings_after_the_table(capsys):
    assert main(["robots"]) == 0
    lines = capsys.readouterr().out.splitlines()
    row = next(i for i, line in enumerate(lines) if line.startswith("tiago "))
    assert "loads (2 warning(s) below)" in lines[row]
    warned = [i for i, line in enumerate(lines) if line.startswith("warning: tiago: link 'base_antenna_left_link'")]
    last_row = max(i for i, line in enumerate(lines) if line.endswith(" loads") or "loads (" in line)
    assert warned and min(warned) > last_row  # not inside the table
