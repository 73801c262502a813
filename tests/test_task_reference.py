"""Task-space references (gid_pin/reference/task.py): their derivatives against finite differences, the minimum-jerk
timing's boundary conditions, and clear errors."""

from __future__ import annotations

import numpy as np
import pytest

from gid_pin.errors import ParameterError
from gid_pin.reference.task import Circle, Hold, Waypoints, minimum_jerk


def _check_derivatives(ref, times, h=1e-5):
    for t in times:
        s, a, b = ref(t), ref(t - h), ref(t + h)
        np.testing.assert_allclose(s.xd, (b.x - a.x) / (2 * h), rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(s.xdd, (b.xd - a.xd) / (2 * h), rtol=1e-5, atol=1e-7)


def test_a_circle_is_a_circle_and_its_derivatives():
    c = Circle([0.4, 0.0, 0.5], 0.1, 0.2, normal=(1, 0, 0), phase=0.3)
    for t in np.linspace(0, 5, 11):
        s = c(t)
        assert np.linalg.norm(s.x - c.center) == pytest.approx(0.1)
        assert abs((s.x - c.center) @ np.array([1.0, 0, 0])) < 1e-15
    _check_derivatives(c, [0.0, 0.7, 3.1])


def test_waypoints_move_by_minimum_jerk_and_stop_at_each():
    pts = [[0, 0, 0], [0.1, 0, 0], [0.1, 0.2, 0.05]]
    w = Waypoints(pts, [1.0, 2.0], t0=0.5)
    np.testing.assert_allclose(w(0.0).x, pts[0])
    np.testing.assert_allclose(w(1.5).x, pts[1])
    np.testing.assert_allclose(w(3.5).x, pts[2])
    np.testing.assert_allclose(w(9.0).x, pts[2])
    for t in (0.5, 1.5, 3.5):  # rest at every waypoint
        np.testing.assert_allclose(w(t).xd, 0.0, atol=1e-12)
        np.testing.assert_allclose(w(t).xdd, 0.0, atol=1e-12)
    _check_derivatives(w, [0.8, 1.2, 2.2, 3.0])
    assert minimum_jerk(0.5)[0] == pytest.approx(0.5)


def test_a_hold_is_still():
    s = Hold([1, 2, 3])(7.0)
    np.testing.assert_allclose(s.x, [1, 2, 3])
    assert not s.xd.any() and not s.xdd.any()


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: Circle([0, 0], 0.1, 0.2), "center: expected 3 finite numbers"),
        (lambda: Circle([0, 0, 0], -0.1, 0.2), "radius: expected a finite number > 0"),
        (lambda: Circle([0, 0, 0], 0.1, 0.2, normal=(0, 0, 0)), "normal: expected a non-zero vector"),
        (lambda: Waypoints([[0, 0, 0]], 1.0), "waypoints: expected a list of at least two points"),
        (lambda: Waypoints([[0, 0, 0], [1, 1, 1]], [1.0, 2.0]), "durations: expected 1 durations"),
        (lambda: Waypoints([[0, 0, 0], [1, 1, "x"]], 1.0), r"waypoints\[1\]: expected 3 numbers"),
    ],
)
def test_bad_references_are_one_line_errors(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


def test_an_expression_path_and_its_exact_derivatives():
    from gid_pin.reference.task import TaskExpression

    ref = TaskExpression(["0.4 + 0.1*cos(t)", "0.1*sin(2*t)", "0.5 + 0.01*t^2"])
    s = ref(0.3)
    np.testing.assert_allclose(s.x, [0.4 + 0.1 * np.cos(0.3), 0.1 * np.sin(0.6), 0.5 + 0.01 * 0.09], rtol=1e-15)
    _check_derivatives(ref, [0.0, 0.3, 2.0])
    with pytest.raises(ParameterError, match="3 expressions in t"):
        TaskExpression(["t", "t"])


def test_an_offset_moves_the_points_and_leaves_the_derivatives():
    from gid_pin.reference.task import Offset

    c = Circle([0.0, 0.0, 0.0], 0.1, 0.5)
    moved = Offset(c, [0.4, -0.1, 0.3])
    for t in (0.0, 0.8):
        np.testing.assert_allclose(moved(t).x, c(t).x + [0.4, -0.1, 0.3], rtol=1e-15)
        np.testing.assert_array_equal(moved(t).xd, c(t).xd)
        np.testing.assert_array_equal(moved(t).xdd, c(t).xdd)


def test_the_circles_axes_are_the_documented_ones():
    """e1 = n x z / |n x z|, e2 = n x e1: with the default normal (1, 0, 0), e1 = -y and e2 = -z."""
    import gid_pin as gp

    c = gp.Circle([0.0, 0.0, 0.0], 1.0, 0.1)
    np.testing.assert_allclose(c.e1, [0.0, -1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(c.e2, [0.0, 0.0, -1.0], atol=1e-15)
    up = gp.Circle([0.0, 0.0, 0.0], 1.0, 0.1, normal=(0, 0, 1))  # |n_z| >= 0.9: x as the helper
    np.testing.assert_allclose(up.e1, [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(np.cross(up.e1, up.e2), [0.0, 0.0, 1.0], atol=1e-15)
