"""Self-collision along a trajectory (gid_pin/dynamics/collision.py): the FR3's hand touches its base at a pose an
optimised excitation reached (fr3.xml's contact there put 37 N m into joint 4's torque), not at its start; the
excitation passes over a draw that makes the UR5 touch itself; a URDF without collision geometry is not checked,
and says so."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import gid_pin as gp
from gid_pin.config.config import load_config, load_model
from gid_pin.config.reference import reference
from gid_pin.dynamics.collision import SelfCollision
from gid_pin.reference.excitation import excitation, grid_of

#: a pose an optimised excitation of the FR3 went through (t = 3.47 s): the hand against fr3_link0
HAND_ON_BASE = [1.05, 1.104, -0.438, -2.69, 1.615, 2.412, 1.238]


def _robot(name, config):
    cfg = load_config(ROOT / "configs" / f"{config}.yaml", ["simulation.duration=30"])
    return cfg, load_model(gp.find_robot(name).urdf, cfg)


def test_the_fr3s_hand_on_its_base_is_a_collision_and_its_start_is_not():
    cfg, robot = _robot("fr3", "fr3")
    start = np.asarray(cfg.data["initial"]["q"], dtype=float)
    check = SelfCollision(robot, start)
    assert check.pairs == 75  # 17 geometries; none on the same or adjacent joints, none touching at the start
    hit = check.first(np.array([start, HAND_ON_BASE, start]))
    assert hit is not None and hit.index == 1 and hit.pairs == [("fr3_link0_0", "fr3_hand_0")], hit
    assert check.first(np.array([start, start])) is None


def test_the_excitation_passes_over_a_draw_that_makes_the_ur5_touch_itself():
    """Seed 3's best conditioned draw swings the UR5's forearm into its base at 5.6 s; the config's excitation (which
    checks) takes the next best draw, which does not touch."""
    cfg, robot = _robot("ur5", "ur5")
    start = np.asarray(cfg.data["initial"]["q"], dtype=float)
    lo, hi = robot.position_bounds()
    check = SelfCollision(robot, start)
    grid = grid_of(30.0)
    raw = excitation(start, lo, hi, robot.velocity_limits(), 30.0, seed=3)
    hit = check.first(raw.samples(grid)[:, 0])
    assert hit is not None and ("base_link_0", "forearm_link_0") in hit.pairs, hit
    cfg.data["reference"] = {"type": "excitation", "seed": 3}
    ref = reference(cfg, robot, start)
    assert ref.self_collision == "checked"
    assert check.first(ref.samples(grid)[:, 0]) is None
    assert ref.condition >= raw.condition  # the next best


def test_a_urdf_without_collision_geometry_is_not_checked_and_says_so():
    cfg = load_config(ROOT / "configs" / "rp_sampled.yaml", ["simulation.duration=30"])
    robot = load_model(ROOT / "urdf" / "rp.urdf", cfg)
    with pytest.raises(ValueError, match="declares no collision geometry"):
        SelfCollision(robot)
    cfg.data["reference"] = {"type": "excitation", "seed": 0, "margin": 0.05}
    ref = reference(cfg, robot, np.array([0.0, 2.0]))
    assert ref.self_collision == "not checked: the URDF declares no collision geometry"
