"""Expressions in t: parsed as data, derivatives exact (against finite differences and by hand)."""

from __future__ import annotations

import math

import pytest

from gid_pin.errors import ExpressionError
from gid_pin.reference.expression import Expression

CASES = [
    "pi*sin(pi/6*t)",
    "2*(1 - 0.5*cos(pi*sin(pi/6*t)))",
    "t^3 - 2*t**2 + 1",
    "exp(-t/2)*cos(3*t) + sqrt(1 + t^2)",
    "log(2 + t) / (1 + t^2) - tanh(t) + atan(t) + sinh(t/3) - cosh(t/4) + tan(t/5)",
    "2^t",
    "-(t - 1)^2 + +3",
    "1.5e-1*t",
]


@pytest.mark.parametrize("text", CASES)
def test_derivatives_match_finite_differences(text):
    e = Expression(text)
    h = 1e-5
    for t in (0.0, 0.7, 2.3):
        fd1 = (e(t + h) - e(t - h)) / (2 * h)
        fd2 = (e.d1(t + h) - e.d1(t - h)) / (2 * h)
        assert e.d1(t) == pytest.approx(fd1, rel=1e-6, abs=1e-7)
        assert e.d2(t) == pytest.approx(fd2, rel=1e-6, abs=1e-7)


def test_paper_reference_by_hand():
    e = Expression("pi*sin(pi/6*t)")
    t = 1.3
    w = math.pi / 6
    assert e(t) == pytest.approx(math.pi * math.sin(w * t), rel=1e-15)
    assert e.d1(t) == pytest.approx(math.pi * w * math.cos(w * t), rel=1e-14)
    assert e.d2(t) == pytest.approx(-math.pi * w * w * math.sin(w * t), rel=1e-14)


def test_precedence_and_associativity():
    assert Expression("2^3^2")(0) == 2**9
    assert Expression("-2^2")(0) == -4
    assert Expression("8/4/2")(0) == 1
    assert Expression("1 - 2 - 3")(0) == -4


@pytest.mark.parametrize(
    "text, match",
    [
        ("__import__('os').system('true')", "unknown name|unexpected"),
        ("sin t", "expected"),
        ("sin(t", "expected"),
        ("t + ", "expected"),
        ("foo(t)", "unknown name 'foo'"),
        ("", "empty"),
        ("2 $ t", "unexpected character"),
        ("(t))", "unexpected"),
    ],
)
def test_bad_expressions_are_refused(text, match):
    with pytest.raises(ExpressionError, match=match):
        Expression(text)
