"""The shipped files (gid_pin.shipped): the paper's arm and the configs by name, from any directory."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.errors import ConfigError
from gid_pin.shipped import config_path, shipped_urdf, urdf_names


def test_a_checkout_ships_its_own_urdf_and_configs():
    """In a source checkout the shipped files are the repository's (a wheel carries a copy under gid_pin/data)."""
    assert gp.examples_dir() == ROOT
    assert gp.config_names() == ["default", "fr3", "fr3_task", "fr3_waypoints", "panda", "panda_task", "rp",
                                 "rp_sampled", "ur5", "ur5_task"]
    assert urdf_names() == ["rp"] and shipped_urdf("rp") == ROOT / "urdf" / "rp.urdf"
    assert shipped_urdf("panda") is None  # example-robot-data's, not shipped


def test_config_path_resolves_bare_names_and_leaves_paths_alone(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert config_path("rp") == str(ROOT / "configs" / "rp.yaml")
    assert config_path("configs/rp.yaml") == "configs/rp.yaml"  # a path: the loader checks it
    assert config_path("mine.yaml") == "mine.yaml"
    (tmp_path / "ur5").mkdir()  # a run's output directory of that name: not a config
    assert config_path("ur5") == str(ROOT / "configs" / "ur5.yaml")
    (tmp_path / "rp").write_text("simulation: {duration: 1}\n")
    assert config_path("rp") == "rp"  # a file by that name here wins
    with pytest.raises(ConfigError, match=r"'nosuch': expected an existing YAML file or a shipped config \(default, "
                       r"fr3, fr3_task, fr3_waypoints, panda, panda_task, rp, rp_sampled, ur5, "
                       r"ur5_task\)"):  # fmt: skip
        config_path("nosuch")


def test_gid_sim_runs_the_paper_example_by_name_from_another_directory(tmp_path):
    out = subprocess.run([sys.executable, "-m", "gid_pin.cli", "--robot", "rp", "--config", "rp", "--set",
                          "simulation.duration=0.5"], cwd=tmp_path, capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "runs" / "rp" / "summary.json").is_file()
    bad = subprocess.run([sys.executable, "-m", "gid_pin.cli", "--robot", "rp", "--config", "nosuch"], cwd=tmp_path,
                         capture_output=True, text=True)  # fmt: skip
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "shipped config" in bad.stderr


@pytest.mark.parametrize("page, form", [("docs/index.md", "`{}`"), ("docs/development.md", "`{}.yaml`")])
def test_the_pages_that_list_the_shipped_configs_list_them_all(page, form):
    """docs/index.md and docs/development.md name every shipped config (they listed an old subset)."""
    text = (ROOT / page).read_text()
    missing = [n for n in gp.config_names() if form.format(n) not in text]
    assert not missing, f"{page} does not name {missing}"
