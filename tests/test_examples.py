"""The examples run as they are (shortened)."""

from __future__ import annotations

import runpy

from conftest import ROOT


def test_panda_example_runs_and_reduces_the_error():
    mod = runpy.run_path(str(ROOT / "examples" / "panda_quintic.py"))
    res = mod["main"](duration=0.5)
    assert res.status == "ok"
    assert res.e_q_norm[-1] < res.e_q_norm[0]
    assert len(res.joint_names) == 7


def test_readme_library_snippet_runs():
    block = (ROOT / "README.md").read_text().split("## Library use", 1)[1]
    code = block.split("```python\n", 1)[1].split("```", 1)[0]
    code = code.replace("duration=5.0", "duration=0.05").replace('"urdf/rp.urdf"', repr(str(ROOT / "urdf" / "rp.urdf")))
    exec(compile(code, "README.md", "exec"), {})  # the README's own code, not config data
