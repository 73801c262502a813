"""Run outputs: column order, summary values from the logged arrays, whole files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gid_pin.sim.output import read_trajectory, summary, trajectory_header, write_run
from gid_pin.sim.result import SimulationResult


def fake_result():
    t = np.array([0.0, 0.5, 1.0])
    z = np.zeros((3, 2))
    e_q = np.array([[3.0, 4.0], [0.0, 1.0], [0.0, 0.5]])
    q_r = np.ones((3, 2))
    F = np.array([[1.0, -7.0], [2.0, 3.0], [-5.0, 0.0]])
    u = np.array([[0.0, 0.0], [0.0, 0.0], [0.3, 0.4]])
    return SimulationResult(
        "ok", "", ["a", "b"], t, q_r + e_q, u, z, q_r, z, F, e_q, (e_q**2).sum(1), z[:, 0], z[:, 1] + 1, 2, 0.1
    )


def test_header_order():
    assert trajectory_header(["a"]) == [
        "t",
        "q[a]",
        "u[a]",
        "u_r[a]",
        "q_r[a]",
        "qd_r[a]",
        "F[a]",
        "phi",
        "e_u_norm",
        "realisation",
    ]


def test_summary_values():
    s = summary(fake_result())
    assert s["final_error_norm"] == pytest.approx(0.5)
    assert s["final_velocity_error_norm"] == pytest.approx(0.5)
    assert s["rms_error"] == pytest.approx(np.sqrt((25 + 1 + 0.25) / 3))
    assert s["max_abs_force"] == {"a": 5.0, "b": 7.0}


def test_write_run_round_trip(tmp_path):
    res = fake_result()
    write_run(res, tmp_path)
    header, data = read_trajectory(tmp_path / "trajectory.csv")
    assert header == trajectory_header(["a", "b"])
    np.testing.assert_array_equal(data[:, header.index("F[b]")], res.F[:, 1])
    np.testing.assert_array_equal(data[:, header.index("q[a]")], res.q[:, 0])
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "ok"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json", "trajectory.csv"]  # no temporary left
