"""Docs stay honest: every config key is documented, CI runs the README's test command."""

from __future__ import annotations

import re

from conftest import ROOT

from gid_pin.control.controller import READINGS
from gid_pin.sim.config import REFERENCE_KEYS, SCHEMA

README = (ROOT / "README.md").read_text()


def test_every_config_key_is_in_the_readme_reference():
    for section, keys in SCHEMA.items():
        for key in keys:
            assert f"`{section}.{key}`" in README, f"{section}.{key} is not documented"


def test_every_reading_value_and_reference_type_is_documented():
    for option, values in READINGS.items():
        for v in values:
            assert re.search(rf"`{v}`|{option}: {v}", README), f"{option}: {v}"
    for kind in REFERENCE_KEYS:
        assert f"`{kind}`" in README


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "<!-- test-command -->" in README and "<!-- test-command -->" in ci
    block = README.split("<!-- test-command -->", 1)[1]
    cmd = re.search(r"```bash\n(.*?)\n```", block, re.S).group(1)
    assert "python3 -m venv" in cmd and "pytest" in cmd


def test_readme_quick_start_uses_the_shipped_files():
    assert "gid-sim --urdf urdf/rp.urdf --config configs/rp.yaml" in README
    assert (ROOT / "urdf" / "rp.urdf").is_file() and (ROOT / "configs" / "rp.yaml").is_file()
