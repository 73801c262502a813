"""One frame's kinematics (gid_pin/dynamics/frames.py): x, J u and J_dot u against finite differences, and a clear
error for an unknown frame."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.dynamics.frames import frame_id, frame_state
from gid_pin.errors import ParameterError


@pytest.fixture(scope="module")
def panda():
    return load_model(gp.find_robot("panda").urdf, load_config(ROOT / "configs" / "panda.yaml"))


def _state(robot, seed):
    rng = np.random.default_rng(seed)
    lo, hi = robot.position_bounds()
    x = rng.uniform(np.maximum(lo, -2.5) + 0.2, np.minimum(hi, 2.5) - 0.2)
    return robot.configuration(x), rng.normal(0.0, 0.5, robot.nv), None


def test_the_frame_drift_is_the_origins_acceleration_at_rest_joints(panda):
    """J_dot u: the second derivative of x(q + u t) in t (u_dot = 0), by central differences."""
    robot = panda
    fid = frame_id(robot, "panda_hand")
    q, u, _ = _state(robot, 3)
    h = 1e-4
    xs = [frame_state(robot, fid, robot.integrate(q, s * u), u).x for s in (-h, 0.0, h)]
    fs = frame_state(robot, fid, q, u)
    np.testing.assert_allclose(fs.drift, (xs[2] - 2 * xs[1] + xs[0]) / h**2, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(fs.x_dot, (xs[2] - xs[0]) / (2 * h), rtol=1e-7, atol=1e-9)


def test_an_unknown_frame_names_the_links():
    robot = gp.load_urdf(ROOT / "urdf" / "rp.urdf")
    with pytest.raises(ParameterError, match=r"task.frame: expected a link of .*rp.urdf .*got 'nowhere'"):
        frame_id(robot, "nowhere")
