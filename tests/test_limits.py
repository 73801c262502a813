"""limits.echo: how an error may quote a value (never a file's content)."""

from __future__ import annotations

import pytest

from gid_pin.limits import echo


@pytest.mark.parametrize("value, shown", [
    (3, "3"), (-1.5, "-1.5"), (True, "True"), (None, "None"), ("pi*sin(t)", "'pi*sin(t)'"), ([1, 2.5], "[1, 2.5]"),
])  # fmt: skip
def test_short_plain_values_are_quoted(value, shown):
    assert echo(value) == shown


@pytest.mark.parametrize("value, shown", [
    ("root:$6$hash:19000:0:99999:7:::", "a text of 31 characters"),
    ("x" * 61, "a text of 61 characters"),
    ([[1] * 9] * 9, "a list of 9 items"),
    ({"a": 1}, "a mapping of 1 keys"),
    (object(), "a object"),
])  # fmt: skip
def test_anything_else_is_described_not_reproduced(value, shown):
    assert echo(value) == shown


def test_a_path_may_hold_colons_when_asked():
    name = "package://example-robot-data/robots/ur_description/meshes/ur5/visual/base.dae"
    assert echo(name, 300, path=True) == repr(name)
    assert echo(name) == f"a text of {len(name)} characters"
    assert echo("/etc/$(rm -rf)", 300, path=True).startswith("a text")
