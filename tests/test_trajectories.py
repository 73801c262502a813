"""References: analytic q_r_dot, q_r_ddot against finite differences; the paper's (114)-(115)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gid_pin.reference.trajectories import ExpressionReference, PaperRPReference, Quintic, Sinusoid

REFERENCES = {
    "paper_rp": PaperRPReference(1.0),
    "paper_rp_l2": PaperRPReference(2.0),
    "sinusoid": Sinusoid([0.1, -0.2, 0.0], [1.0, 0.5, 2.0], [0.2, 1.0, 0.05], [0.0, 1.0, -0.5]),
    "quintic": Quintic([0.0, 1.0], [1.0, -2.0], duration=3.0, t0=0.5),
    "expression": ExpressionReference(["pi*sin(pi/6*t)", "2*(1 - 0.5*cos(pi*sin(pi/6*t)))"]),
}


@pytest.mark.parametrize("name", REFERENCES)
def test_derivatives_match_finite_differences(name):
    ref = REFERENCES[name]
    h = 1e-5
    for t in (0.1, 1.0, 2.7, 7.3):
        s = ref(t)
        fd1 = (ref(t + h).q - ref(t - h).q) / (2 * h)
        fd2 = (ref(t + h).qd - ref(t - h).qd) / (2 * h)
        np.testing.assert_allclose(s.qd, fd1, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(s.qdd, fd2, rtol=1e-6, atol=1e-8)


def test_paper_reference_114_115():
    ref = PaperRPReference(1.0)
    t = 2.0
    th = math.pi * math.sin(math.pi / 6 * t)
    np.testing.assert_allclose(ref(t).q, [th, 2 * (1 - 0.5 * math.cos(th))])
    s0 = ref(0.0)
    np.testing.assert_allclose(s0.qd, [math.pi**2 / 6, 0.0], atol=1e-15)  # the paper's bound pi^2/6 at t = 0


def test_expression_reference_equals_paper_reference():
    a, b = REFERENCES["paper_rp"], REFERENCES["expression"]
    for t in np.linspace(0, 12, 7):
        for x, y in zip(a(t), b(t), strict=True):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)


def test_quintic_is_rest_to_rest():
    ref = REFERENCES["quintic"]
    for t, q in ((0.0, [0.0, 1.0]), (0.5, [0.0, 1.0]), (3.5, [1.0, -2.0]), (9.0, [1.0, -2.0])):
        s = ref(t)
        np.testing.assert_allclose(s.q, q, atol=1e-12)
        np.testing.assert_allclose(s.qd, 0, atol=1e-12)
        np.testing.assert_allclose(s.qdd, 0, atol=1e-12)


@pytest.mark.parametrize(
    "reference",
    [
        PaperRPReference(1.0),
        Sinusoid([0.1, -0.2, 0.3], [0.5, 0.1, 0.2], [0.3, 1.1, 0.7], [0.0, 1.0, 2.0]),
        Quintic([0.0, 1.0], [1.0, -1.0], 2.0, t0=0.5),
        ExpressionReference(["pi*sin(pi/6*t)", "2*(1 - 0.5*cos(t))"]),
    ],
    ids=lambda r: type(r).__name__,
)
def test_samples_are_the_calls_bit_for_bit(reference):
    """What the compiled loops receive is exactly what the Python loops evaluate."""
    times = np.linspace(0.0, 7.3, 301)
    block = reference.samples(times)
    assert block.shape == (301, 3, reference.n)
    for t, row in zip(times, block, strict=True):
        s = reference(float(t))
        assert np.array_equal(row, np.array([s.q, s.qd, s.qdd]))
