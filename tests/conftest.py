"""Shared fixtures: the paper's RP arm and paths of the project's files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gid_pin.control.controller import GIDController, GIDParameters
from gid_pin.dynamics.model import load_urdf
from gid_pin.reference.trajectories import PaperRPReference

ROOT = Path(__file__).resolve().parents[1]
RP_URDF = ROOT / "urdf" / "rp.urdf"
RP_CONFIG = ROOT / "configs" / "rp.yaml"
#: the paper's initial state (section 12)
Q0 = np.array([-np.pi / 2, 2.8])
U0 = np.array([0.4, -0.2])


@pytest.fixture(scope="session")
def rp_robot():
    return load_urdf(RP_URDF)


@pytest.fixture()
def rp_controller(rp_robot):
    def make(**kw):
        """The paper's law as printed (guard none) with the paper's gains, unless kw says otherwise."""
        kw.setdefault("guard", "none")
        return GIDController(rp_robot, PaperRPReference(1.0), GIDParameters(Q=60 * np.eye(2), **kw))

    return make
