"""rundir: a run directory staged beside its target and swapped in by one rename."""

from __future__ import annotations

import json

import pytest

from gid_pin.cli.rundir import RunDir, WriteError
from gid_pin.errors import GIDError


def files(d):
    return {p.name: p.read_text() for p in d.iterdir()} if d.exists() else {}


def test_a_new_run_appears_whole(tmp_path):
    target = tmp_path / "runs" / "rp"
    with RunDir(target) as rd:
        rd.file("summary.json").write_text("{}")
        rd.file("trajectory.csv").write_text("t\n")
        assert not target.exists()  # nothing is visible before the commit
        rd.commit()
    assert files(target) == {"summary.json": "{}", "trajectory.csv": "t\n"}
    assert [p.name for p in target.parent.iterdir()] == ["rp"]


def test_a_replaced_run_keeps_the_directorys_other_files(tmp_path):
    target = tmp_path / "rp"
    target.mkdir()
    (target / "summary.json").write_text("old")
    (target / "design.json").write_text("design")
    with RunDir(target) as rd:
        rd.file("summary.json").write_text("new")
        rd.commit()
    assert files(target) == {"summary.json": "new", "design.json": "design"}
    assert [p.name for p in tmp_path.iterdir()] == ["rp"]  # the old run is gone, no staging left


def test_a_failure_before_the_commit_leaves_the_previous_run(tmp_path):
    target = tmp_path / "rp"
    target.mkdir()
    (target / "summary.json").write_text("old")
    with pytest.raises(KeyboardInterrupt), RunDir(target) as rd:
        rd.file("summary.json").write_text("half")
        raise KeyboardInterrupt
    assert files(target) == {"summary.json": "old"}
    assert [p.name for p in tmp_path.iterdir()] == ["rp"]


def test_a_run_of_another_robot_is_refused_unless_forced(tmp_path):
    target = tmp_path / "rp"
    target.mkdir()
    (target / "summary.json").write_text(json.dumps({"urdf": "/a/ur10.urdf", "config": "/c/default.yaml"}))
    owner = {"urdf": "/a/z1.urdf", "config": "/c/default.yaml"}
    with pytest.raises(GIDError, match=r"holds a run of another urdf \(ur10.urdf\); pass --force"):
        RunDir(target, owner).check()
    RunDir(target, owner, force=True).check()
    RunDir(target, {"urdf": "/a/ur10.urdf", "config": "/c/default.yaml"}).check()


def test_a_target_that_is_a_file_or_unwritable(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(GIDError, match="expected a directory, got an existing file"):
        RunDir(f).check()
    with pytest.raises(GIDError, match="is a file, not a directory"):
        RunDir(f / "sub").check()
    with pytest.raises(WriteError, match="cannot write /proc/gid_pin_rundir"):
        with RunDir("/proc/gid_pin_rundir"):
            pass


def test_files_the_previous_run_wrote_and_this_one_does_not_are_not_carried_over(tmp_path):
    """A directory is one run: the old run's plots (listed in its summary, or this command's own names) go with it;
    a file gid-sim never writes stays."""
    target = tmp_path / "rp"
    target.mkdir()
    (target / "summary.json").write_text(json.dumps({"files": ["summary.json", "play.html", "../escape"]}))
    for name in ("forces.png", "play.html", "notes.txt", "design.json"):
        (target / name).write_text(name)
    with RunDir(target, own=("summary.json", "forces.png")) as rd:
        rd.file("summary.json").write_text("{}")
        rd.commit()
    assert files(target) == {"summary.json": "{}", "notes.txt": "notes.txt", "design.json": "design.json"}
    assert rd.committed


def test_the_old_run_is_removed_in_the_commit_itself(tmp_path):
    """After commit() nothing of the old run is left beside the new one, before the context is left."""
    target = tmp_path / "rp"
    target.mkdir()
    (target / "summary.json").write_text("old")
    with RunDir(target) as rd:
        rd.file("summary.json").write_text("new")
        rd.commit()
        assert sorted(p.name for p in tmp_path.iterdir()) == ["rp"]
