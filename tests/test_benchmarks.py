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
    main_rows = [r for r in rows if len(r.split("|")) == 19]  # the table of 17 columns
    comp_rows = [r for r in rows if len(r.split("|")) == 7]  # step() with and without the compensation
    assert len(main_rows) == 2 and len(comp_rows) == 2 and len(rows) == 4
    assert "| 7 |" in out  # the gain table
