"""Tests of the shared pieces: registries, validation, parcels, polylines."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from riverice.geometry import Polyline
from riverice.parcels import Parcels
from riverice.registry import Registry
from riverice.validation import check_positive, check_range


def test_registry_unknown_name_lists_known_and_suggests():
    reg = Registry("kernel")

    @reg.register("gaussian")
    class G:
        pass

    assert reg.get("Gaussian") is G
    assert reg.available() == ["gaussian"]
    with pytest.raises(ValueError, match=r"unknown kernel 'gausian'; known: gaussian.*'gaussian'"):
        reg.get("gausian")


def test_validation_messages_name_parameter_value_and_range():
    with pytest.raises(ValueError, match=r"thickness = -1 .*\(0, inf\)"):
        check_positive("thickness", -1)
    with pytest.raises(ValueError, match=r"N_max = 1.5 .*\[0, 1\]"):
        check_range("N_max", 1.5, 0, 1)


def test_parcels_reject_bad_values_naming_index():
    pos = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"thickness\[1\] = 0.0"):
        Parcels.from_arrays(pos, 1.0, 1.0, [0.2, 0.0, 0.2], 0.6)
    pos[2, 0] = np.nan
    with pytest.raises(ValueError, match=r"position\[\(2, 0\)\] = nan"):
        Parcels.from_arrays(pos, 1.0, 1.0, 0.2, 0.6)


def test_parcels_select_and_concatenate_keep_all_fields():
    p = Parcels.from_arrays(np.arange(8.0).reshape(4, 2), 2.0, 1.0, 0.2, 0.6)
    q = Parcels.concatenate(p.select([0, 1]), p.select(np.array([False, False, True, True])))
    for name in p.array_fields():
        np.testing.assert_array_equal(getattr(q, name), getattr(p, name))
    assert q.total_mass() == 8.0


@given(
    st.floats(-100, 100), st.floats(-100, 100), st.floats(0.1, 50), st.floats(-3.0, 3.0)
)
def test_reflection_is_an_involution_and_preserves_distance(x, y, length, angle):
    a = np.array([0.0, 0.0])
    b = length * np.array([np.cos(angle), np.sin(angle)])
    line = Polyline([a, b])
    p = np.array([[x, y]])
    pr = line.project(p)
    # reflect only points whose foot is inside the segment (true mirror line)
    if 0 < pr.arclength[0] < line.length:
        img = line.reflect(p)
        np.testing.assert_allclose(line.reflect(img), p, atol=1e-9 * (1 + abs(x) + abs(y)))
        np.testing.assert_allclose(
            line.project(img).signed_distance, -pr.signed_distance, atol=1e-9 * (1 + length)
        )


def test_polyline_crossing_and_self_intersection():
    zig = Polyline([[0, 0], [10, 0], [10, 10], [5, -5]])
    assert zig.self_intersects()
    bank = Polyline([[0, 0], [100, 0]])
    a = np.array([[50.0, 1.0], [50.0, 1.0]])
    b = np.array([[50.0, -1.0], [50.0, 0.5]])
    np.testing.assert_array_equal(bank.crosses(a, b), [True, False])


def test_from_arrays_copies_its_inputs():
    """Moving the parcels must not move the caller's array (it did: position was aliased)."""
    pos = np.array([[0.0, 1.0], [2.0, 3.0]])
    vel = np.zeros((2, 2))
    p = Parcels.from_arrays(pos, mass=1.0, smoothing_length=1.0, thickness=0.2,
                            concentration=0.6, velocity=vel)
    p.position[:, 1] -= 10.0
    p.velocity[:] = 1.0
    assert pos[0, 1] == 1.0 and np.all(vel == 0.0)


def test_number_checks_refuse_text_and_show_numpy_scalars_plainly():
    with pytest.raises(ValueError, match=r"e must be a number, got the text '2'"):
        check_range("e", "2", 0.0, 10.0, low_open=True)
    with pytest.raises(ValueError, match=r"^manning_bed = -0.1 is outside"):
        check_positive("manning_bed", np.float64(-0.1))
