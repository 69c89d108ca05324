"""Tests of the smoothing kernels (eq. 17 and the compact splines)."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy import integrate

import riverice.kernels as kernels
from riverice.kernels import Gaussian, GaussianCircle, Kernel

ALL_NAMES = kernels.available()
# Kernels with a radial (circular) support, and every kernel including the square window.
INSTANCES = [kernels.get(name)() for name in ALL_NAMES] + [
    Gaussian(truncation=3.0),
    GaussianCircle(truncation=3.0),
    Gaussian(renormalise=True),
]
IDS = [repr(k) for k in INSTANCES]
lengths = st.floats(0.01, 100.0)


def test_registry_lists_every_kernel_and_returns_classes():
    expected = {
        "gaussian",
        "gaussian_circle",
        "gaussian_renormalised",
        "cubic_spline",
        "wendland_c2",
        "quintic_spline",
    }
    assert set(kernels.available()) == expected
    for name in expected:
        cls = kernels.get(name)
        assert issubclass(cls, Kernel)
        assert isinstance(cls().support, float)
    with pytest.raises(ValueError, match="known: cubic_spline"):
        kernels.get("gausian")


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match=r"window = 'hexagon' is not one of 'square', 'circle'"):
        Gaussian(window="hexagon")
    with pytest.raises(ValueError, match=r"truncation = -1.0 is outside"):
        Gaussian(truncation=-1.0)


def _integral(kernel: Kernel, l: float) -> float:
    """Integral of the truncated kernel over its support, by adaptive quadrature."""
    if kernel.window == "square":
        edge = kernel.search_radius_factor * l

        def f(y, x):
            r = math.hypot(x, y)
            return float(kernel.value(np.array(x), np.array(y), np.array(r), l))

        # The window is separable; integrate one quadrant (the kernel is symmetric).
        val, _ = integrate.dblquad(f, 0.0, edge, 0.0, edge, epsabs=1e-13, epsrel=1e-12)
        return 4.0 * val
    breaks = [q * l for q in np.arange(1.0, kernel.support)]

    def g(r):
        return 2.0 * math.pi * r * float(kernel.w(np.array(r), l))

    val, _ = integrate.quad(g, 0.0, kernel.support * l, points=breaks or None, epsabs=1e-14)
    return val


@pytest.mark.parametrize("kernel", INSTANCES, ids=IDS)
@pytest.mark.parametrize("l", [0.3, 1.0, 47.0])
def test_integral_is_one_to_the_stated_truncation_error(kernel, l):
    integral = _integral(kernel, l)
    err = kernel.truncation_error()
    assert 0.0 <= err < 0.02
    # the stated error is the actual one ...
    assert integral == pytest.approx(1.0 - err, abs=1e-9)
    # ... and bounds the deviation from one
    assert abs(integral - 1.0) <= err + 1e-9


def test_truncation_errors_of_the_gaussian_windows_match_their_closed_forms():
    # 1 - erf(2)^2 for the 4l x 4l square, exp(-4) for the r < 2l circle
    assert Gaussian().truncation_error() == pytest.approx(9.3336e-3, rel=1e-4)
    assert GaussianCircle().truncation_error() == pytest.approx(1.8316e-2, rel=1e-4)
    assert kernels.get("gaussian_renormalised")().truncation_error() == 0.0


@pytest.mark.parametrize("kernel", INSTANCES, ids=IDS)
@given(q1=st.floats(0.0, 4.5), q2=st.floats(0.0, 4.5), l=lengths)
def test_positive_monotone_and_zero_outside_support(kernel, q1, q2, l):
    r1, r2 = sorted((q1 * l, q2 * l))
    w1 = float(kernel.w(r1, l))
    w2 = float(kernel.w(r2, l))
    w0 = float(kernel.w(0.0, l))
    assert w1 >= 0.0 and w2 >= 0.0
    assert w1 >= w2 - 1e-12 * w0
    assert float(kernel.dw_dr(r1, l)) <= 0.0
    if r2 >= kernel.support * l:
        assert w2 == 0.0
        assert float(kernel.dw_dr(r2, l)) == 0.0
    if r1 < 0.999 * kernel.support * l:
        assert w1 > 0.0


@given(x=st.floats(-4.0, 4.0), y=st.floats(-4.0, 4.0), l=lengths)
def test_square_window_keeps_exactly_the_4l_by_4l_square(x, y, l):
    kernel = Gaussian()
    dx, dy = x * l, y * l
    r = math.hypot(dx, dy)
    inside = abs(x) <= 2.0 and abs(y) <= 2.0
    val = float(kernel.value(dx, dy, r, l))
    assume(abs(abs(x) - 2.0) > 1e-6 and abs(abs(y) - 2.0) > 1e-6)
    if inside:
        assert val == pytest.approx(math.exp(-(r**2) / l**2) / (math.pi * l**2), rel=1e-12)
        # a search with the kernel's own window and radius finds this separation
        assert max(abs(dx), abs(dy)) < kernel.search_radius_factor * l
    else:
        assert val == 0.0
    assert r < kernel.support * l or val == 0.0


@pytest.mark.parametrize("kernel", INSTANCES, ids=IDS)
@given(
    q=st.floats(0.0, 3.2), angle=st.floats(-math.pi, math.pi), l=st.floats(0.1, 10.0)
)
def test_gradient_is_the_finite_difference_of_the_value(kernel, q, angle, l):
    dx, dy = q * l * math.cos(angle), q * l * math.sin(angle)
    h = 1e-6 * l
    edge = kernel.search_radius_factor
    # Stay away from the truncation edge, where the truncated kernel jumps.
    if kernel.window == "square":
        assume(max(abs(dx), abs(dy)) < (edge - 1e-4) * l)
    else:
        assume(q < kernel.support - 1e-4)

    def val(a, b):
        return float(kernel.value(a, b, math.hypot(a, b), l))

    fd_x = (val(dx + h, dy) - val(dx - h, dy)) / (2 * h)
    fd_y = (val(dx, dy + h) - val(dx, dy - h)) / (2 * h)
    gx, gy = kernel.gradient(dx, dy, math.hypot(dx, dy), l)
    scale = float(kernel.w(0.0, l)) / l
    assert float(gx) == pytest.approx(fd_x, abs=1e-6 * scale)
    assert float(gy) == pytest.approx(fd_y, abs=1e-6 * scale)
    w, gx2, gy2 = kernel.value_and_gradient(dx, dy, math.hypot(dx, dy), l)
    assert float(w) == pytest.approx(val(dx, dy), rel=1e-14)
    assert (float(gx2), float(gy2)) == (float(gx), float(gy))
    r = math.hypot(dx, dy)
    if r > 10 * h and (kernel.window == "circle" or r < (edge - 1e-4) * l):
        fd_r = (float(kernel.w(r + h, l)) - float(kernel.w(r - h, l))) / (2 * h)
        assert float(kernel.dw_dr(r, l)) == pytest.approx(fd_r, abs=1e-6 * scale)


def _lattice_sum(kernel: Kernel, l: float, half: int) -> float:
    """Sum of m_j W(r_k - r_j) / M over a square lattice of spacing l (m_j / M = l^2)."""
    offsets = np.arange(-half, half + 1) * l
    dx, dy = np.meshgrid(offsets, offsets)
    dx, dy = dx.ravel(), dy.ravel()
    r = np.hypot(dx, dy)
    return float(np.sum(kernel.value(dx, dy, r, l)) * l * l)


@pytest.mark.parametrize("l", [1.0, 0.25, 50.0])
@pytest.mark.parametrize("half", [2, 6])
def test_eq45_square_window_gives_0_999928(l, half):
    # A lattice larger than 5 x 5 changes nothing: the window does the truncation.
    assert _lattice_sum(Gaussian(), l, half) == pytest.approx(0.999928, abs=1e-6)


@pytest.mark.parametrize("l", [1.0, 0.25, 50.0])
@pytest.mark.parametrize("half", [2, 6])
def test_circular_cut_gives_the_sum_of_the_lattice_terms_inside_r_lt_2l(l, half):
    # Expected value from the lattice terms strictly inside r < 2l: the centre,
    # 4 neighbours at l and 4 at sqrt(2) l (those at exactly 2l are cut).
    terms = [
        math.exp(-(a * a + b * b)) / math.pi
        for a in range(-2, 3)
        for b in range(-2, 3)
        if a * a + b * b < 4
    ]
    expected = math.fsum(terms)
    assert expected == pytest.approx(0.959, abs=5e-4)
    assert _lattice_sum(GaussianCircle(), l, half) == pytest.approx(expected, abs=1e-6)


def test_renormalised_square_window_overshoots_on_the_lattice():
    # Documented in the module: renormalising cannot fix a lattice sum.
    s = _lattice_sum(Gaussian(renormalise=True), 1.0, 2)
    assert s == pytest.approx(0.999928 / math.erf(2.0) ** 2, abs=1e-6)
    assert s > 1.009


@pytest.mark.parametrize("kernel", INSTANCES, ids=IDS)
def test_search_radius_reaches_every_nonzero_value(kernel):
    l = 1.7
    xs = np.linspace(-4.0 * l, 4.0 * l, 161)
    dx, dy = (a.ravel() for a in np.meshgrid(xs, xs))
    r = np.hypot(dx, dy)
    nonzero = kernel.value(dx, dy, r, l) > 0
    reach = kernel.search_radius_factor * l
    if kernel.window == "square":
        found = (np.abs(dx) < reach) & (np.abs(dy) < reach)
    else:
        found = r < reach
    assert np.all(found[nonzero])
    np.testing.assert_allclose(kernel.search_radius([1.0, 2.0]), [reach / l, 2 * reach / l])


@pytest.mark.parametrize("l", [43.304015723370455, 91.2842821700444, 60.70291399914127])
def test_quintic_is_exactly_zero_at_its_support_where_r_over_l_rounds_below_3(l):
    """3 l / l rounds to 2.9999999999999996 for these l: W and dW/dr must still be 0."""
    kernel = kernels.get("quintic_spline")()
    assert (3.0 * l) / l < 3.0
    assert float(kernel.w(3.0 * l, l)) == 0.0
    assert float(kernel.dw_dr(3.0 * l, l)) == 0.0
