"""The compiled polyline loops give the reference (numpy) path's numbers.

:meth:`Polyline.project`, :meth:`Polyline.crosses` and :meth:`Channel.contains`
each have a readable numpy path and a compiled one
(:mod:`riverice.geometry._compiled_polyline`). Over random polylines (random
walks of up to 40 segments), points and moves, both paths must pick the same
nearest segment, the same foot and distance (the arithmetic is the same, so to
round-off), and the same crossing and inside/outside answers.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from riverice.geometry.channel import Channel
from riverice.geometry.polyline import Polyline

seeds = st.integers(min_value=0, max_value=2**32 - 1)


def random_polyline(rng: np.random.Generator, n_segments: int) -> Polyline:
    """A random walk with steps of 1-50 m in random directions."""
    step = rng.uniform(1.0, 50.0, n_segments)
    angle = rng.uniform(-np.pi, np.pi, n_segments)
    v = np.vstack([[0.0, 0.0], np.cumsum(np.column_stack([step * np.cos(angle),
                                                          step * np.sin(angle)]), axis=0)])
    return Polyline(v)


@given(seed=seeds, n_segments=st.integers(1, 40), n_points=st.integers(0, 200))
def test_project_backends_agree(seed, n_segments, n_points):
    rng = np.random.default_rng(seed)
    line = random_polyline(rng, n_segments)
    lo, hi = line.vertices.min(axis=0) - 30.0, line.vertices.max(axis=0) + 30.0
    points = rng.uniform(lo, hi, (n_points, 2))
    ref = line.project(points, backend="numpy")
    fast = line.project(points, backend="numba")
    assert fast.segment.dtype == ref.segment.dtype
    # Same arithmetic in the same order: the same segment and the same numbers.
    np.testing.assert_array_equal(fast.segment, ref.segment)
    for name in ("distance", "signed_distance", "foot", "normal", "tangent", "arclength"):
        np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), rtol=1e-14,
                                   atol=1e-12, err_msg=name)


@given(seed=seeds, n_segments=st.integers(1, 40), n_moves=st.integers(0, 300),
       reach=st.floats(0.1, 80.0))
def test_crosses_backends_agree(seed, n_segments, n_moves, reach):
    rng = np.random.default_rng(seed)
    line = random_polyline(rng, n_segments)
    lo, hi = line.vertices.min(axis=0) - 10.0, line.vertices.max(axis=0) + 10.0
    a = rng.uniform(lo, hi, (n_moves, 2))
    b = a + rng.uniform(-reach, reach, (n_moves, 2))
    # Moves that end on a vertex or run along a segment: the edge cases of the test.
    if n_moves >= 2:
        a[0], b[0] = line.vertices[0] - 1.0, line.vertices[min(1, n_segments)]
        a[1], b[1] = line.vertices[0], line.vertices[1]
    np.testing.assert_array_equal(line.crosses(a, b, backend="numba"),
                                  line.crosses(a, b, backend="numpy"))


def test_crosses_known_answers():
    line = Polyline([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    a = np.array([[5.0, -1.0], [5.0, -1.0], [5.0, 1.0], [11.0, 5.0], [-5.0, 0.0]])
    b = np.array([[5.0, 1.0], [5.0, 0.0], [6.0, 2.0], [9.0, 5.0], [-1.0, 0.0]])
    expected = [True, True, False, True, False]  # through, ends on, stays, bend, short
    for backend in ("numpy", "numba"):
        assert line.crosses(a, b, backend=backend).tolist() == expected


@given(seed=seeds, n_stations=st.integers(2, 60), n_points=st.integers(0, 300))
def test_contains_backends_agree(seed, n_stations, n_points):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.uniform(5.0, 50.0, n_stations))
    centre = np.cumsum(rng.uniform(-10.0, 10.0, n_stations))
    half = rng.uniform(20.0, 60.0, n_stations)
    channel = Channel(Polyline(np.column_stack([x, centre + half])),
                      Polyline(np.column_stack([x, centre - half])))
    points = rng.uniform([x[0] - 10, centre.min() - 70], [x[-1] + 10, centre.max() + 70],
                         (n_points, 2))
    np.testing.assert_array_equal(channel.contains(points, backend="numba"),
                                  channel.contains(points, backend="numpy"))


def test_bad_backend_is_named():
    line = Polyline([[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match="backend = 'gpu'"):
        line.project(np.zeros((1, 2)), backend="gpu")
    with pytest.raises(ValueError, match="backend = 'gpu'"):
        line.crosses(np.zeros((1, 2)), np.ones((1, 2)), backend="gpu")
