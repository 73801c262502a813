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
    write_run(res, tmp_path, tolerance=10.0)  # the fake run is on track within 10
    header, data = read_trajectory(tmp_path / "trajectory.csv")
    assert header == trajectory_header(["a", "b"])
    np.testing.assert_array_equal(data[:, header.index("F[b]")], res.F[:, 1])
    np.testing.assert_array_equal(data[:, header.index("q[a]")], res.q[:, 0])
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "ok"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json", "trajectory.csv"]  # no temporary left


def test_the_verdict_judges_the_tail_against_the_tolerance():
    """A finished run is on track where its tail's largest |e_q| is within the tolerance; past it the summary's
    status is off-track, naming the worst joint; a run that did not finish is never within."""
    from gid_pin.sim.result import judge

    res = fake_result()  # |e_q| = 5, 1, 0.5 at t = 0, 0.5, 1: the tail (the last half) holds 1 and 0.5
    v = judge(res, 1.5)
    assert v.within and v.tail_max == pytest.approx(1.0) and v.window == pytest.approx(0.5) and v.worst == "b"
    assert summary(res, tolerance=1.5)["status"] == "ok"
    s = summary(res, tolerance=0.6)
    assert s["status"] == "off-track" and s["verdict"]["within"] is False and "worst: b" in s["message"]
    res.status = "diverged"
    assert not judge(res, 10.0).within and summary(res, tolerance=10.0)["status"] == "diverged"


def test_a_run_that_stopped_before_its_first_record_has_empty_arrays():
    """A controller that fails at the first tick (a model with NaN in it) logs no record: the result is empty arrays
    of the joint part, not a KeyError of the part it never started."""
    from conftest import RP_URDF

    from gid_pin.dynamics.model import load_urdf
    from gid_pin.sim.result import Log

    robot = load_urdf(RP_URDF)
    res = Log(robot).result("diverged", "the controller refused at t = 0 s", 0, 0.0)
    assert res.status == "diverged" and res.q.shape == (0, 2) and res.u_r.shape == (0, 2) and res.t.shape == (0,)
