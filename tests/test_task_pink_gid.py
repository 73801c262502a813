"""pink + joint-space GID (gid_pin/control/task/pink_gid.py): the spline reference, pink's joint reference on the path,
and the closed loop on the Panda's circle."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PANDA_FRAME, PANDA_X0, panda_circle

from gid_pin.control.task.pink_gid import SplineReference
from gid_pin.dynamics.frames import frame_id, frame_position
from gid_pin.sim.loop import simulate_sampled
from gid_pin.sim.options import SimulationOptions
from gid_pin.sim.plants import PinocchioPlant, PlantSpec


def test_the_spline_reference_interpolates_with_its_derivatives_and_holds_at_the_end():
    t = np.linspace(0.0, 2.0, 2001)
    x = np.column_stack([np.sin(3 * t), t**3])
    ref = SplineReference(t, x)
    for s in (0.3, 1.1, 1.7):
        r = ref(s)
        np.testing.assert_allclose(r.q, [np.sin(3 * s), s**3], atol=1e-10)
        np.testing.assert_allclose(r.qd, [3 * np.cos(3 * s), 3 * s * s], atol=1e-6)
        np.testing.assert_allclose(r.qdd, [-9 * np.sin(3 * s), 6 * s], atol=1e-3)
    end = ref(5.0)
    np.testing.assert_allclose(end.q, x[-1], atol=1e-12)
    assert not end.qd.any() and not end.qdd.any()


@pytest.fixture(scope="module")
def pink_run(panda):
    pytest.importorskip("pink")
    from gid_pin.control.task.pink_gid import PinkGIDController

    ctl = PinkGIDController(panda, PANDA_FRAME, panda_circle(panda), 30.0, 200.0, duration=3.0, rate=1000.0)
    res = simulate_sampled(ctl, PinocchioPlant(panda, PlantSpec(plant_dt=1e-3)), panda.configuration(PANDA_X0),
                           np.zeros(7), SimulationOptions(duration=3.0))  # fmt: skip
    return ctl, res


def test_pinks_joint_reference_puts_the_frame_on_the_path(panda, pink_run):
    """Along the joint reference pink made, the frame is on x_r(t) within 5e-6 m (measured 1.2e-6: the posture's cost
    and the one-tick linearisation; aimed at the current tick's target instead of the next, the lag would be
    |x_r_dot| dt = 1.3e-4 m), and the reference stays inside the URDF's limits."""
    ctl, _ = pink_run
    fid = frame_id(panda, PANDA_FRAME)
    lo, hi = panda.position_bounds()
    worst = 0.0
    for t in np.linspace(0.0, 3.0, 31):
        x = ctl.joint.reference(t).q
        assert np.all(x >= lo - 1e-9) and np.all(x <= hi + 1e-9)
        worst = max(worst, float(np.linalg.norm(frame_position(panda, fid, panda.configuration(x))
                                                - ctl.reference(t).x)))  # fmt: skip
    assert worst < 5e-6, worst


def test_pink_and_the_joint_gid_track_the_circle(pink_run):
    """The robot starts 5 cm off the path (the joint reference on it): within 5e-4 m over the last second (measured
    1.1e-4 m over the last 2 s of 4 s)."""
    _, res = pink_run
    assert res.status == "ok", res.message
    assert res.e_x_norm[0] == pytest.approx(0.05, rel=1e-6)
    assert res.tail_max(1.0) < 5e-4
