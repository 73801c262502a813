"""The speed benchmark runs (its smoke version, seconds): it prints its tables. No timing is asserted."""

from __future__ import annotations

import runpy

from conftest import ROOT


def test_benchmark_smoke_run_prints_the_tables(capsys):
    main = runpy.run_path(str(ROOT / "benchmarks" / "bench_step.py"))["main"]
    assert main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "BLAS 1 thread" in out and "pinocchio" in out
    rows = [line for line in out.splitlines() if line.startswith("| rp |") or line.startswith("| chain2 |")]
    assert len(rows) == 2 and all(len(r.split("|")) == 19 for r in rows)  # 17 columns
    assert "| 7 |" in out  # the gain table
