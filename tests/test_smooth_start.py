"""The smooth start (gid_pin/reference/smooth_start.py): a reference begun at rest, C^2, its derivatives those of
its values (finite differences), the same path from the ramp's end on; reference.ramp and task.reference.ramp."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from gid_pin.config.config import load_config
from gid_pin.errors import GIDError, ParameterError
from gid_pin.reference.smooth_start import SmoothStart, TaskSmoothStart, smoothstep
from gid_pin.reference.task import Circle
from gid_pin.reference.trajectories import Sinusoid

SINE = Sinusoid([0.1, -0.2], [0.3, 0.2], [0.2, 0.5], [0.0, 0.4])


def test_the_smoothstep_is_c2_from_rest_to_rest():
    for x in (0.0, 1.0):
        s, ds, dds = smoothstep(x)
        assert (s, ds, dds) == (x, 0.0, 0.0)
    h = 1e-6
    for x in np.linspace(0.05, 0.95, 7):
        s, ds, dds = smoothstep(x)
        assert ds == pytest.approx((smoothstep(x + h)[0] - smoothstep(x - h)[0]) / (2 * h), rel=1e-6)
        assert dds == pytest.approx((smoothstep(x + h)[1] - smoothstep(x - h)[1]) / (2 * h), rel=1e-5, abs=1e-8)


def test_a_smooth_start_begins_at_rest_where_the_path_begins():
    r = SmoothStart(SINE, 1.5)
    s0 = r(0.0)
    np.testing.assert_array_equal(s0.q, SINE(0.0).q)
    assert not s0.qd.any() and not s0.qdd.any()
    assert np.abs(SINE(0.0).qd).max() > 0.3  # the path itself starts moving


@pytest.mark.parametrize("t", [0.2, 0.7, 1.2, 1.49])
def test_its_derivatives_are_its_values_derivatives(t):
    r, h = SmoothStart(SINE, 1.5), 1e-6
    s = r(t)
    np.testing.assert_allclose(s.qd, (r(t + h).q - r(t - h).q) / (2 * h), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(s.qdd, (r(t + h).qd - r(t - h).qd) / (2 * h), rtol=1e-5, atol=1e-7)


def test_from_the_ramps_end_it_is_the_path():
    r = SmoothStart(SINE, 1.5)
    for t in (1.5, 2.0, 7.3):
        for a, b in zip(r(t), SINE(t), strict=True):
            np.testing.assert_array_equal(a, b)
    left, right = r(1.5 - 1e-9), r(1.5)  # continuous in value, velocity and acceleration at T
    for a, b in zip(left, right, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-7)


def test_a_task_path_begins_at_rest_too():
    c = Circle(np.zeros(3), 0.1, 0.2, (1, 0, 0), 0.0)
    r, h = TaskSmoothStart(c, 1.0), 1e-6
    assert not r(0.0).xd.any() and np.abs(c(0.0).xd).max() > 0.1
    np.testing.assert_allclose(r(0.4).xd, (r(0.4 + h).x - r(0.4 - h).x) / (2 * h), rtol=1e-6, atol=1e-9)
    np.testing.assert_array_equal(r(1.0).x, c(1.0).x)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "1", True])
def test_a_bad_ramp_is_refused(bad):
    with pytest.raises(ParameterError, match="ramp"):
        SmoothStart(SINE, bad)


def test_the_fr3_configs_start_at_rest():
    import gid_pin as gp
    from gid_pin.config.config import load_model

    for name in ("fr3", "fr3_task"):
        cfg = load_config(ROOT / "configs" / f"{name}.yaml")
        run = cfg.build(load_model(gp.find_robot("fr3").urdf, cfg))
        s = run.controller.reference(0.0)
        assert not np.abs(getattr(s, "qd", getattr(s, "xd", None))).any(), name


@pytest.mark.parametrize("setting", ["reference.ramp=0", "reference.ramp=-1", "reference.ramp=abc"])
def test_a_bad_ramp_key_is_one_line_naming_it(setting):
    import gid_pin as gp
    from gid_pin.config.config import load_model

    with pytest.raises(GIDError, match="reference.ramp"):
        cfg = load_config(ROOT / "configs" / "fr3.yaml", [setting])
        cfg.build(load_model(gp.find_robot("fr3").urdf, cfg))
