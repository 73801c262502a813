"""Inverse kinematics of a frame's position (gid_pin/dynamics/ik.py): reached within tolerance, inside the limits, near
the seed for a redundant arm, and a clear error out of reach."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0

from gid_pin.dynamics.frames import frame_id, frame_position
from gid_pin.dynamics.ik import inverse_kinematics
from gid_pin.errors import GIDError


def test_a_reachable_point_is_reached_inside_the_limits_near_the_seed(panda):
    fid = frame_id(panda, PANDA_FRAME)
    x0 = frame_position(panda, fid, panda.configuration(PANDA_X0))
    target = x0 + np.array([0.05, -0.08, 0.1])
    q = inverse_kinematics(panda, fid, target, np.array(PANDA_X0))
    assert np.linalg.norm(frame_position(panda, fid, q) - target) <= 1e-9
    lo, hi = panda.position_bounds()
    x = panda.coordinates(q)
    assert np.all(x >= lo) and np.all(x <= hi)
    # of the 4-dimensional family of solutions, one near the seed: a 14 cm move takes well under a radian
    assert np.linalg.norm(x - np.array(PANDA_X0)) < 0.6


def test_the_ur5s_tool_reaches_a_point_of_its_own_workspace():
    """The target is the tool's position at another configuration, so it is reachable by construction."""
    import gid_pin as gp
    from gid_pin.dynamics.model import load_urdf

    ur5 = load_urdf(gp.find_robot("ur5").urdf)
    fid = frame_id(ur5, "tool0")
    target = frame_position(ur5, fid, ur5.configuration([0.3, -1.2, 1.3, -1.4, -1.5, 0.2]))
    q = inverse_kinematics(ur5, fid, target, np.array([0.1, -1.0, 1.5, -1.5, -1.5, 0.1]))
    assert np.linalg.norm(frame_position(ur5, fid, q) - target) <= 1e-9


def test_a_point_out_of_reach_names_the_frame_and_how_far_it_stayed(panda):
    fid = frame_id(panda, PANDA_FRAME)
    with pytest.raises(GIDError, match=r"frame 'panda_hand' stays \d\.\d+ m from \[2\.5, 0\.0, 0\.5\] \[m\] after 500 "
                       r"iterations .*give initial\.q"):  # fmt: skip
        inverse_kinematics(panda, fid, np.array([2.5, 0.0, 0.5]), np.array(PANDA_X0))
