"""The coupling step: parcels -> nodes (eq. 16, Gaussian) and nodes -> parcel positions."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from riverice.constants import RHO_ICE
from riverice.hydro.coupling import PointSampler, default_kernel, ice_cover_from_parcels
from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import rectangle_mesh
from riverice.parcels import Parcels


def lattice_parcels(x0, x1, y0, y1, spacing, conc=0.6, thick=0.2, vel=(0.4, -0.1)):
    xs = np.arange(x0 + spacing / 2, x1, spacing)
    ys = np.arange(y0 + spacing / 2, y1, spacing)
    xx, yy = np.meshgrid(xs, ys)
    pos = np.column_stack([xx.ravel(), yy.ravel()])
    n = pos.shape[0]
    mass = spacing**2 * RHO_ICE * conc * thick
    p = Parcels.from_arrays(pos, mass, spacing, thick, conc, velocity=np.tile(vel, (n, 1)))
    p.density[:] = RHO_ICE * conc * thick  # M = rho_i N t, so dA = m / M = spacing^2
    return p


def test_gaussian_kernel_is_normalised():
    r = np.linspace(0, 10, 20001)
    w = default_kernel().w(r, 1.3)
    integral = np.trapezoid(2 * np.pi * r * w, r)
    assert integral == pytest.approx(1.0 - np.exp(-9.0), rel=1e-6)  # cut at r < 3 l
    assert w[0] == pytest.approx(1.0 / (np.pi * 1.3**2))  # eq. 17


def test_uniform_ice_field_is_reproduced_inside():
    mesh = rectangle_mesh(1000.0, 400.0, 20, 8)
    parcels = lattice_parcels(0, 1000, 0, 400, 25.0)
    ice = ice_cover_from_parcels(mesh, parcels)
    x, y = mesh.nodes.T
    inner = (x > 100) & (x < 900) & (y > 100) & (y < 300)
    assert np.allclose(ice.concentration[inner], 0.6, rtol=1e-3)
    assert np.allclose(ice.thickness[inner], 0.2, rtol=1e-3)
    assert np.allclose(ice.velocity[inner], [0.4, -0.1], rtol=1e-12)
    assert not ice.grounded.any()


def test_ice_edge_tapers_and_open_water_stays_open():
    mesh = rectangle_mesh(1000.0, 100.0, 40, 4)
    parcels = lattice_parcels(0, 400, 0, 100, 20.0)
    parcels.grounded[:] = True
    ice = ice_cover_from_parcels(mesh, parcels)
    x = mesh.nodes[:, 0]
    assert np.all(ice.concentration[x > 500] == 0.0)
    assert np.all(ice.velocity[x > 500] == 0.0)
    assert np.all(ice.grounded[(x < 350)])
    assert not ice.grounded[x > 500].any()


@given(st.lists(st.tuples(st.floats(0, 100), st.floats(0, 20)), min_size=1, max_size=30))
def test_sampling_a_linear_field_is_exact(points):
    mesh = rectangle_mesh(100.0, 20.0, 10, 3)
    sampler = PointSampler(mesh)
    x, y = mesh.nodes.T
    f = 3.0 * x - 2.0 * y + 0.5
    pts = np.array(points)
    (val,) = sampler.interpolate(pts, f)
    assert np.allclose(val, 3.0 * pts[:, 0] - 2.0 * pts[:, 1] + 0.5, rtol=1e-12, atol=1e-9)


def test_sample_returns_current_slope_depth_and_velocity():
    mesh = rectangle_mesh(100.0, 20.0, 10, 2, bed=-2.0)
    x = mesh.nodes[:, 0]
    eta = 1e-3 * (100.0 - x)
    model = FiniteElementShallowWater(
        mesh, eta, initial_discharge=(1.0, 0.0), inflow_discharge=20.0, outflow_stage=0.0
    )
    s = model.sample(np.array([[50.0, 10.0], [10.0, 5.0], [500.0, 5.0]]))
    assert np.allclose(s.deta_dx[:2], -1e-3) and np.allclose(s.deta_dy, 0.0, atol=1e-15)
    assert s.depth[0] == pytest.approx(2.05)
    assert s.u[0] == pytest.approx(1.0 / 2.05)
    assert s.depth[2] == pytest.approx(model.depth[np.argmax(x)])  # outside: nearest node


def test_advance_with_parcels_moves_ice_onto_the_nodes():
    mesh = rectangle_mesh(500.0, 100.0, 10, 2)
    model = FiniteElementShallowWater(
        mesh, 3.0, inflow_discharge=100.0, outflow_stage=3.0, initial_discharge=(1.0, 0.0)
    )
    v0 = model.volume()
    parcels = lattice_parcels(0, 200, 0, 100, 25.0)
    model.advance(10.0, parcels)
    assert model.time == pytest.approx(10.0)
    assert model.ice.concentration.max() > 0.5
    assert model.ice.concentration[mesh.nodes[:, 0] > 350].max() == 0.0
    # the water volume moved only by the boundary fluxes over 10 s
    assert abs(model.volume() - v0) < 1e-2 * v0


def test_locate_agrees_with_the_exact_triangle_finder():
    from matplotlib.tri import Triangulation

    from riverice.hydro.generators import channel_mesh

    mesh = channel_mesh([[0, 0], [60, 20], [120, 0]], 15.0, 30, 4)
    sampler = PointSampler(mesh)
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(-5, 125, 400), rng.uniform(-15, 35, 400)])
    exact = Triangulation(mesh.nodes[:, 0], mesh.nodes[:, 1], mesh.triangles).get_trifinder()
    ref = exact(pts[:, 0], pts[:, 1])
    got = sampler.locate(pts)
    inside = ref >= 0
    # on shared edges either neighbour is right: compare the interpolation weights' validity
    assert np.array_equal(got >= 0, inside)
    assert np.mean(got[inside] == ref[inside]) > 0.99
