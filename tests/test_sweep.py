"""The sweep: classification of real runs, and a parallel sweep equals the same specs run serially."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import RP_CONFIG, RP_URDF

from gid_pin.cli import main
from gid_pin.studies.sweep import LocalPoolExecutor, SerialExecutor, make_specs, run_spec, run_sweep, summarize


def specs(**kw):
    args = dict(urdf=str(RP_URDF), config=str(RP_CONFIG), n=2, radii=[0.2, 0.6], samples=2, horizon=0.2)
    args.update(kw)
    return make_specs(**args)


def test_specs_are_deterministic_and_on_the_shells():
    a, b = specs(seed=3), specs(seed=3)
    assert a == b and specs(seed=4) != a
    for s in a:
        assert np.linalg.norm(s.direction) == pytest.approx(1.0)
    assert [s.radius for s in a] == [0.2, 0.2, 0.6, 0.6]


def test_parallel_sweep_equals_serial_sweep():
    batch = specs(position_offset=0.05, mass_perturbation=0.1)
    parallel = run_sweep(batch, LocalPoolExecutor(jobs=2))
    serial = run_sweep(batch, SerialExecutor())
    assert parallel.outcomes == serial.outcomes
    assert parallel.fractions == serial.fractions


def test_classification_of_real_runs():
    base = specs(samples=1, radii=[0.5])[0]
    from dataclasses import replace

    assert run_spec(replace(base, tol=100.0)).classification == "converged"
    assert run_spec(replace(base, tol=1e-9)).classification == "not_converged"
    diverging = replace(base, overrides=("simulation.divergence_threshold=1.0",), horizon=2.0)
    out = run_spec(diverging)
    assert out.classification == "diverged" and "runaway" in out.message


def test_summary_largest_all_converged_radius():
    from gid_pin.studies.sweep import RunOutcome

    def o(r, c):
        return RunOutcome(0, r, c, 0.0, 1.0)

    res = summarize([o(0.1, "converged"), o(0.1, "converged"), o(0.5, "converged"), o(0.5, "diverged"),
                     o(1.0, "converged")])  # fmt: skip
    assert res.radii == [0.1, 0.5, 1.0]
    assert res.fractions["converged"] == [1.0, 0.5, 1.0]
    assert res.largest_all_converged_radius == 0.1  # the first shell with a failure ends the run of successes


def test_sweep_and_design_commands_write_their_files(tmp_path, capsys):
    out = tmp_path / "out"
    base = ["--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--out", str(out)]
    assert main(["design", *base]) == 0
    design = json.loads((out / "design.json").read_text())
    for key in ("roots", "overdamped", "gamma_min", "gamma_ok", "inf_lambda_M", "Q_threshold", "Q_ok",
                "e_u0_norm", "e_u_gamma_norm", "in_domain", "sup_sigma"):  # fmt: skip
        assert key in design
    assert main(["sweep", *base, "--radii", "0.3", "--samples", "2", "--horizon", "0.1", "--serial"]) == 0
    sweep = json.loads((out / "sweep.json").read_text())
    assert sweep["radii"] == [0.3] and len(sweep["outcomes"]) == 2
    assert sweep["analytic_e_u_gamma"] == pytest.approx(design["e_u_gamma_norm"])
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "step 4" in printed and "largest radius" in printed


def test_underdamped_servo_constraint_is_warned(tmp_path, capsys):
    assert main(["design", "--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--out", str(tmp_path),
                 "--set", "controller.a1=1"]) == 0  # fmt: skip
    assert "WARNING: not overdamped" in capsys.readouterr().out


def test_bad_radii_is_a_clear_error(tmp_path, capsys):
    assert main(["sweep", "--urdf", str(RP_URDF), "--config", str(RP_CONFIG), "--radii", "a,b"]) == 2
    assert "--radii: expected comma-separated numbers" in capsys.readouterr().err
