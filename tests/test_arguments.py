"""arguments: the checks shared by the library and the config layer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gid_pin import arguments
from gid_pin.errors import ParameterError


def test_number_accepts_finite_numbers_within_bounds():
    assert arguments.number("a", 3) == 3.0
    assert arguments.number("a", np.float64(0.5), positive=True) == 0.5
    assert arguments.number("a", 1, at_least=1, at_most=2) == 1.0


@pytest.mark.parametrize("v, kw", [
    (math.inf, {}), (math.nan, {}), (True, {}), ("1", {}), (None, {}), (0, {"positive": True}),
    (-1e-9, {"nonneg": True}), (0.99, {"at_least": 1}), (3, {"at_most": 2}),
])  # fmt: skip
def test_number_refuses_with_the_key_and_what_was_expected(v, kw):
    with pytest.raises(ParameterError) as exc:
        arguments.number("controller.x", v, **kw)
    assert exc.value.key == "controller.x" and exc.value.expected.startswith("a finite number")
    assert str(exc.value).startswith("controller.x: expected a finite number")


def test_choice_refuses_unhashable_values_without_a_type_error():
    assert arguments.choice("k", "a", ("a", "b")) == "a"
    for bad in (["a"], {"a": 1}, 3, "c"):
        with pytest.raises(ParameterError, match="k: expected one of a, b"):
            arguments.choice("k", bad, ("a", "b"))


def test_vector_and_its_refusals():
    np.testing.assert_array_equal(arguments.vector("g", [0, 0, -9.81], 3), [0, 0, -9.81])
    for bad in ([0, 0, "x"], [0, 0], [0, 0, math.nan], "abc"):
        with pytest.raises(ParameterError, match="g: expected 3 finite numbers"):
            arguments.vector("g", bad, 3)


@pytest.mark.parametrize("Q, why", [
    (-np.eye(2), "positive definite"), ([[1, 2], [2, 1]], "positive definite"), ([[1, 2], [0, 1]], "symmetric"),
    (np.ones((2, 3)), "square"), ([[np.nan, 0], [0, 1]], "finite"), ("x", "square matrix of numbers"),
])  # fmt: skip
def test_spd_matrix(Q, why):
    with pytest.raises(ParameterError, match=why):
        arguments.spd_matrix("Q", Q)
    np.testing.assert_array_equal(arguments.spd_matrix("Q", 2 * np.eye(2), 2), 2 * np.eye(2))
