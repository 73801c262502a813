"""Shared fixtures: the paper's RP arm and paths of the project's files."""

from __future__ import annotations

import signal
from pathlib import Path

import numpy as np
import pytest

from gid_pin.control.controller import GIDController, GIDParameters
from gid_pin.dynamics.model import load_urdf
from gid_pin.reference.trajectories import PaperRPReference

# The tests that send Ctrl-C to a gid-sim they started need SIGINT to reach it. A runner started in the background
# of a shell without job control (`bash .ci/run &`, nohup) ignores SIGINT, and an ignored signal stays ignored across
# exec: every child would ignore the test's Ctrl-C and run to its end. A handled signal is reset to its default at
# exec, so handling it here gives each child Python's own KeyboardInterrupt, as in a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

try:  # hypothesis' per-example deadline (200 ms) is a timed assertion: on a shared machine with both cores busy
    # tests/test_law.py's DSGI properties took 268 ms for one example and failed. Speed belongs to the benchmarks.
    from hypothesis import settings as _hypothesis_settings

    _hypothesis_settings.register_profile("gid_pin", deadline=None)
    _hypothesis_settings.load_profile("gid_pin")
except ImportError:  # pragma: no cover - hypothesis comes with .[test]
    pass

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


#: the task-space tests' Panda: its hand, and the start of configs/panda.yaml's reference
PANDA_FRAME = "panda_hand"
PANDA_X0 = (0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8)


@pytest.fixture(scope="session")
def panda():
    """The Panda of configs/panda.yaml (fingers locked: 7 joints)."""
    import gid_pin as gp
    from gid_pin.config.config import load_config, load_model

    return load_model(gp.find_robot("panda").urdf, load_config(ROOT / "configs" / "panda.yaml"))


def panda_circle(robot):
    """The issue "Task space"'s path: a circle of 0.1 m radius at 0.2 Hz in the y-z plane, its start 5 cm above the
    hand at PANDA_X0."""
    import numpy as np

    import gid_pin as gp
    from gid_pin.dynamics.frames import frame_id, frame_position

    x0 = frame_position(robot, frame_id(robot, PANDA_FRAME), robot.configuration(PANDA_X0))
    return gp.Circle(x0 + np.array([0.0, 0.1, 0.05]), 0.1, 0.2, normal=(1, 0, 0))


def compiled_against_python(fast, slow, run, steps: int, dt: float):
    """Step two compensated controllers (the compiled core, and implementation="python") side by side along the
    slow one's sampled run on ``run``'s plant: the largest relative |F_fast - F_slow| over the ticks, and the final
    state (q, u)."""
    import numpy as np

    plant = run.make_plant()
    q, u = run.q0, run.u0
    plant.reset(q, u)
    for c in (fast, slow):
        c.reset(0.0, q, u)
    worst = 0.0
    for k in range(steps):
        F1, F2 = fast.step(k * dt, q, u, dt), slow.step(k * dt, q, u, dt)
        worst = max(worst, float(np.max(np.abs(F1 - F2)) / max(1.0, np.max(np.abs(F2)))))
        plant.advance(F2, dt)
        q, u = plant.q, plant.u
    return worst, q, u
