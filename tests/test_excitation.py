"""The identification's excitation (gid_pin/reference/excitation.py): derivatives against finite differences, at
rest at both ends, inside the limits and below the velocity fraction."""

from __future__ import annotations

import numpy as np
import pytest

from gid_pin.errors import ParameterError
from gid_pin.reference.excitation import excitation, smoothstep

LO, HI = np.array([-2.9, -1.8, 0.4]), np.array([2.9, 1.8, 4.6])
VEL = np.array([2.6, 2.6, 4.2])
START = np.array([0.0, 0.3, 1.6])


@pytest.fixture(scope="module")
def ref():
    return excitation(START, LO, HI, VEL, 12.0, seed=4)


def test_its_derivatives_are_the_finite_differences_of_q_r(ref):
    h = 1e-5
    for t in (0.2, 0.999, 3.7, 11.5):
        a, b, s = ref(t - h), ref(t + h), ref(t)
        np.testing.assert_allclose((b.q - a.q) / (2 * h), s.qd, atol=1e-8)
        np.testing.assert_allclose((b.qd - a.qd) / (2 * h), s.qdd, atol=1e-7)


def test_it_starts_and_ends_at_rest_at_the_start(ref):
    for t in (0.0, 12.0):
        s = ref(t)
        np.testing.assert_allclose(s.q, START, atol=1e-12)
        np.testing.assert_allclose(s.qd, 0.0, atol=1e-12)
        np.testing.assert_allclose(s.qdd, 0.0, atol=1e-12)


def test_it_stays_inside_the_limits_and_below_the_speed(ref):
    S = ref.samples(np.linspace(0.0, 12.0, 6001))
    assert np.all(S[:, 0] >= LO + 0.1 - 1e-9) and np.all(S[:, 0] <= HI - 0.1 + 1e-9)
    assert np.all(np.abs(S[:, 1]) <= 0.4 * VEL + 1e-9)
    assert np.all(np.max(np.abs(S[:, 0] - START), axis=0) > 0.3)  # it moves every joint
    assert ref.condition < 20


def test_a_start_at_a_limit_has_no_room():
    with pytest.raises(ParameterError, match="no room to excite it"):
        excitation(np.array([2.85, 0.0, 1.0]), LO, HI, VEL, 10.0)


def test_the_smoothstep():
    w, d, dd = smoothstep(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(w, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(d[[0, 2]], 0.0)
    np.testing.assert_allclose(dd[[0, 2]], 0.0)


def test_its_vectorised_samples_are_its_calls(ref):
    times = np.linspace(-0.5, 12.5, 301)
    S = ref.samples(times)
    for i in (0, 7, 150, 299, 300):
        s = ref(float(times[i]))
        np.testing.assert_allclose(S[i], np.stack([s.q, s.qd, s.qdd]), rtol=0, atol=1e-12)
