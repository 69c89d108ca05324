"""Tests of the SPH operators (eqs. 16, 18, 20-21, 25-28) over pair arrays."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import riverice.kernels as kernels
import riverice.neighbours as neighbours
from riverice.kernels import Gaussian, GaussianCircle, Kernel
from riverice.neighbours import Pairs
from riverice.sph import (
    internal_acceleration,
    internal_force,
    internal_resistance,
    interpolate,
    interpolate_at_points,
    mass_density,
    pair_geometry,
    velocity_gradient,
)

ROOT = Path(__file__).resolve().parents[1]


def brute_pairs(positions: np.ndarray, radius, window: str = "circle") -> Pairs:
    """All pairs i < j with r_ij < max(R_i, R_j) (or the square test): the search contract."""
    n = positions.shape[0]
    radius = np.broadcast_to(np.asarray(radius, dtype=float), (n,))
    i, j = np.triu_indices(n, k=1)
    d = positions[i] - positions[j]
    reach = np.maximum(radius[i], radius[j])
    if window == "square":
        keep = (np.abs(d[:, 0]) < reach) & (np.abs(d[:, 1]) < reach)
    else:
        keep = np.hypot(d[:, 0], d[:, 1]) < reach
    return Pairs(i[keep], j[keep])


def geometry_for(positions, l, kernel: Kernel, n_real=None):
    pairs = brute_pairs(positions, kernel.search_radius(l), kernel.window)
    return pair_geometry(positions, l, pairs, kernel, n_real=n_real)


def lattice(n_side: int, spacing: float, origin=(0.0, 0.0)) -> np.ndarray:
    a = np.arange(n_side) * spacing
    x, y = np.meshgrid(a + origin[0], a + origin[1])
    return np.stack([x.ravel(), y.ravel()], axis=1)


def interior(positions: np.ndarray, margin: float) -> np.ndarray:
    lo = positions.min(axis=0) + margin
    hi = positions.max(axis=0) - margin
    return np.all((positions >= lo - 1e-9) & (positions <= hi + 1e-9), axis=1)


def random_state(seed: int, n: int, kernel: Kernel | None = None):
    """A random cloud of parcels with variable smoothing lengths and masses."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0.0, 6.0, size=(n, 2))
    return {
        "positions": pos,
        "l": rng.uniform(0.7, 1.5, n),
        "mass": rng.uniform(0.5, 2.0, n),
        "density": rng.uniform(0.5, 2.0, n),
        "velocity": rng.normal(size=(n, 2)),
        "sxx": rng.normal(size=n),
        "syy": rng.normal(size=n),
        "sxy": rng.normal(size=n),
        "N": rng.uniform(0.1, 0.6, n),
        "t": rng.uniform(0.1, 2.0, n),
    }


# Kernel and smoothing length (in units of the lattice spacing) at which each kernel
# is tested on the lattice; the stated accuracy of linear-field gradients is 1 %.
LATTICE_CASES = [
    (Gaussian(), 1.0),  # the paper's choice: l = dx, 4l x 4l window (eqs. 44-45)
    (GaussianCircle(truncation=3.0), 1.0),
    (kernels.get("cubic_spline")(), 1.5),
    (kernels.get("wendland_c2")(), 1.5),
    (kernels.get("quintic_spline")(), 1.0),
]
LATTICE_IDS = [repr(k) for k, _ in LATTICE_CASES]
GRADIENT_ACCURACY = 1e-2


def lattice_setup(kernel: Kernel, l_over_dx: float, dx: float = 2.0, n_side: int = 21):
    pos = lattice(n_side, dx, origin=(-3.0, 7.0))
    l = l_over_dx * dx
    geom = geometry_for(pos, l, kernel)
    mass = np.full(pos.shape[0], 917.0 * 0.6 * 0.2 * dx * dx)  # rho_i N t dA (eq. 43)
    density = mass_density(mass, geom)
    # parcels whose every neighbour has a complete neighbourhood
    inner = interior(pos, 2.0 * kernel.support * l)
    assert inner.sum() >= 9
    return pos, l, geom, mass, density, inner


def test_density_on_the_papers_lattice_is_eq45():
    dx = 50.0  # the verification case's 50 m parcels
    pos, l, geom, mass, density, inner = lattice_setup(Gaussian(), 1.0, dx=dx)
    nominal = mass[0] / dx**2  # rho_i N t, kg/m^2
    np.testing.assert_allclose(density[inner] / nominal, 0.999928, atol=1e-6)


def test_density_with_a_circular_cut_is_4_percent_low():
    pos, l, geom, mass, density, inner = lattice_setup(GaussianCircle(), 1.0)
    nominal = mass[0] / 4.0
    ring = (-1, 0, 1)
    expected = math.fsum(math.exp(-(a * a + b * b)) / math.pi for a in ring for b in ring)
    np.testing.assert_allclose(density[inner] / nominal, expected, atol=1e-6)


@pytest.mark.parametrize(("kernel", "l_over_dx"), LATTICE_CASES, ids=LATTICE_IDS)
def test_constant_and_linear_fields_are_reproduced_inside_a_lattice(kernel, l_over_dx):
    # With the density of eq. 18 in m_j / M_j, eq. 16 is exact for constant and
    # linear fields at interior lattice points (the lattice is symmetric): round-off.
    pos, l, geom, mass, density, inner = lattice_setup(kernel, l_over_dx)
    const = np.full(pos.shape[0], 3.5)
    np.testing.assert_allclose(interpolate(const, mass, density, geom)[inner], 3.5, rtol=1e-12)
    linear = 1.0 + 0.3 * pos[:, 0] - 0.7 * pos[:, 1]
    got = interpolate(linear, mass, density, geom)
    np.testing.assert_allclose(got[inner], linear[inner], rtol=0, atol=1e-11 * np.abs(linear).max())
    both = interpolate(np.stack([const, linear], axis=1), mass, density, geom)
    np.testing.assert_allclose(both[:, 1], got, rtol=1e-15)


@pytest.mark.parametrize(("kernel", "l_over_dx"), LATTICE_CASES, ids=LATTICE_IDS)
def test_velocity_gradient_of_a_linear_field_inside_a_lattice(kernel, l_over_dx):
    pos, l, geom, mass, density, inner = lattice_setup(kernel, l_over_dx)
    grad = np.array([[0.02, -0.01], [0.005, -0.03]])  # [[du/dx, du/dy], [dv/dx, dv/dy]], 1/s
    vel = np.array([0.6, -0.1]) + pos @ grad.T
    rates = velocity_gradient(vel, mass, density, geom)
    got = np.stack([rates.dudx, rates.dudy, rates.dvdx, rates.dvdy], axis=1)[inner]
    np.testing.assert_allclose(got, np.tile(grad.ravel(), (inner.sum(), 1)),
                               rtol=0, atol=GRADIENT_ACCURACY * np.abs(grad).max())


@pytest.mark.parametrize(
    ("kernel", "cut"), [(Gaussian(), lambda a, b: max(abs(a), abs(b)) <= 2),
                        (GaussianCircle(), lambda a, b: a * a + b * b < 4)],
    ids=["square", "circle"],
)
def test_gradient_accuracy_of_the_two_gaussian_windows_on_the_papers_lattice(kernel, cut):
    """Documented in riverice.kernels.gaussian: 0.4 % low (square), 15 % low (circle)."""
    pos, l, geom, mass, density, inner = lattice_setup(kernel, 1.0)
    vel = np.stack([0.01 * pos[:, 0], np.zeros(pos.shape[0])], axis=1)
    ratio = velocity_gradient(vel, mass, density, geom).dudx[inner] / 0.01
    # expected: sum of 2 a^2 exp(-(a^2+b^2)) over sum of exp(-(a^2+b^2)), lattice terms in the cut
    cells = [(a, b) for a in range(-3, 4) for b in range(-3, 4) if cut(a, b)]
    num = math.fsum(2 * a * a * math.exp(-(a * a + b * b)) for a, b in cells)
    den = math.fsum(math.exp(-(a * a + b * b)) for a, b in cells)
    np.testing.assert_allclose(ratio, num / den, rtol=1e-9)
    assert (num / den) == pytest.approx(0.9956 if kernel.window == "square" else 0.8478, abs=1e-4)


@pytest.mark.parametrize(("kernel", "l_over_dx"), LATTICE_CASES, ids=LATTICE_IDS)
def test_stress_divergence_of_constant_and_linear_stress_inside_a_lattice(kernel, l_over_dx):
    pos, l, geom, mass, density, inner = lattice_setup(kernel, l_over_dx)
    n = pos.shape[0]
    N = np.full(n, 0.6)
    t = np.full(n, 0.2)
    # constant stress: no net force inside (to round-off)
    s = np.full(n, -1.0e4)
    acc = internal_acceleration(s, 2 * s, 0.3 * s, N, t, mass, density, geom)
    scale = 1.0e4 * 0.6 * 0.2 / density.mean() / l  # |sigma N t| / (M l), m/s^2
    np.testing.assert_allclose(acc[inner], 0.0, atol=1e-10 * scale)
    # linear stress: a = div(N t sigma) / M to the stated accuracy (eqs. 20-21)
    a, b, c = 30.0, -20.0, 10.0  # Pa/m
    sxx = -1.0e4 + a * pos[:, 0]
    syy = -1.0e4 + b * pos[:, 1]
    sxy = c * pos[:, 0] + c * pos[:, 1]
    acc = internal_acceleration(sxx, syy, sxy, N, t, mass, density, geom)
    expected = np.stack([np.full(n, a + c), np.full(n, c + b)], axis=1) * (0.6 * 0.2)
    expected /= density[:, None]
    np.testing.assert_allclose(acc[inner], expected[inner], rtol=0,
                               atol=GRADIENT_ACCURACY * np.abs(expected[inner]).max())


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40),
       name=st.sampled_from(kernels.available()))
def test_internal_force_conserves_momentum(seed, n, name):
    kernel = kernels.get(name)()
    s = random_state(seed, n)
    geom = geometry_for(s["positions"], s["l"], kernel)
    args = (s["sxx"], s["syy"], s["sxy"], s["N"], s["t"], s["mass"], s["density"], geom)
    force = internal_force(*args)
    scale = np.abs(force).sum() + 1e-300
    np.testing.assert_allclose(force.sum(axis=0), 0.0, atol=1e-13 * scale)
    acc = internal_acceleration(*args)
    np.testing.assert_allclose(force, acc * s["mass"][:, None], rtol=1e-15)
    np.testing.assert_allclose(internal_resistance(*args), acc * s["density"][:, None],
                               rtol=1e-15)


def grid_pairs(points: np.ndarray, positions: np.ndarray, reach: np.ndarray):
    """All (point, parcel) pairs within each parcel's reach (square box, generous)."""
    p_idx, s_idx = [], []
    for s_i, (x, y) in enumerate(positions):
        hit = np.nonzero((np.abs(points[:, 0] - x) <= reach[s_i])
                         & (np.abs(points[:, 1] - y) <= reach[s_i]))[0]
        p_idx.append(hit)
        s_idx.append(np.full(hit.size, s_i))
    return np.concatenate(p_idx), np.concatenate(s_idx)


MASS_KERNELS = [
    kernels.get("wendland_c2")(),
    kernels.get("quintic_spline")(),
    kernels.get("cubic_spline")(),
    GaussianCircle(truncation=5.0),
]


@pytest.mark.parametrize("kernel", MASS_KERNELS, ids=[repr(k) for k in MASS_KERNELS])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 6))
def test_density_field_integrates_to_the_total_mass(kernel, seed, n):
    """The densities of eq. 18 sample a field M(x) whose integral is sum(m).

    M(x) = sum_j m_j W(x - r_j, l_j) (eq. 16 with f = M); with equal smoothing
    lengths it equals eq. 18 at the parcels (checked too). Its integral, by the
    rectangle rule on a grid of spacing l/16 (converged to 1e-7 for these
    kernels; the Gaussian is truncated at 5 l so that its edge jump, e^-25, is
    negligible), must equal the total parcel mass times (1 - truncation error).
    A lost self term, a doubly counted pair or a wrong normalisation fails it.
    """
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0.0, 3.0, size=(n, 2))
    l = 1.0
    mass = rng.uniform(0.5, 2.0, n)
    h = l / 16
    reach = kernel.support * l + 2 * h
    axis_x = np.arange(pos[:, 0].min() - reach, pos[:, 0].max() + reach, h) + rng.uniform(0, h)
    axis_y = np.arange(pos[:, 1].min() - reach, pos[:, 1].max() + reach, h) + rng.uniform(0, h)
    gx, gy = np.meshgrid(axis_x, axis_y)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    p_idx, s_idx = grid_pairs(pts, pos, np.full(n, reach))
    dens_field = interpolate_at_points(pts, pos, np.ones(n), mass, np.ones(n), l, kernel,
                                       p_idx, s_idx)
    total = dens_field.sum() * h * h
    assert total == pytest.approx(mass.sum() * (1.0 - kernel.truncation_error()), rel=1e-6)
    # eq. 18 at the parcels is this same field there (equal smoothing lengths)
    geom = geometry_for(pos, l, kernel)
    p2, s2 = grid_pairs(pos, pos, np.full(n, reach))
    at_parcels = interpolate_at_points(pos, pos, np.ones(n), mass, np.ones(n), l, kernel, p2, s2)
    np.testing.assert_allclose(mass_density(mass, geom), at_parcels, rtol=1e-12)


def test_interpolating_the_density_gives_the_density():
    s = random_state(3, 60)
    kernel = Gaussian()
    geom = geometry_for(s["positions"], s["l"], kernel)
    dens = mass_density(s["mass"], geom)
    np.testing.assert_allclose(interpolate(dens, s["mass"], dens, geom), dens, rtol=1e-12)


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 30))
def test_uniform_velocity_has_zero_gradient_everywhere(seed, n):
    s = random_state(seed, n)
    geom = geometry_for(s["positions"], s["l"], Gaussian())
    vel = np.tile([0.6, -0.2], (n, 1))
    rates = velocity_gradient(vel, s["mass"], s["density"], geom)
    for a in (rates.dudx, rates.dudy, rates.dvdx, rates.dvdy):
        np.testing.assert_allclose(a, 0.0, atol=1e-15)


def rotation(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


RADIAL_KERNELS = ["gaussian_circle", "gaussian_renormalised", "cubic_spline", "wendland_c2",
                  "quintic_spline"]


def near_truncation_edge(positions, l, kernel: Kernel) -> bool:
    """True if some pair lies within 1e-9 of a kernel cut (round-off decides it there)."""
    i, j = np.triu_indices(positions.shape[0], k=1)
    d = positions[i] - positions[j]
    r = np.hypot(d[:, 0], d[:, 1])
    cuts = np.concatenate([kernel.search_radius_factor * l[i], kernel.search_radius_factor * l[j]])
    rr = np.concatenate([r, r])
    return bool(np.any(np.abs(rr - cuts) < 1e-9 * cuts))


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 30), theta=st.floats(-math.pi, math.pi),
       shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
       name=st.sampled_from(RADIAL_KERNELS))
def test_density_and_stress_divergence_are_invariant_under_rotation_and_translation(
    seed, n, theta, shift, name
):
    kernel = kernels.get(name)()
    s = random_state(seed, n)
    assume(not near_truncation_edge(s["positions"], s["l"], kernel))
    q = rotation(theta)
    pos2 = s["positions"] @ q.T + np.asarray(shift)
    g1 = geometry_for(s["positions"], s["l"], kernel)
    g2 = geometry_for(pos2, s["l"], kernel)
    m = s["mass"]
    d1 = mass_density(m, g1)
    d2 = mass_density(m, g2)
    np.testing.assert_allclose(d2, d1, rtol=1e-9)
    # stress rotated consistently: sigma' = Q sigma Q^T
    sig = np.stack([np.stack([s["sxx"], s["sxy"]], -1), np.stack([s["sxy"], s["syy"]], -1)], -2)
    sig2 = q @ sig @ q.T
    f1 = internal_force(s["sxx"], s["syy"], s["sxy"], s["N"], s["t"], m, d1, g1)
    f2 = internal_force(sig2[:, 0, 0], sig2[:, 1, 1], sig2[:, 0, 1], s["N"], s["t"], m, d2, g2)
    scale = np.abs(f1).max() + 1e-300
    np.testing.assert_allclose(f2, f1 @ q.T, rtol=0, atol=1e-9 * scale)
    # velocity gradient transforms as L' = Q L Q^T
    v1 = s["velocity"]
    r1 = velocity_gradient(v1, m, d1, g1)
    r2 = velocity_gradient(v1 @ q.T, m, d2, g2)
    big_l1 = np.stack([np.stack([r1.dudx, r1.dudy], -1), np.stack([r1.dvdx, r1.dvdy], -1)], -2)
    big_l2 = np.stack([np.stack([r2.dudx, r2.dudy], -1), np.stack([r2.dvdx, r2.dvdy], -1)], -2)
    lscale = np.abs(big_l1).max() + 1e-300
    np.testing.assert_allclose(big_l2, q @ big_l1 @ q.T, rtol=0, atol=1e-9 * lscale)


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 30),
       shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)))
def test_square_window_density_is_invariant_under_translation(seed, n, shift):
    # The square window is aligned with the axes, so only translations leave it unchanged.
    kernel = Gaussian()
    s = random_state(seed, n)
    pos2 = s["positions"] + np.asarray(shift)
    d = s["positions"][:, None, :] - s["positions"][None, :, :]
    cut = kernel.search_radius_factor * s["l"]
    assume(np.all(np.abs(np.abs(d) - cut[:, None, None]) > 1e-9))
    assume(np.all(np.abs(np.abs(d) - cut[None, :, None]) > 1e-9))
    d1 = mass_density(s["mass"], geometry_for(s["positions"], s["l"], kernel))
    d2 = mass_density(s["mass"], geometry_for(pos2, s["l"], kernel))
    np.testing.assert_allclose(d2, d1, rtol=1e-9)


def test_ghosts_contribute_to_real_parcels_but_get_no_sums():
    s = random_state(11, 50)
    kernel = Gaussian()
    n_real = 30
    pos, l = s["positions"], s["l"]
    pairs = brute_pairs(pos, kernel.search_radius(l), kernel.window)
    full = pair_geometry(pos, l, pairs, kernel)
    ghost = pair_geometry(pos, l, pairs, kernel, n_real=n_real)
    # ghost-ghost pairs are dropped, every other pair is kept
    assert len(ghost) == int(np.sum((pairs.i < n_real) | (pairs.j < n_real)))
    assert len(ghost) < len(full)
    m, rho = s["mass"], s["density"]
    np.testing.assert_array_equal(mass_density(m, ghost).shape, (n_real,))
    np.testing.assert_allclose(mass_density(m, ghost), mass_density(m, full)[:n_real],
                               rtol=1e-14)
    args = (s["sxx"], s["syy"], s["sxy"], s["N"], s["t"], m, rho)
    np.testing.assert_allclose(internal_force(*args, ghost), internal_force(*args, full)[:n_real],
                               rtol=1e-12, atol=1e-14)
    rg = velocity_gradient(s["velocity"], m, rho, ghost)
    rf = velocity_gradient(s["velocity"], m, rho, full)
    np.testing.assert_allclose(rg.dvdx, rf.dvdx[:n_real], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(interpolate(s["N"], m, rho, ghost),
                               interpolate(s["N"], m, rho, full)[:n_real], rtol=1e-12)


def test_mirror_ghosts_make_a_wall_force_normal_to_the_wall():
    # Parcels in y > 0 above a straight wall y = 0; each gets a mirror ghost with
    # y -> -y and sxy -> -sxy (section 3.3). Under an isotropic compressive stress
    # the ghosts push the real parcels away from the wall (+y), with no net x force.
    kernel = Gaussian()
    real = lattice(8, 1.0, origin=(0.0, 0.5))
    n_real = real.shape[0]
    ghosts = real * np.array([1.0, -1.0])
    pos = np.concatenate([real, ghosts])
    n = pos.shape[0]
    geom = geometry_for(pos, 1.0, kernel, n_real=n_real)
    m = np.ones(n)
    rho = np.concatenate([mass_density(m, geom)] * 2)
    s = np.full(n, -100.0)
    N, t = np.full(n, 0.6), np.full(n, 0.2)
    force = internal_force(s, s, np.zeros(n), N, t, m, rho, geom)
    total = force.sum(axis=0)
    assert total[1] > 0
    assert abs(total[0]) < 1e-10 * abs(total[1])


def test_bad_input_names_the_parameter():
    pos = lattice(3, 1.0)
    kernel = Gaussian()
    with pytest.raises(ValueError, match=r"n_real = 12 is outside the allowed range \[0, 9\]"):
        geometry_for(pos, 1.0, kernel, n_real=12)
    with pytest.raises(ValueError, match=r"pair index 9 is outside"):
        pair_geometry(pos, 1.0, (np.array([0]), np.array([9])), kernel)
    with pytest.raises(ValueError, match=r"pairs\[1\] = \(2, 2\) pairs a particle with itself"):
        pair_geometry(pos, 1.0, (np.array([0, 2]), np.array([1, 2])), kernel)
    with pytest.raises(ValueError, match=r"smoothing_length must have shape \(9,\)"):
        pair_geometry(pos, np.ones(4), (np.array([0]), np.array([1])), kernel)
    geom = geometry_for(pos, 1.0, kernel)
    with pytest.raises(ValueError, match=r"mass must have shape \(9,\)"):
        mass_density(np.ones(8), geom)
    with pytest.raises(ValueError, match=r"velocity must have shape \(9, 2\)"):
        velocity_gradient(np.ones(9), np.ones(9), np.ones(9), geom)
    with pytest.raises(ValueError, match=r"thickness must have shape \(9,\)"):
        one = np.ones(9)
        internal_acceleration(one, one, one, one, one[:3], one, one, geom)


def test_empty_pairs_leave_only_self_terms():
    pos = np.array([[0.0, 0.0], [100.0, 0.0]])
    kernel = Gaussian()
    geom = geometry_for(pos, 1.0, kernel)
    assert len(geom) == 0
    np.testing.assert_allclose(mass_density(np.array([2.0, 3.0]), geom),
                               np.array([2.0, 3.0]) / math.pi)


def all_operators(s, kernel, backend, n_real=None, uniform=False):
    pos, l = s["positions"], (1.1 if uniform else s["l"])
    pairs = brute_pairs(pos, kernel.search_radius(l), kernel.window)
    g = pair_geometry(pos, l, pairs, kernel, n_real=n_real, backend=backend)
    assert g.backend == backend
    m, rho = s["mass"], s["density"]
    rates = velocity_gradient(s["velocity"], m, rho, g)
    return {
        "geometry": np.stack([g.dx, g.dy, g.r, g.w, g.gx, g.gy]),
        "density": mass_density(m, g),
        "interp": interpolate(s["N"], m, rho, g),
        "rates": np.stack([rates.dudx, rates.dudy, rates.dvdx, rates.dvdy]),
        "force": internal_force(s["sxx"], s["syy"], s["sxy"], s["N"], s["t"], m, rho, g),
    }


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40), ghosts=st.integers(0, 10),
       name=st.sampled_from(kernels.available()), uniform=st.booleans())
def test_numba_and_numpy_paths_agree(seed, n, ghosts, name, uniform):
    kernel = kernels.get(name)()
    s = random_state(seed, n + ghosts)
    a = all_operators(s, kernel, "numpy", n_real=n, uniform=uniform)
    b = all_operators(s, kernel, "numba", n_real=n, uniform=uniform)
    for key in a:
        scale = np.abs(a[key]).max() if a[key].size else 0.0
        np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-13 * scale, err_msg=key)


def test_default_backend_is_numba_and_bad_backend_is_named():
    pos = lattice(3, 1.0)
    assert geometry_for(pos, 1.0, Gaussian()).backend == "numba"
    with pytest.raises(ValueError, match=r"backend = 'cuda' is not one of 'auto', 'numpy'"):
        pair_geometry(pos, 1.0, brute_pairs(pos, 2.0), Gaussian(), backend="cuda")


def test_operators_run_with_numba_disabled():
    # NUMBA_DISABLE_JIT=1 runs the compiled loops as plain Python: same numbers.
    code = (
        "import numpy as np, json\n"
        "from riverice.kernels import Gaussian\n"
        "from riverice.sph import pair_geometry, mass_density, internal_force\n"
        "rng = np.random.default_rng(5)\n"
        "p = rng.uniform(0, 4, (25, 2)); i, j = np.triu_indices(25, 1)\n"
        "out = {}\n"
        "for be in ('numpy', 'numba'):\n"
        "    g = pair_geometry(p, 1.0, (i, j), Gaussian(), backend=be)\n"
        "    m = np.ones(25); M = mass_density(m, g)\n"
        "    s = rng.normal(size=25)\n"
        "    f = internal_force(s, s, s, m, m, m, M, g)\n"
        "    out[be] = [M.tolist(), f.tolist()]\n"
        "    rng = np.random.default_rng(5); rng.uniform(0, 4, (25, 2))\n"
        "import numba; print(json.dumps([numba.config.DISABLE_JIT, out]))\n"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    disabled, out = json.loads(proc.stdout)
    assert disabled
    np.testing.assert_allclose(out["numba"][0], out["numpy"][0], rtol=1e-13)
    np.testing.assert_allclose(out["numba"][1], out["numpy"][1], rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("search_name", neighbours.available())
@pytest.mark.parametrize("kernel", [Gaussian(), GaussianCircle(), kernels.get("quintic_spline")()],
                         ids=["square", "circle", "quintic"])
def test_every_neighbour_search_feeds_the_operators(search_name, kernel):
    # The kernel's window and search radius, passed to any registered search, give the
    # same density as the reference pairs; on the paper's lattice the square window
    # finds the edge parcels of eq. 45.
    search = neighbours.get(search_name)()
    dx = 50.0
    pos = lattice(15, dx)
    pos = pos + np.random.default_rng(1).uniform(-0.1, 0.1, pos.shape) * (kernel.window == "circle")
    l = np.full(pos.shape[0], dx)
    mass = np.full(pos.shape[0], 2500.0)
    pairs = search.pairs(pos, kernel.search_radius(l), window=kernel.window)
    got = mass_density(mass, pair_geometry(pos, l, pairs, kernel))
    ref = mass_density(mass, geometry_for(pos, l, kernel))
    np.testing.assert_allclose(got, ref, rtol=1e-13)
    if kernel.window == "square":
        inner = interior(pos, 2 * kernel.support * dx)
        np.testing.assert_allclose(got[inner], 0.999928, atol=1e-6)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_unvalidated_geometry_equals_validated(backend):
    # validate=False (the Simulation's trusted path) skips only the index checks:
    # on valid pairs, with ghosts, the geometry is identical; validate=True still rejects
    pos = lattice(5, 1.0) + 0.1 * np.sin(np.arange(50.0)).reshape(25, 2)
    pos = np.concatenate([pos, pos[:5] * np.array([1.0, -1.0])])
    l = np.linspace(1.0, 1.3, pos.shape[0])
    kernel = Gaussian()
    pairs = neighbours.get("brute-force")().pairs(pos, kernel.search_radius(l), kernel.window)
    a = pair_geometry(pos, l, pairs, kernel, n_real=25, backend=backend)
    b = pair_geometry(pos, l, pairs, kernel, n_real=25, backend=backend, validate=False)
    assert len(a) > 0
    for name in ("i", "j", "dx", "dy", "r", "w", "gx", "gy", "w_self"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    with pytest.raises(ValueError, match=r"pairs a particle with itself"):
        pair_geometry(pos, l, (np.array([0, 3]), np.array([1, 3])), kernel, validate=True)
    with pytest.raises(ValueError, match=r"pair index 30 is outside"):
        pair_geometry(pos, l, (np.array([0]), np.array([30])), kernel, validate=True)


def test_pair_geometry_refuses_bad_smoothing_lengths_and_positions():
    pos = np.array([[0.0, 0.0], [1.0, 0.0]])
    pairs = (np.array([0]), np.array([1]))
    for l, words in ((-1.0, r"smoothing_length\[0\] = -1.0; must be finite and > 0"),
                     (0.0, r"smoothing_length\[0\] = 0.0"),
                     (np.array([1.0, np.nan]), r"smoothing_length\[1\] = nan")):
        for backend in ("numpy", "numba"):
            with pytest.raises(ValueError, match=words):
                pair_geometry(pos, l, pairs, Gaussian(), backend=backend)
    with pytest.raises(ValueError, match=r"positions\[\(1, 0\)\] = nan is not finite"):
        pair_geometry(np.array([[0.0, 0.0], [np.nan, 0.0]]), 1.0, pairs, Gaussian())
