"""The implicit velocity step: compiled Jacobian assembly against the sparse-product reference.

The Jacobian of the SPH internal force (eqs. 25-28 into eq. 5 into eqs. 20-21,
ghosts included) plus the zig-zag damping is built two ways
(:mod:`riverice.integrators.jacobian`); both must give the same matrix to
round-off and the same implicit step. Also: the linearisation is built once
per step, and the law's viscosities get the time step (EVP law).
"""

import numpy as np
import pytest

from riverice.boundaries.images import ImageBoundary
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.integrators import LeapfrogImplicit, LeapfrogRK4
from riverice.integrators import implicit as implicit_module
from riverice.integrators.implicit import rest_shear_jacobian
from riverice.integrators.jacobian import (
    JacobianWorkspace,
    compiled_jacobian,
    compiled_jacobian_times,
    reference_jacobian,
    rest_shear_coefficients,
)
from riverice.integrators.viscosity import law_viscosities
from riverice.laws import ElasticViscousPlasticLaw, LinearViscousLaw, ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels


def random_problem(seed: int, damping_time: float = 20.0, law=None, held_fraction=0.25,
                   critical_fraction=0.25, fixed_ghosts=3, copying_ghosts=0):
    """A jittered, compacted ice field beside banks and a boom, with random velocities.

    Some parcels are marked critical (eq. 50: zero viscosity), some held (stopped),
    half the ghosts get the reflection R = I - 2 n n^T of an oblique wall (random
    unit normal n: a straight channel has only diagonal R), a few ghosts are
    turned into fixed particles (R = 0), and ``copying_ghosts`` of them into fixed
    particles that carry the stress of a random parcel (velocity map 0, stress map
    I: :meth:`riverice.boundaries.base.Ghosts.stress_maps`).
    """
    rng = np.random.default_rng(seed)
    channel = Channel.straight(400.0, 100.0, booms_at=(300.0,))
    p = lattice_parcels(150.0, 300.0, 0.0, 100.0, 12.5, 0.2, 0.6)
    p.position += rng.uniform(-3.0, 3.0, p.position.shape)
    p.position[:, 1] = np.clip(p.position[:, 1], 0.5, 99.5)
    p.position[:, 0] = np.clip(p.position[:, 0], 150.0, 299.5)
    p.mass *= rng.uniform(0.8, 1.2, p.n)
    p.smoothing_length *= rng.uniform(0.9, 1.3, p.n)
    p.velocity[:] = rng.normal(0.0, 0.05, (p.n, 2))
    if law is None:
        law = ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic", release="never")
    sim = Simulation(p, channel, law=law,
                     boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                     hydrodynamics=UniformCurrent((0.6, 0.0)), damping_time=damping_time)
    sim.state.dt_previous = 2.0
    problem = sim.evaluate()
    n = problem.parcels.n
    problem.parcels.critical[:] = rng.random(n) < critical_fraction
    problem.held = rng.random(n) < held_fraction
    ng = problem.ghost_source.size
    assert ng > fixed_ghosts
    refl = problem.ghost_reflection.copy()
    oblique = rng.random(ng) < 0.5
    angle = rng.uniform(0.0, np.pi, oblique.sum())
    normal = np.column_stack([np.cos(angle), np.sin(angle)])
    refl[oblique] = np.eye(2) - 2.0 * normal[:, :, None] * normal[:, None, :]
    chosen = rng.choice(ng, fixed_ghosts + copying_ghosts, replace=False)
    refl[chosen] = 0.0
    problem.ghost_reflection = refl
    if copying_ghosts:
        copying = chosen[fixed_ghosts:]
        s_src = problem.ghost_source.copy()
        s_src[copying] = rng.integers(0, n, copying.size)
        s_refl = refl.copy()
        s_refl[copying] = np.eye(2)
        problem.ghost_stress_source, problem.ghost_stress_reflection = s_src, s_refl
    return problem


def viscosities(problem):
    return law_viscosities(problem.law, problem.rates, problem.pressure, problem.parcels)


@pytest.mark.parametrize("seed, damping_time", [(0, 20.0), (1, np.inf), (2, 60.0)])
def test_compiled_jacobian_equals_the_sparse_products(seed, damping_time):
    problem = random_problem(seed, damping_time)
    n = problem.parcels.n
    assert problem.ghost_source.size > 0 and problem.parcels.critical.any()
    zeta, eta = viscosities(problem)
    assert np.any(zeta == 0) and np.any(zeta > 0)
    ref = reference_jacobian(problem, zeta, eta).matrix
    new = compiled_jacobian(problem, zeta, eta)
    assert new.matrix.shape == ref.shape == (2 * n, 2 * n)
    scale = abs(ref).max()
    assert scale > 0
    assert abs(new.matrix - ref).max() <= 1e-12 * scale
    # the stored diagonal positions are those of (k, k), (k, n+k), (n+k, k), (n+k, n+k)
    dense = new.matrix.toarray()
    k = np.arange(n)
    for c, (r, s) in enumerate([(k, k), (k, n + k), (n + k, k), (n + k, n + k)]):
        np.testing.assert_array_equal(new.matrix.data[new.diagonal[:, c]], dense[r, s])
    assert new.matrix.has_sorted_indices
    csr = new.matrix.copy()
    csr.sort_indices()
    np.testing.assert_array_equal(csr.indices, new.matrix.indices)


@pytest.mark.parametrize("seed", [10, 11])
def test_compiled_jacobian_with_fixed_particles_carrying_a_parcels_stress(seed):
    """Both assemblies and the matrix-free product agree when fixed particles copy a stress."""
    problem = random_problem(seed, copying_ghosts=6)
    zeta, eta = viscosities(problem)
    ref = reference_jacobian(problem, zeta, eta).matrix
    new = compiled_jacobian(problem, zeta, eta)
    scale = abs(ref).max()
    assert abs(new.matrix - ref).max() <= 1e-12 * scale
    # the copies matter: the same problem without them gives another matrix
    src, refl = problem.ghost_stress_source, problem.ghost_stress_reflection
    problem.ghost_stress_source = problem.ghost_stress_reflection = None
    without = reference_jacobian(problem, zeta, eta).matrix
    assert abs(without - ref).max() > 1e-6 * scale
    problem.ghost_stress_source, problem.ghost_stress_reflection = src, refl
    vel = np.random.default_rng(seed).normal(0.0, 0.1, (problem.parcels.n, 2))
    product = compiled_jacobian_times(problem, zeta, eta, vel)
    expected = ref @ np.concatenate([vel[:, 0], vel[:, 1]])
    np.testing.assert_allclose(product, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_held_parcels_are_left_out_and_the_product_needs_no_matrix():
    """Skipping held parcels keeps the free block; (A + Z) u without the matrix is A @ u."""
    problem = random_problem(8)
    held = problem.held
    n = problem.parcels.n
    assert held.any() and not held.all()
    zeta, eta = viscosities(problem)
    full = compiled_jacobian(problem, zeta, eta)
    part = compiled_jacobian(problem, zeta, eta, skip=held)
    assert part.matrix.nnz < full.matrix.nnz
    np.testing.assert_array_equal(part.skipped, held)
    free = np.flatnonzero(~np.concatenate([held, held]))
    gone = np.flatnonzero(np.concatenate([held, held]))
    dense_full = full.matrix.toarray()
    dense_part = part.matrix.toarray()
    np.testing.assert_array_equal(dense_part[np.ix_(free, free)], dense_full[np.ix_(free, free)])
    assert np.all(dense_part[:, gone] == 0) and np.all(dense_part[gone] == 0)
    rng = np.random.default_rng(9)
    vel = rng.normal(0.0, 0.1, (n, 2))
    product = compiled_jacobian_times(problem, zeta, eta, vel)
    expected = full.matrix @ np.concatenate([vel[:, 0], vel[:, 1]])
    np.testing.assert_allclose(product, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("seed, copying", [(20, 0), (21, 6)])
def test_compiled_rest_shear_equals_the_sparse_products(seed, copying):
    """The rest state's frame shear in the compiled pass is the sparse-product term.

    Random frame directions and rest viscosities on some parcels (zero on the
    rest), oblique images, fixed particles with and without a copied stress;
    the matrix with and without the held parcels' rows and columns, and the
    matrix-free product.
    """
    problem = random_problem(seed, copying_ghosts=copying)
    n = problem.parcels.n
    rng = np.random.default_rng(seed)
    zeta, eta = viscosities(problem)
    eta_c = np.where(rng.random(n) < 0.6, rng.uniform(1e8, 1e9, n), 0.0)
    angle = rng.uniform(0.0, np.pi, n)
    rest = (eta_c, np.cos(angle), np.sin(angle))
    ref = (reference_jacobian(problem, zeta, eta).matrix
           + rest_shear_jacobian(problem, *rest)).tocsr()
    coefficients = rest_shear_coefficients(problem, *rest)
    new = compiled_jacobian(problem, zeta, eta, rest=coefficients)
    scale = abs(ref).max()
    assert abs(new.matrix - ref).max() <= 1e-12 * scale
    # the rest shear matters: without it the matrix differs
    assert abs(compiled_jacobian(problem, zeta, eta).matrix - ref).max() > 1e-3 * scale
    held = problem.held
    part = compiled_jacobian(problem, zeta, eta, skip=held, rest=coefficients)
    free = np.flatnonzero(~np.concatenate([held, held]))
    np.testing.assert_allclose(part.matrix.toarray()[np.ix_(free, free)],
                               ref.toarray()[np.ix_(free, free)], rtol=0, atol=1e-12 * scale)
    vel = rng.normal(0.0, 0.1, (n, 2))
    product = compiled_jacobian_times(problem, zeta, eta, vel, rest=coefficients)
    expected = ref @ np.concatenate([vel[:, 0], vel[:, 1]])
    np.testing.assert_allclose(product, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_rest_coefficients_of_the_wrong_shape_are_refused():
    problem = random_problem(22)
    zeta, eta = viscosities(problem)
    n = problem.parcels.n
    with pytest.raises(ValueError, match=r"rest coefficients must have shapes"):
        compiled_jacobian(problem, zeta, eta, rest=(np.zeros((n, 3)), np.zeros((n - 1, 4))))


def test_a_reused_workspace_gives_the_same_matrix():
    """The assembly's scratch buffers kept from step to step (grown, then reused) change nothing."""
    work = JacobianWorkspace()
    for seed in (8, 3, 8):  # different problems in turn through one workspace
        problem = random_problem(seed)
        zeta, eta = viscosities(problem)
        fresh = compiled_jacobian(problem, zeta, eta, skip=problem.held)
        kept = compiled_jacobian(problem, zeta, eta, skip=problem.held, workspace=work)
        assert work.columns.size > 0
        for name in ("indptr", "indices", "data"):
            np.testing.assert_array_equal(getattr(kept.matrix, name), getattr(fresh.matrix, name))
        np.testing.assert_array_equal(kept.diagonal, fresh.diagonal)


def test_compiled_jacobian_of_a_linear_viscous_law_and_no_ghost_velocity():
    """A law without stoppage (all viscosities non-zero) and every ghost fixed (R = 0)."""
    problem = random_problem(5, law=LinearViscousLaw(zeta=3e5), fixed_ghosts=0)
    problem.ghost_reflection = np.zeros_like(problem.ghost_reflection)
    zeta, eta = viscosities(problem)
    ref = reference_jacobian(problem, zeta, eta).matrix
    new = compiled_jacobian(problem, zeta, eta).matrix
    assert abs(new - ref).max() <= 1e-12 * abs(ref).max()


@pytest.mark.parametrize("copying", [0, 6])
def test_jacobian_is_the_derivative_of_the_internal_acceleration(copying):
    """A @ [u; v] is the viscous part of eqs. 20-21 at the velocity (u, v), ghosts as R v.

    With ``copying`` fixed particles that carry the stress of a parcel (zero
    velocity, the parcel's stress and N t: what the fixed-particle treatment does).
    """
    from riverice.laws import StrainRates
    from riverice.sph import internal_acceleration, velocity_gradient

    problem = random_problem(3, damping_time=np.inf, fixed_ghosts=0, copying_ghosts=copying)
    zeta, eta = viscosities(problem)
    a_mat = compiled_jacobian(problem, zeta, eta).matrix
    g = problem.geometry
    n = g.n_real
    rng = np.random.default_rng(7)
    vel = rng.normal(0.0, 0.1, (n, 2))
    refl = problem.ghost_reflection.reshape(-1, 2, 2)
    ghost_v = np.einsum("gab,gb->ga", refl, vel[problem.ghost_source])
    rates: StrainRates = velocity_gradient(np.vstack([vel, ghost_v]), problem.mass_all,
                                           problem.density_all, g)
    nt_ = problem.concentration_all[:n] * problem.thickness_all[:n]
    div = rates.dudx + rates.dvdy
    # eq. 5 without the pressure term: sigma = 2 eta eps + (zeta - eta) D I
    sxx = (2 * eta * rates.dudx + (zeta - eta) * div)
    syy = (2 * eta * rates.dvdy + (zeta - eta) * div)
    sxy = eta * (rates.dudy + rates.dvdx)
    s_src, s_refl = problem.ghost_stress_map()
    s_refl = s_refl.reshape(-1, 2, 2)
    if copying:  # the velocity map of a copying particle is zero, its stress map I
        copies = np.all(refl == 0, axis=(1, 2)) & np.all(s_refl == np.eye(2), axis=(1, 2))
        assert copies.sum() == copying
    s = np.array([[sxx, sxy], [sxy, syy]]).transpose(2, 0, 1)[s_src]
    ghost_s = np.einsum("gab,gbc,gcd->gad", s_refl, s, s_refl)
    # the ghosts carry the stress of their parcel with its N t (the reference's choice)
    scale_g = nt_[s_src] / (problem.concentration_all[n:] * problem.thickness_all[n:])
    all_s = [np.concatenate([c, ghost_s[:, a, b] * scale_g])
             for c, (a, b) in ((sxx, (0, 0)), (syy, (1, 1)), (sxy, (0, 1)))]
    acc = internal_acceleration(*all_s, problem.concentration_all, problem.thickness_all,
                                problem.mass_all, problem.density_all, g)
    lin = a_mat @ np.concatenate([vel[:, 0], vel[:, 1]])
    np.testing.assert_allclose(np.column_stack([lin[:n], lin[n:]]), acc,
                               rtol=1e-10, atol=1e-12 * np.abs(acc).max())


@pytest.mark.parametrize("seed", [0, 4])
def test_implicit_step_gives_the_same_velocities_both_ways(seed):
    problem = random_problem(seed)
    assert problem.held.any() and not problem.held.all()
    compiled = LeapfrogImplicit(courant=0.3, assembly="compiled")
    reference = LeapfrogImplicit(courant=0.3, assembly="reference")
    dt_c = compiled.time_step(problem)
    v_c = compiled.new_velocity(problem, dt_c)
    dt_r = reference.time_step(problem)
    v_r = reference.new_velocity(problem, dt_r)
    assert dt_c == pytest.approx(dt_r, rel=1e-12)
    assert np.all(v_c[problem.held] == 0.0) and np.all(v_r[problem.held] == 0.0)
    free = ~problem.held
    assert np.abs(v_r[free]).max() > 1e-3
    np.testing.assert_allclose(v_c, v_r, rtol=0, atol=1e-10 * np.abs(v_r).max())


def test_auto_assembly_follows_the_geometry_backend():
    problem = random_problem(6)
    auto = LeapfrogImplicit()
    assert problem.geometry.backend == "numba"
    assert auto.linear_parts(problem).jacobian.diagonal is not None
    with pytest.raises(ValueError, match="assembly = 'fast' is not one of"):
        LeapfrogImplicit(assembly="fast")


def test_linearisation_is_built_once_per_step(monkeypatch):
    calls = []
    original = implicit_module.compiled_jacobian

    def counting(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(implicit_module, "compiled_jacobian", counting)
    problem = random_problem(0)
    integ = LeapfrogImplicit(courant=0.3, assembly="compiled")
    dt = integ.time_step(problem)
    integ.advance(problem, dt)
    assert len(calls) == 1
    # another integrator does not reuse what this one built
    LeapfrogImplicit(courant=0.3, assembly="compiled").time_step(problem)
    assert len(calls) == 2


# ---------------------------------------------------------------- viscosities and dt


def test_law_viscosities_pass_dt_to_the_evp_law():
    law = ElasticViscousPlasticLaw(elastic_time_scale=10.0, delta_min=1e-7)
    problem = random_problem(1, law=law)
    args = (problem.rates, problem.pressure, problem.parcels)
    z5, e5 = law_viscosities(law, *args, dt=5.0)
    zs, es = law.viscosities(*args, dt=5.0)
    np.testing.assert_array_equal(z5, zs)
    np.testing.assert_array_equal(e5, es)
    z_long, _ = law_viscosities(law, *args)
    assert np.all(z5 < z_long)  # a step of 5 s = T/2 is far from the long-step limit
    np.testing.assert_allclose(z5, z_long * 0.5 / 2.5)  # zeta_eff = a zeta / (2 + a), a = 0.5


def test_implicit_step_uses_the_evp_viscosities_of_the_stress_step():
    """The Jacobian linearises the stress the law returned, advanced over the dt hint (2 s)."""
    law = ElasticViscousPlasticLaw(elastic_time_scale=10.0, delta_min=1e-7)
    problem = random_problem(2, law=law)
    assert problem.dt_previous == 2.0
    parts = LeapfrogImplicit(assembly="compiled").linear_parts(problem)
    zeta, eta = law.viscosities(problem.rates, problem.pressure, problem.parcels, dt=2.0)
    expected = compiled_jacobian(problem, zeta, eta, skip=problem.held).matrix
    assert abs(parts.jacobian.matrix - expected).max() == 0.0
    z_long, e_long = law.viscosities(problem.rates, problem.pressure, problem.parcels)
    undamped = compiled_jacobian(problem, z_long, e_long, skip=problem.held).matrix
    assert abs(parts.jacobian.matrix - undamped).max() > 0.1 * abs(undamped).max()


def test_explicit_viscous_limit_uses_the_evp_step_viscosities():
    law = ElasticViscousPlasticLaw(elastic_time_scale=10.0, delta_min=1e-2)
    problem = random_problem(3, law=law)
    rk4 = LeapfrogRK4(max_time_step=1e6, courant=1e6)
    dt_evp = rk4.time_step(problem)
    problem.dt_previous = float("nan")  # no hint: the long-step (Hibler) viscosities
    dt_long = rk4.time_step(problem)
    assert dt_evp > dt_long


def test_law_viscosities_without_dt_keyword_and_include_critical():
    class OldStyleLaw(LinearViscousLaw):
        def viscosities(self, rates, pressure, parcels=None):  # no dt
            return super().viscosities(rates, pressure, parcels)

    problem = random_problem(4, law=OldStyleLaw(zeta=2e5))
    z, _ = law_viscosities(problem.law, problem.rates, problem.pressure, problem.parcels, dt=3.0)
    assert np.all(z == 2e5)
    vp = ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic")
    crit = problem.parcels.critical
    assert crit.any()
    z0, _ = law_viscosities(vp, problem.rates, problem.pressure, problem.parcels)
    z1, _ = law_viscosities(vp, problem.rates, problem.pressure, problem.parcels,
                            include_critical=True)
    assert np.all(z0[crit] == 0) and np.all(z1[crit] > 0)
    np.testing.assert_array_equal(z0[~crit], z1[~crit])
