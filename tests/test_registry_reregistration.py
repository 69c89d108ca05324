"""Registering a name twice: refused for another class, allowed for a redefinition."""

import pytest

from riverice.registry import Registry


def _define(reg, body=0):
    @reg.register("box")
    class Box:  # the same module and qualified name each time, like a re-run cell
        value = body

    return Box


def test_a_redefined_class_replaces_its_old_self():
    reg = Registry("kernel")
    first = _define(reg, 1)
    second = _define(reg, 2)
    assert first is not second and reg.get("box") is second and reg.get("box").value == 2


def test_another_class_under_a_taken_name_is_refused():
    reg = Registry("kernel")
    _define(reg)

    with pytest.raises(ValueError, match=r"kernel name 'box' is already registered to "):
        @reg.register("box")
        class Other:
            pass
