"""Docs stay honest: every config key documented, the site built without a warning, CI running the README's command."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from conftest import ROOT

from gid_pin.config.config import REFERENCE_KEYS, SCHEMA
from gid_pin.config.docs import KEYS, markdown_table, render
from gid_pin.control.controller import READINGS

README = (ROOT / "README.md").read_text()
#: the docs site's pages and the README: what a user reads
DOCS = README + "".join(p.read_text() for p in sorted((ROOT / "docs").glob("*.md")))


def test_every_config_key_has_its_line_in_the_generated_reference():
    """docs/config.md's table is generated from SCHEMA and config_reference.KEYS: each key described, no other."""
    keys = {f"{section}.{key}" for section, ks in SCHEMA.items() for key in ks}
    assert set(KEYS) == keys
    table = markdown_table()
    for key in keys:
        assert f"| `{key}` |" in table


def test_the_committed_config_reference_is_the_generated_one():
    """docs/config.md holds the table as generated (a reader on a forge sees it); drift fails here."""
    page = (ROOT / "docs" / "config.md").read_text()
    assert render(page) == page, "docs/config.md is stale: run python -m gid_pin.config.docs docs/config.md"
    assert markdown_table() in page


def test_the_docs_site_builds_without_a_warning(tmp_path):
    """zensical build --strict (the site's generator, from mkdocs.yml): a broken link, a missing page or a docstring
    mkdocstrings cannot collect aborts the build."""
    import shutil

    # Zensical builds into the config's own project (no --site-dir): the project is copied, the site lands in tmp_path
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    shutil.copy(ROOT / "mkdocs.yml", tmp_path / "mkdocs.yml")
    out = subprocess.run([sys.executable, "-m", "zensical", "build", "--strict", "-f", str(tmp_path / "mkdocs.yml")],
                         cwd=ROOT, capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 0, (out.stdout + out.stderr)[-3000:]
    config_page = (tmp_path / "site" / "config" / "index.html").read_text()
    assert "controller.watchdog_error_bound" in config_page  # the committed table is on the page
    assert "gid_pin.control.law.dsgi" in (tmp_path / "site" / "api" / "index.html").read_text()


def test_the_readme_is_short_and_links_into_the_docs():
    assert len(README.encode()) < 10_000
    for page in ("index", "config", "readings", "design", "robustness", "speed", "symbols", "api"):
        assert f"docs/{page}.md" in README, page


def test_every_reading_value_and_reference_type_is_documented():
    for option, values in READINGS.items():
        for v in values:
            assert re.search(rf"`{v}`|{option}: {v}", DOCS), f"{option}: {v}"
    for kind in REFERENCE_KEYS:
        assert f"`{kind}`" in DOCS


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "<!-- test-command -->" in README and "<!-- test-command -->" in ci
    block = README.split("<!-- test-command -->", 1)[1]
    cmd = re.search(r"```bash\n(.*?)\n```", block, re.S).group(1)
    assert "python3 -m venv" in cmd and "pytest" in cmd


def test_readme_quick_start_uses_the_shipped_files():
    assert "gid-sim --urdf urdf/rp.urdf --config configs/rp.yaml" in README
    assert (ROOT / "urdf" / "rp.urdf").is_file() and (ROOT / "configs" / "rp.yaml").is_file()


def test_the_documented_output_paths_are_the_programs():
    """Each output path the docs name as an example is what the function that makes it returns."""
    from gid_pin.cli.common import default_out
    from gid_pin.config.config import load_config
    from gid_pin.dynamics.robots import find_robot

    cases = [
        (default_out(load_config(ROOT / "configs" / "default.yaml"), str(find_robot("ur10").urdf)), "docs/index.md"),
        (default_out(load_config(ROOT / "configs" / "ur5.yaml"), str(find_robot("ur5").urdf), "_robustness"),
         "docs/robustness.md"),
        (default_out(load_config(ROOT / "configs" / "rp.yaml"), str(ROOT / "urdf" / "rp.urdf")), "README.md"),
    ]  # fmt: skip
    for path, page in cases:
        text = (ROOT / page).read_text()
        assert f"`{path}`" in text or f"{path}/trajectory.csv" in text, (path, page)
    assert [str(p) for p, _ in cases] == ["runs/default-ur10_robot", "runs/ur5-ur5_robot_robustness", "runs/rp"]


@pytest.mark.parametrize("page", ["index.md", "task_space.md"])
def test_the_documented_first_examples_print_what_the_page_says(page, tmp_path):
    """Each ``<!-- doc-example: prints "A" then "B" -->`` block runs as it is and prints those lines (the CLI's
    numbers for the same arm, said beside the block)."""
    text = (ROOT / "docs" / page).read_text()
    blocks = re.findall(r'<!-- doc-example: prints (.*?) -->\n```python\n(.*?)```', text, re.S)
    assert blocks, f"docs/{page} has no doc-example"
    for expected, code in blocks:
        lines = re.findall(r'"([^"]*)"', expected)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
        assert out.returncode == 0, out.stderr[-2000:]
        assert out.stdout.split("\n")[: len(lines)] == lines, out.stdout
