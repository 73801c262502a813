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


def test_the_loop_benchmark_prints_a_row_per_shipped_sampled_config(capsys):
    main = runpy.run_path(str(ROOT / "benchmarks" / "bench_loop.py"))["main"]
    assert main(["--duration", "0.05", "--repeat", "1"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| ") and "[s]" not in line]
    assert [r.split("|")[1].strip() for r in rows] == ["rp_sampled", "ur5", "panda", "panda_task", "ur5_task"]
    assert all(r.split("|")[3].strip() == "compiled" for r in rows[:3])  # the joint-space default's fast path


def test_the_identify_benchmark_prints_each_step(capsys):
    main = runpy.run_path(str(ROOT / "benchmarks" / "bench_identify.py"))["main"]
    assert main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "ur5 (6 joints), 4 s excitation" in out
    assert all(s in out for s in ("build (draws, self-collision check)", "excitation's run", "fit, inertial=none",
                                  "fit, inertial=base"))  # fmt: skip
