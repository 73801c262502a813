"""inputs.InputFiles: a run's files as bytes, written once per machine under their digest."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import RP_CONFIG, RP_URDF

from gid_pin.errors import GIDError
from gid_pin.studies.inputs import InputFiles


def test_the_files_are_written_once_and_read_back_byte_for_byte(tmp_path):
    files = InputFiles.read(RP_URDF, RP_CONFIG)
    urdf, config, extra = files.materialise(tmp_path)
    assert open(urdf, "rb").read() == RP_URDF.read_bytes() and open(config, "rb").read() == RP_CONFIG.read_bytes()
    assert extra == []
    assert files.materialise(tmp_path) == (urdf, config, extra)  # the same directory, not a second copy
    assert [p.name for p in tmp_path.iterdir()] == [files.digest]


def test_the_digest_changes_with_any_byte(tmp_path):
    cfg = tmp_path / "rp.yaml"
    cfg.write_text(RP_CONFIG.read_text() + "\n# one more line\n")
    assert InputFiles.read(RP_URDF, cfg).digest != InputFiles.read(RP_URDF, RP_CONFIG).digest


def test_a_plant_urdf_travels_and_the_config_is_pointed_at_its_copy(tmp_path):
    files = InputFiles.read(RP_URDF, RP_CONFIG, RP_URDF)
    urdf, config, extra = files.materialise(tmp_path / "w")
    assert extra == [f"robot.plant_urdf={tmp_path / 'w' / files.digest / 'plant' / 'rp.urdf'}"]


def test_a_missing_file_is_one_line():
    with pytest.raises(GIDError, match="nope.yaml: cannot be read"):
        InputFiles.read(RP_URDF, "nope.yaml")


def test_a_text_is_written_once_under_its_hash(tmp_path):
    from gid_pin.studies.inputs import materialise_text

    a = materialise_text("identified.yaml", "joints: {}\n", tmp_path)
    assert Path(a).name == "identified.yaml" and Path(a).read_text() == "joints: {}\n"
    mtime = Path(a).stat().st_mtime_ns
    assert materialise_text("identified.yaml", "joints: {}\n", tmp_path) == a and Path(a).stat().st_mtime_ns == mtime
    b = materialise_text("identified.yaml", "joints: {j: {}}\n", tmp_path)
    assert b != a and Path(b).read_text() == "joints: {j: {}}\n" and Path(a).read_text() == "joints: {}\n"
    assert not [p for p in tmp_path.rglob(".*")]  # no temporary file left
