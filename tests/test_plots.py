"""The paper's figures of a run: every PNG exists and holds a real plot."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import gid_pin as gp
from gid_pin.config.defaults import joint_kinds
from gid_pin.viz.plots import PLOT_FILES, write_plots


@pytest.fixture(scope="module")
def rp_run(rp_robot):
    ctrl = gp.GIDController(rp_robot, gp.PaperRPReference(1.0), gp.GIDParameters(Q=60 * np.eye(2)))
    return gp.simulate(ctrl, rp_robot.configuration([-np.pi / 2, 2.8]), np.array([0.4, -0.2]),
                       gp.SimulationOptions(duration=2.0, dt=2e-3, log_interval=0.02))  # fmt: skip


def test_every_figure_is_written_with_real_content(rp_run, rp_robot, tmp_path):
    paths = write_plots(rp_run, tmp_path, joint_kinds(rp_robot))
    assert [p.name for p in paths] == list(PLOT_FILES)
    for p in paths:
        img = np.asarray(Image.open(p).convert("RGB"), dtype=int)
        assert img.shape[0] > 200 and img.shape[1] > 400
        ink = np.any(img < 200, axis=-1).mean()  # axes, labels and curves
        colour = (np.ptp(img, axis=-1) > 60).mean()  # saturated pixels: the data curves
        assert ink > 0.01, f"{p.name} looks blank"
        assert colour > 1e-3, f"{p.name} has no curve"


def test_units_follow_the_joint_kind(rp_run, rp_robot, tmp_path, monkeypatch):
    labels = []
    import matplotlib.axes

    orig = matplotlib.axes.Axes.set_ylabel
    monkeypatch.setattr(
        matplotlib.axes.Axes, "set_ylabel", lambda self, s, *a, **k: labels.append(s) or orig(self, s, *a, **k)
    )
    write_plots(rp_run, tmp_path, joint_kinds(rp_robot))
    assert "theta [rad]" in labels and "d [m]" in labels and "d [m/s]" in labels and "F [N]" in labels


def test_the_force_plot_draws_the_effort_limits_and_every_time_axis_has_its_numbers(rp_run, tmp_path, monkeypatch):
    """Dashed lines at +-limit per joint; in a 2-column grid of 7 joints, joint 6 (above an empty cell) keeps the
    numbers of its time axis."""
    import matplotlib.axes

    from gid_pin.viz.plots import _joint_grid

    lines = []
    orig = matplotlib.axes.Axes.axhline
    monkeypatch.setattr(matplotlib.axes.Axes, "axhline",
                        lambda self, y=0, *a, **k: lines.append(y) or orig(self, y, *a, **k))  # fmt: skip
    write_plots(rp_run, tmp_path, ["revolute", "prismatic"], np.array([1000.0, np.inf]))
    assert 1000.0 in lines and -1000.0 in lines and not any(abs(y) == np.inf for y in lines)
    fig, axes = _joint_grid(7, "seven joints")
    shown = [ax.xaxis.get_tick_params(which="major").get("labelbottom", True) for ax in axes]
    assert shown == [False, False, False, False, False, True, True], shown
