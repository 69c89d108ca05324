"""Channel, booms, inflow and outflow."""

import numpy as np
import pytest

from riverice.geometry.channel import Boom, Channel
from riverice.inflow import IceInflow, IceOutflow, free_drift_velocity
from riverice.parcels import Parcels


def test_straight_channel_contains_and_boom_validation():
    ch = Channel.straight(1000, 100, booms_at=(900,))
    assert ch.contains(np.array([[10, 10], [1001, 3], [500, -1]])).tolist() == [True, False,
                                                                                 False]
    assert len(ch.walls) == 3 and ch.area() == pytest.approx(1e5)
    with pytest.raises(ValueError, match=r"boom 'b' vertex 1 at \[1200.0, 50.0\] is outside"):
        ch.add_boom(Boom([(900, 50), (1200, 50)], name="b"))


def test_curved_channel_and_bad_banks():
    s = np.linspace(0, np.pi / 2, 20)
    left = np.column_stack([200 * np.sin(s), 200 - 200 * np.cos(s) + 0]) * 1.0
    right = np.column_stack([300 * np.sin(s), 300 - 300 * np.cos(s) - 100])
    ch = Channel(left + [0, 0], right)
    assert ch.contains(np.array([[0.0, -50.0]]))[0]
    with pytest.raises(ValueError, match="left_bank lies on the right"):
        Channel(right, left)


def test_boom_load_per_unit_length():
    b = Boom([(0, 0), (0, 100)], n_bins=4)
    b.record(1.0, np.array([10.0, 60.0]), np.array([[500.0, 0.0], [250.0, 0.0]]))
    times, loads = b.load_series()
    np.testing.assert_allclose(loads[0], [500 / 25, 0, 250 / 25, 0])
    assert times.tolist() == [1.0]


def test_free_drift_velocity_balances_drag():
    f = np.array([[0.5, -0.2]])
    v = free_drift_velocity(np.array([[0.6, 0.0]]), f, 0.6, 0.02)
    rel = np.array([[0.6, 0.0]]) - v
    drag = 0.6 * 1000 * 0.02 * np.hypot(*rel[0]) * rel
    np.testing.assert_allclose(drag + f, 0.0, atol=1e-12)


def test_inflow_releases_the_discharge():
    ch = Channel.straight(1000, 100)
    inflow = IceInflow(discharge=0.3, concentration=0.5, thickness=0.2, parcel_size=20.0,
                       section=ch.inflow)
    rows = []
    for k in range(200):
        p = inflow.release(5.0, lambda pts: np.tile([0.5, 0.0], (len(pts), 1)), 1000 + k * 100)
        if p is not None:
            rows.append(p)
    vol = sum(float(p.mass.sum()) for p in rows) / 917.0
    total = 0.3 * 1000.0
    assert abs(vol - total) <= inflow.row_volume + 1e-9
    assert inflow.volume_in == pytest.approx(vol)
    assert all(np.allclose(p.velocity, [0.5, 0.0]) for p in rows)
    with pytest.raises(ValueError, match="concentration"):
        IceInflow(1.0, 1.5, 0.2, 10.0)


def test_outflow_accounts_for_removed_ice():
    ch = Channel.straight(100, 10)
    out = IceOutflow(ch.outflow)
    p = Parcels.from_arrays(np.array([[95.0, 5.0], [50.0, 5.0]]), [3.0, 4.0], 1.0, 0.2, 0.5)
    new = np.array([[101.0, 5.0], [51.0, 5.0]])
    mask = out.leaving(p.position, new, ch.contains(new))
    kept = out.remove(p, mask)
    assert kept.n == 1 and out.mass_out == 3.0 and out.parcels_out == 1


def test_a_bank_listed_downstream_to_upstream_is_named():
    left = [(0.0, 40.0), (200.0, 40.0)]
    right = [(0.0, 0.0), (200.0, 0.0)]
    with pytest.raises(ValueError, match=r"opposite directions; list both banks from upstream"):
        Channel(left, right[::-1])


@pytest.mark.parametrize("kw, words", [
    (dict(width="60"), r"width must be a number, got the text '60'"),
    (dict(booms_at=300), r"booms_at = 300; allowed: a sequence"),
    (dict(booms_at=(-5,)), r"booms_at\[0\] = -5 is outside"),
    (dict(origin=(0, 0, 0)), r"origin = \(0, 0, 0\); allowed: a point"),
    (dict(boom_bins=2.7), r"boom_bins = 2.7; allowed: an integer >= 1"),
    (dict(boom_bins="x"), r"boom_bins = 'x'; allowed: an integer >= 1"),
])
def test_straight_channel_arguments_are_checked_by_name(kw, words):
    with pytest.raises(ValueError, match=words):
        Channel.straight(**dict(dict(length=600.0, width=60.0), **kw))


def test_contains_refuses_points_that_are_not_2d():
    ch = Channel.straight(600.0, 60.0)
    assert ch.contains([10.0, 10.0]).tolist() == [True]
    with pytest.raises(ValueError, match=r"points has shape \(2, 3\); allowed: \(2,\) or \(n, 2\)"):
        ch.contains(np.array([[1.0, 2.0, 3.0], [10.0, 10.0, 10.0]]))
