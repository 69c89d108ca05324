"""External forces (eqs. 29-34, 37-39) and prescribed currents."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from riverice.forces import (
    ExternalForces,
    apply_bed_friction,
    bed_friction_magnitude,
    drag_coefficient_from_manning,
    gravity,
    water_drag,
    wind_drag,
    zigzag_damping,
)
from riverice.hydro import HYDRODYNAMICS
from riverice.hydro.prescribed import FunctionCurrent, UniformCurrent


def test_water_drag_eq31_32_value_and_direction():
    f = water_drag(np.array([0.6]), np.array([[0.1, 0.0]]), np.array([[0.6, 0.0]]), 0.02)
    assert f[0, 0] == pytest.approx(0.6 * 1000 * 0.02 * 0.5 * 0.5)
    assert f[0, 1] == 0.0
    f = water_drag(np.array([1.0]), np.array([[0.0, 0.3]]), np.array([[0.4, 0.0]]), 0.01)
    rel = np.array([0.4, -0.3])
    np.testing.assert_allclose(f[0], 1000 * 0.01 * 0.5 * rel)


def test_wind_drag_and_gravity_eq34_corrected():
    f = wind_drag(np.array([0.5]), np.array([[3.0, 4.0]]), 0.002)
    np.testing.assert_allclose(f[0], 0.5 * 1.29 * 0.002 * 5.0 * np.array([3.0, 4.0]))
    g = gravity(np.array([100.0]), np.array([1e-4]), np.array([-2e-4]))
    # eq. 34 as meant: the y-component uses d(eta)/dy, not a copy of eq. 33
    np.testing.assert_allclose(g[0], [-100 * 9.81 * 1e-4, 100 * 9.81 * 2e-4])


def test_manning_drag_coefficient_formula_and_errors():
    cw = drag_coefficient_from_manning(0.03, np.array([4.0]))
    assert cw[0] == pytest.approx(9.81 * 0.03**2 / 2.0 ** (1 / 3))
    with pytest.raises(ValueError, match="depth"):
        drag_coefficient_from_manning(0.03, np.array([np.inf]))
    forces = ExternalForces(water_drag_coefficient=None, manning_n=0.03)
    assert forces.drag_coefficient(np.array([4.0]))[0] == pytest.approx(cw[0])
    with pytest.raises(ValueError, match="manning_n"):
        ExternalForces(water_drag_coefficient=None, manning_n=None)


def test_bed_friction_magnitude_eq37_only_when_grounded():
    f = bed_friction_magnitude(np.array([0.6, 0.6]), np.array([2.0, 2.0]), np.array([1.0, 5.0]),
                               0.5)
    assert f[0] == pytest.approx(0.6 * (917 * 2.0 - 1000 * 1.0) * 9.81 * 0.5)
    assert f[1] == 0.0


@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(-1, 1), st.floats(-1, 1),
       st.floats(0, 2), st.floats(0.1, 20))
@example(5e-324, 5e-324, 0.0, 1.0, 0.0, 1.0)  # subnormal speed: the local frame stays unit
@example(5e-324, 5e-324, 0.0, 1.0, 1.0, 1.0)
def test_bed_friction_never_reverses_motion(u, v, ax, ay, f, dt):
    """Eqs. 38-39 (errata: magnitudes): friction may stop a parcel, never reverse it."""
    v0 = np.array([[u, v]])
    free = v0 + dt * np.array([[ax, ay]])
    v1 = apply_bed_friction(v0, np.array([[ax, ay]]), np.array([f]), dt)
    speed0 = np.hypot(u, v)
    if speed0 > 0:
        e = v0[0] / speed0
        along_free = free[0] @ e
        along = v1[0] @ e
        if along_free >= 0:
            assert -1e-12 <= along <= along_free + 1e-12
    # friction never adds energy beyond the frictionless update
    assert np.hypot(*v1[0]) <= np.hypot(*free[0]) + 1e-9


def test_bed_friction_holds_a_parcel_at_rest_below_threshold():
    v1 = apply_bed_friction(np.zeros((1, 2)), np.array([[0.3, 0.4]]), np.array([1.0]), 10.0)
    np.testing.assert_array_equal(v1, 0.0)
    v1 = apply_bed_friction(np.zeros((1, 2)), np.array([[3.0, 4.0]]), np.array([1.0]), 1.0)
    np.testing.assert_allclose(v1[0], [3.0 - 0.6, 4.0 - 0.8])


def test_prescribed_currents_registered_and_sampled():
    assert {"uniform", "function"} <= set(HYDRODYNAMICS.available())
    pts = np.array([[0.0, 0.0], [10.0, 5.0]])
    s = UniformCurrent((0.6, 0.1), surface_slope=(1e-4, 0.0)).sample(pts)
    np.testing.assert_allclose(s.u, 0.6)
    np.testing.assert_allclose(s.eta, [0.0, 1e-3])
    h = FunctionCurrent(lambda x, y, t: (0.01 * y + t, 0 * x))
    h.advance(2.0)
    np.testing.assert_allclose(h.sample(pts).u, [2.0, 2.05])
    with pytest.raises(ValueError, match="finite"):
        FunctionCurrent(lambda x, y, t: (np.full_like(x, np.nan), x)).sample(pts)
    with pytest.raises(ValueError, match="velocity"):
        UniformCurrent((np.nan, 0.0))


def test_zigzag_mode_invisible_to_gradients_but_damped():
    """Pitfall 2: an alternating velocity on a lattice has zero SPH gradient (eqs. 25-28)."""
    from riverice.kernels import get as get_kernel
    from riverice.neighbours import get as get_search
    from riverice.sph import mass_density, pair_geometry, velocity_gradient

    k = get_kernel("gaussian")()
    xs, ys = np.meshgrid(np.arange(20.0), np.arange(20.0), indexing="ij")
    pos = np.column_stack([xs.ravel(), ys.ravel()]) * 10.0
    n = pos.shape[0]
    l = np.full(n, 10.0)
    pairs = get_search("kdtree")().pairs(pos, k.search_radius(l), window=k.window)
    g = pair_geometry(pos, l, pairs, k)
    m = np.full(n, 100.0)
    rho = mass_density(m, g)
    ix = np.rint(pos[:, 0] / 10).astype(int)
    vel = np.column_stack([0.01 * (-1.0) ** ix, np.zeros(n)])
    rates = velocity_gradient(vel, m, rho, g)
    interior = (ix > 3) & (ix < 16) & (pos[:, 1] > 30) & (pos[:, 1] < 160)
    assert np.max(np.abs(rates.dudx[interior])) < 1e-4 * 0.01 / 10.0
    damp = zigzag_damping(vel, m, rho, g, 1.0 / 60.0)
    # the damping opposes the mode at every interior parcel
    assert np.all(damp[interior, 0] * vel[interior, 0] < 0)
    # and vanishes for a uniform velocity
    np.testing.assert_allclose(zigzag_damping(np.ones((n, 2)), m, rho, g, 0.1), 0.0, atol=1e-15)


def test_zigzag_damping_numba_and_numpy_paths_agree():
    from riverice.kernels import get as get_kernel
    from riverice.neighbours import get as get_search
    from riverice.sph import mass_density, pair_geometry

    rng = np.random.default_rng(1)
    pos = rng.uniform(0, 100, (200, 2))
    l = np.full(200, 10.0) * rng.uniform(0.8, 1.2, 200)
    k = get_kernel("gaussian")()
    pairs = get_search("brute-force")().pairs(pos, k.search_radius(l), window=k.window)
    vel = rng.normal(size=(200, 2))
    m = rng.uniform(1, 2, 200)
    out = {}
    for backend in ("numpy", "numba"):
        g = pair_geometry(pos, l, pairs, k, backend=backend)
        rho = mass_density(m, g)
        out[backend] = zigzag_damping(vel, m, rho, g, 0.1)
    np.testing.assert_allclose(out["numba"], out["numpy"], rtol=1e-10, atol=1e-14)
