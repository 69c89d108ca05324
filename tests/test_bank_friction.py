"""Bank friction that holds ice at rest (issue 4, Fig. 4): stick-slip, rest state, wiring.

- :func:`riverice.integrators.implicit.solve_stick_slip`: eq. 40 read as a
  static and dynamic Coulomb law with the rule of eqs. 38-39;
- the ``"pariset-hausser"`` rest state of :class:`ViscousPlasticLaw` and its
  frame shear (stress and implicit Jacobian agree);
- :class:`Simulation` honours ``BoundaryTreatment.max_time_step`` and calls the
  section-5 input checks of :mod:`riverice.geometry.checks`;
- a small jam with bank friction follows eq. 48's balance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given
from hypothesis import strategies as st

from riverice.boundaries.images import ImageBoundary
from riverice.geometry.channel import Boom, Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.integrators import implicit as implicit_module
from riverice.integrators.implicit import (
    divergence_operators,
    extension_operators,
    gradient_operators,
    internal_jacobian,
    rest_shear_jacobian,
    solve_stick_slip,
    stress_extension,
)
from riverice.laws import ViscousPlasticLaw
from riverice.laws.base import StrainRates
from riverice.simulation import Simulation, lattice_parcels

# --- stick-slip ----------------------------------------------------------------------


@pytest.fixture(params=["bordered", "schur"])
def both_solves(request, monkeypatch):
    """Run a test with the bordered solves and again through the Schur complement."""
    if request.param == "schur":
        bordered = implicit_module.solve_stick_slip

        def via_schur(system, *args, **kwargs):
            kwargs.setdefault("factor", spla.splu(sp.csc_matrix(system)))
            return bordered(system, *args, **kwargs)

        monkeypatch.setitem(globals(), "solve_stick_slip", via_schur)
    return request.param


def _one_parcel(v0, a, dt, mass, capacity, tangent=(1.0, 0.0)):
    """One free parcel, no coupling: (I/dt) v = v0/dt + a + friction/m."""
    system = sp.identity(2, format="csc") / dt
    rhs = np.asarray(v0, float) / dt + np.asarray(a, float)
    rhs = np.array([rhs[0], rhs[1]])
    v, f, _ = solve_stick_slip(system, rhs, np.arange(2), 1, np.array([mass]), np.array([0]),
                               np.array([tangent], float), np.array([capacity]))
    return v, f


@pytest.mark.usefixtures("both_solves")
def test_static_friction_holds_a_parcel_up_to_its_capacity():
    dt, m = 2.0, 10.0
    v, f = _one_parcel((0, 0), (0.3, 0.1), dt, m, capacity=5.0)  # needs 3 N < 5 N
    assert v[0] == pytest.approx(0.0, abs=1e-12)
    assert f[0, 0] == pytest.approx(-3.0)  # exactly the tangential force, no more
    assert v[1] == pytest.approx(0.1 * dt)  # the normal direction is not frictional
    assert f[0, 1] == 0.0


@pytest.mark.usefixtures("both_solves")
def test_friction_beyond_capacity_slides_with_the_coulomb_force():
    dt, m = 2.0, 10.0
    v, f = _one_parcel((0, 0), (-0.8, 0), dt, m, capacity=5.0)  # needs 8 N > 5 N
    assert f[0, 0] == pytest.approx(5.0)  # full capacity against the tendency
    assert v[0] == pytest.approx(dt * (-0.8 + 0.5))


@pytest.mark.usefixtures("both_solves")
def test_friction_stops_a_sliding_parcel_but_never_reverses_it():
    dt, m = 1.0, 10.0
    # capacity large enough to stop it within the step: it stops, and no more
    v, f = _one_parcel((0.2, 0), (0, 0), dt, m, capacity=50.0)
    assert v[0] == pytest.approx(0.0, abs=1e-12) and f[0, 0] == pytest.approx(-2.0)
    # small capacity: it slows by capacity/m dt and keeps its direction
    v, f = _one_parcel((0.2, 0), (0, 0), dt, m, capacity=0.5)
    assert f[0, 0] == pytest.approx(-0.5)
    assert v[0] == pytest.approx(0.2 - 0.05)


@pytest.mark.usefixtures("both_solves")
def test_friction_acts_along_an_oblique_wall_tangent():
    t = np.array([math.cos(0.4), math.sin(0.4)])
    v, f = _one_parcel((0, 0), 0.2 * t + 0.05 * np.array([-t[1], t[0]]), 1.0, 1.0, 1.0, t)
    assert np.dot(v, t) == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(f[0], -0.2 * t)


@pytest.mark.usefixtures("both_solves")
def test_stick_slip_with_coupled_parcels_carries_the_load_of_the_chain():
    # parcel 0 touches the wall; parcel 1 is tied to it by a stiff viscous coupling and
    # pushed along the wall: the wall must take the whole load up to its capacity
    dt, m, k = 1.0, np.array([1.0, 1.0]), 100.0
    n = 2
    a = np.zeros((4, 4))
    a[0, 0], a[0, 1], a[1, 0], a[1, 1] = -k, k, k, -k  # u-coupling
    system = sp.csc_matrix(np.eye(4) / dt - a)
    rhs = np.array([0.0, 0.4, 0.0, 0.0])  # drive parcel 1 along x
    v, f, stick = solve_stick_slip(system, rhs, np.arange(4), n, m, np.array([0]),
                                   np.array([[1.0, 0.0]]), np.array([1.0]))
    assert stick[0] and v[0] == pytest.approx(0.0, abs=1e-12)
    assert f[0, 0] == pytest.approx(-0.4 * k / (1 / dt + k))  # the coupled share
    for guess in (None, np.array([False]), np.array([True])):  # any first guess: same answer
        v, f, stick = solve_stick_slip(system, 10 * rhs, np.arange(4), n, m, np.array([0]),
                                       np.array([[1.0, 0.0]]), np.array([1.0]),
                                       initial_stick=guess)
        assert f[0, 0] == pytest.approx(-1.0) and v[0] > 0 and not stick[0]  # slides
    v, f, stick = solve_stick_slip(system, rhs, np.arange(4), n, m, np.array([0]),
                                   np.array([[1.0, 0.0]]), np.array([1.0]),
                                   initial_stick=np.array([False]))
    assert stick[0] and v[0] == pytest.approx(0.0, abs=1e-12)  # a wrong guess is corrected


def _held_normal(v0, a, dt, mass, capacity, tangent, hold):
    system = sp.identity(2, format="csc") / dt
    rhs = np.asarray(v0, float) / dt + np.asarray(a, float)
    return solve_stick_slip(system, rhs, np.arange(2), 1, np.array([mass]), np.array([0]),
                            np.array([tangent], float), np.array([capacity]),
                            hold_normal=np.array([hold]))


@pytest.mark.usefixtures("both_solves")
@pytest.mark.parametrize("angle", [0.0, 0.4, 2.5])
def test_a_stopped_parcel_whose_contact_sticks_is_held_normal_to_the_wall(angle):
    t = np.array([math.cos(angle), math.sin(angle)])
    nrm = np.array([-t[1], t[0]])
    a = 0.2 * t + 0.05 * nrm  # within the capacity along the wall, and a push across it
    v, f, stick = _held_normal((0, 0), a, 1.0, 1.0, 1.0, t, hold=True)
    assert stick[0] and np.allclose(v, 0.0, atol=1e-12)  # at rest: both components
    assert np.allclose(f[0], -0.2 * t)  # the friction is only the tangential reaction
    v, f, _ = _held_normal((0, 0), a, 1.0, 1.0, 1.0, t, hold=False)  # not stopped: free
    assert np.dot(v, nrm) == pytest.approx(0.05) and np.allclose(f[0], -0.2 * t)


@pytest.mark.usefixtures("both_solves")
def test_a_stopped_parcel_that_slides_moves_along_the_wall_only():
    t, nrm = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    v, f, stick = _held_normal((0, 0), 0.8 * t + 0.05 * nrm, 1.0, 1.0, 0.5, t, hold=True)
    assert not stick[0]  # the load along the wall beats the capacity: it slides
    assert v[0] == pytest.approx(0.8 - 0.5) and v[1] == pytest.approx(0.0, abs=1e-12)
    assert f[0, 0] == pytest.approx(-0.5) and f[0, 1] == 0.0  # the hold is not friction
    v, f, stick = _held_normal((0, 0), 0.8 * t + 0.05 * nrm, 1.0, 1.0, 0.5, t, hold=False)
    assert not stick[0] and v[1] == pytest.approx(0.05)  # a moving parcel: free across


@pytest.mark.usefixtures("both_solves")
@pytest.mark.parametrize(("load", "sticks"), [((0.1, -0.2), (True, True)),
                                               ((0.1, -2.0), (True, False))])
def test_a_stopped_parcel_in_a_corner_is_left_to_both_walls_friction(load, sticks):
    # a bank along x and a boom along y: their tangents span the plane, so no normal
    # row; the motion along the boom is the boom's friction's to stop or let slide
    system = sp.identity(2, format="csc")
    v, f, stick = solve_stick_slip(system, np.array(load), np.arange(2), 1, np.array([1.0]),
                                   np.array([0, 0]), np.array([[1.0, 0.0], [0.0, 1.0]]),
                                   np.array([1.0, 1.0]), hold_normal=np.array([True, True]))
    assert tuple(stick) == sticks
    assert v[0] == pytest.approx(0.0, abs=1e-12) and f[0, 0] == pytest.approx(-0.1)
    if sticks[1]:
        assert v[1] == pytest.approx(0.0, abs=1e-12) and f[0, 1] == pytest.approx(0.2)
    else:  # slides along the boom against the full capacity
        assert v[1] == pytest.approx(-2.0 + 1.0) and f[0, 1] == pytest.approx(1.0)


@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 12), contacts=st.integers(1, 10),
       coupling=st.floats(0.0, 50.0), load=st.floats(0.01, 20.0),
       guess=st.sampled_from(["none", "stick", "slip", "random"]))
def test_schur_and_bordered_stick_slip_give_the_same_answer(seed, n, contacts, coupling, load,
                                                            guess):
    """The Schur-complement iteration solves the bordered systems' equations.

    Random non-symmetric systems, strictly diagonally dominant by rows and
    columns (a viscous coupling of random strength between random parcels),
    random wall tangents, capacities from zero to large, some contacts held
    normal, random first guesses: the same velocities (to round-off), the same
    friction and the same contacts sticking. Up to two contacts per parcel (a
    corner), with distinct tangents.
    """
    rng = np.random.default_rng(seed)
    m = 2 * n
    a = np.zeros((m, m))
    for _ in range(2 * n):
        i, j = rng.integers(0, m, 2)
        if i != j:
            k = coupling * rng.uniform(0.1, 1.0)
            a[i, j] += k
            a[i, i] -= k
    a += rng.normal(0.0, 0.05, (m, m)) * coupling  # not symmetric
    system = -a
    np.fill_diagonal(system, 0.0)
    # strictly diagonally dominant by rows and by columns, with a positive diagonal: the
    # symmetric part is positive definite (as the step's dissipative system's is), so
    # the system and every Schur complement C S^-1 C^T of independent constraint rows are
    # regular (a diagonal only weakly dominant made singular systems: hypothesis found one)
    off = np.maximum(np.abs(system).sum(axis=1), np.abs(system).sum(axis=0))
    system += np.diag(off + rng.uniform(0.5, 2.0, m))
    rhs = rng.normal(0.0, load, m)
    mass = rng.uniform(0.5, 2.0, n)
    parcel = rng.integers(0, n, contacts)
    # at most two contacts per parcel, 40-140 degrees apart (a corner)
    keep = np.ones(contacts, dtype=bool)
    angle = rng.uniform(0.0, np.pi, contacts)
    for k in range(contacts):
        same = np.flatnonzero(keep[:k] & (parcel[:k] == parcel[k]))
        if same.size >= 2:
            keep[k] = False
        elif same.size == 1:
            angle[k] = angle[same[0]] + rng.uniform(0.7, 2.4)
    parcel, angle = parcel[keep], angle[keep]
    tangent = np.column_stack([np.cos(angle), np.sin(angle)])
    capacity = rng.choice([0.0, 0.3, 3.0, 1e3], parcel.size) * rng.uniform(0.5, 1.5, parcel.size)
    hold = rng.random(parcel.size) < 0.4
    initial = {"none": None, "stick": np.ones(parcel.size, dtype=bool),
               "slip": np.zeros(parcel.size, dtype=bool),
               "random": rng.random(parcel.size) < 0.5}[guess]
    csc = sp.csc_matrix(system)
    args = (csc, rhs, np.arange(m), n, mass, parcel, tangent, capacity)
    kw = dict(initial_stick=initial, hold_normal=hold, max_iterations=20)
    v_b, f_b, s_b = solve_stick_slip(*args, **kw)
    v_s, f_s, s_s = solve_stick_slip(*args, **kw, factor=spla.splu(csc))
    # round-off of the problem's own size: the free solution, the load on the parcels
    scale = np.abs(spla.spsolve(csc, rhs)).max()
    np.testing.assert_array_equal(s_s, s_b)
    np.testing.assert_allclose(v_s, v_b, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(f_s, f_b, rtol=0, atol=1e-9 * mass.max() * np.abs(rhs).max())


def test_the_integrator_steps_the_same_with_either_stick_slip_solve():
    """A drifting field against the banks: bordered and Schur (SuperLU and block) agree."""
    from riverice.integrators import LeapfrogImplicit

    out = {}
    for name, options in (("bordered", dict(stick_slip_solve="bordered")),
                          ("schur", dict(stick_slip_solve="schur")),  # dense LU
                          ("auto", dict(stick_slip_solve="auto")),  # small: bordered
                          ("schur-superlu", dict(solver="superlu")),  # SuperLU's factors
                          ("schur-block", dict(solver="block-tridiagonal"))):
        channel = Channel.straight(400.0, 100.0, booms_at=(300.0,))
        p = lattice_parcels(150.0, 300.0, 0.0, 100.0, 12.5, 0.2, 0.6)
        rng = np.random.default_rng(3)
        p.velocity[:] = [0.05, 0.0] + rng.normal(0.0, 0.01, (p.n, 2))
        law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
        sim = Simulation(p, channel, law=law,
                         boundary=ImageBoundary(friction_coefficient=1.04, stick_slip=True),
                         integrator=LeapfrogImplicit(**options),
                         hydrodynamics=UniformCurrent((0.6, 0.05)))
        contacts = 0
        for _ in range(8):
            sim.step()
            contacts = max(contacts, len(sim.boundary.wall_contacts(sim.parcels)[0]))
        out[name] = sim.parcels.velocity.copy()
        assert contacts > 0  # the banks' friction was in the solves
        if name == "schur-block":
            assert sim.integrator.last_solve["solver"] == "block-tridiagonal"
    scale = np.abs(out["bordered"]).max()
    for name in ("schur", "auto", "schur-superlu", "schur-block"):
        np.testing.assert_allclose(out[name], out["bordered"], rtol=0, atol=1e-10 * scale)


def test_a_step_whose_schur_columns_would_not_fit_takes_the_bordered_systems(monkeypatch):
    """Above SCHUR_MEMORY the Schur path is not taken: no factor is passed, same answer."""
    from riverice.integrators import LeapfrogImplicit, implicit

    factors = []
    solve = implicit.solve_stick_slip

    def spy(*args, factor=None, **kwargs):
        factors.append(factor)
        return solve(*args, factor=factor, **kwargs)

    monkeypatch.setattr(implicit, "solve_stick_slip", spy)
    out = {}
    default = implicit.SCHUR_MEMORY
    for memory in (default, 0.0):
        monkeypatch.setattr(implicit, "SCHUR_MEMORY", memory)
        factors.clear()
        channel = Channel.straight(400.0, 100.0, booms_at=(300.0,))
        p = lattice_parcels(150.0, 300.0, 0.0, 100.0, 12.5, 0.2, 0.6)
        p.velocity[:] = [0.05, 0.0]
        sim = Simulation(p, channel, law=ViscousPlasticLaw(release="never"),
                         boundary=ImageBoundary(friction_coefficient=1.04, stick_slip=True),
                         integrator=LeapfrogImplicit(stick_slip_solve="schur"),
                         hydrodynamics=UniformCurrent((0.6, 0.05)))
        for _ in range(4):
            sim.step()
        assert factors  # the wall contacts were solved
        assert all((f is None) == (memory == 0.0) for f in factors)
        out[memory] = sim.parcels.velocity.copy()
    scale = np.abs(out[0.0]).max()
    assert set(out) == {default, 0.0}
    np.testing.assert_allclose(out[default], out[0.0], rtol=0, atol=1e-10 * scale)


def test_stick_slip_solve_must_be_one_of_the_choices():
    from riverice.integrators import LeapfrogImplicit

    with pytest.raises(ValueError, match=r"stick_slip_solve"):
        LeapfrogImplicit(stick_slip_solve="iterative")


# --- the Pariset-Hausser rest state -----------------------------------------------------


def _critical_parcels(n=1, velocity=(1e-4, 0.0)):
    p = lattice_parcels(0, 50.0 * n, 0, 50, 50.0, 1.0, 0.6)
    p.velocity[:] = velocity
    p.prev_speed[:] = 1.0  # condition (2): slower than before
    return p


def test_rest_state_is_minus_p_along_the_load_and_minus_k_p_across():
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
    assert law.lateral_stress_ratio == pytest.approx(1 - math.sin(math.radians(46.0)))
    for angle in (0.0, 0.5, 2.0):
        d = np.array([[math.cos(angle), math.sin(angle)]])
        p = _critical_parcels()
        zero = np.zeros(1)
        rates = StrainRates(zero, zero, zero, zero)
        pressure = np.array([1000.0])
        sxx, syy, sxy = law.stress(rates, pressure, p, load_direction=3.0 * d)
        assert p.critical.all()
        s = np.array([[sxx[0], sxy[0]], [sxy[0], syy[0]]])
        n = np.array([-d[0, 1], d[0, 0]])
        assert d[0] @ s @ d[0] == pytest.approx(-1000.0)
        assert n @ s @ n == pytest.approx(-1000.0 * law.lateral_stress_ratio)
        assert d[0] @ s @ n == pytest.approx(0.0, abs=1e-9)
        eta, c, sn = law.rest_shear(pressure, p)
        assert eta[0] == pytest.approx(1000.0 / (2 * 4 * 1e-7))
        assert abs(c[0] * d[0, 0] + sn[0] * d[0, 1]) == pytest.approx(1.0)


def test_rest_state_keeps_a_shear_resistance_in_its_frame():
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
    p = _critical_parcels()
    zero = np.zeros(1)
    pressure = np.array([1000.0])
    law.stress(StrainRates(zero, zero, zero, zero), pressure, p, load_direction=[[1.0, 0.0]])
    g = np.array([2e-9])
    sxx, syy, sxy = law.stress(StrainRates(zero, g, zero, zero), pressure, p)
    eta = 1000.0 / (2 * 4 * 1e-7)
    assert sxy[0] == pytest.approx(eta * 2e-9)
    assert sxx[0] == pytest.approx(-1000.0)  # a shear rate does not change the normal state
    # the frozen state scales with P (eq. 50), its shear viscosity too
    sxx2, _, sxy2 = law.stress(StrainRates(zero, g, zero, zero), 2 * pressure, p)
    assert sxx2[0] == pytest.approx(-2000.0) and sxy2[0] == pytest.approx(2 * eta * 2e-9)


@pytest.mark.parametrize("bad", [1.0, -0.1, float("nan")])
def test_lateral_stress_ratio_outside_zero_one_is_rejected(bad):
    with pytest.raises(ValueError, match=r"lateral_stress_ratio"):
        ViscousPlasticLaw(stoppage="pariset-hausser", lateral_stress_ratio=bad)


def test_implicit_jacobian_of_the_rest_shear_matches_the_law():
    """A @ dv equals the change of the SPH internal acceleration of the law's stress."""
    rng = np.random.default_rng(4)
    channel = Channel.straight(400.0, 150.0)
    p = lattice_parcels(100, 300, 0, 150, 25.0, 1.0, 0.6)
    p.position += rng.uniform(-3, 3, p.position.shape)
    p.velocity[:] = rng.normal(0, 1e-4, p.velocity.shape)
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
    sim = Simulation(p, channel, law=law, boundary=ImageBoundary(friction_coefficient=0.0),
                     hydrodynamics=UniformCurrent((0.6, 0.2)))
    p.critical[:] = True  # freeze a rest state oriented along a varied load
    ang = rng.uniform(0, np.pi, p.n)
    p.pressure_c[:] = 500.0
    k = law.lateral_stress_ratio
    p.sxx_c[:] = -500.0 * (k + (1 - k) * np.cos(ang) ** 2)
    p.syy_c[:] = -500.0 * (k + (1 - k) * np.sin(ang) ** 2)
    p.sxy_c[:] = -500.0 * (1 - k) * np.cos(ang) * np.sin(ang)
    problem = sim.evaluate()
    n = p.n
    rest = law.rest_shear(problem.pressure, p)
    assert np.all(rest[0] > 0)
    a_mat = internal_jacobian(problem, np.zeros(n), np.zeros(n)) + rest_shear_jacobian(
        problem, *rest)
    gx, gy = gradient_operators(problem)
    dx, dy = divergence_operators(problem)
    eu, ev = extension_operators(problem)
    ext = stress_extension(problem)
    nt = problem.concentration_all[:n] * problem.thickness_all[:n]

    def accel(w):
        u_all, v_all = eu @ w, ev @ w
        rates = StrainRates(gx @ u_all, gy @ u_all, gx @ v_all, gy @ v_all)
        q = p.copy()
        s = law.stress(rates, problem.pressure, q)
        qs = [nt * c for c in s]
        q_all = [sum(ext[a][b] @ qs[b] for b in range(3)) for a in range(3)]
        return np.concatenate([dx @ q_all[0] + dy @ q_all[2], dx @ q_all[2] + dy @ q_all[1]])

    w0 = np.concatenate([p.velocity[:, 0], p.velocity[:, 1]])
    dw = rng.normal(0, 1e-6, 2 * n)
    change = accel(w0 + dw) - accel(w0)
    assert np.allclose(a_mat @ dw, change, rtol=1e-6, atol=1e-9 * np.abs(change).max())


# --- Simulation: time-step limit of the boundary, input checks -------------------------


class _CappedImages(ImageBoundary):
    def max_time_step(self, parcels, walls):
        return 0.37


def test_simulation_honours_the_boundary_time_step_limit():
    channel = Channel.straight(600.0, 100.0)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    sim = Simulation(p, channel, boundary=_CappedImages(friction_coefficient=0.0),
                     hydrodynamics=UniformCurrent((0.6, 0.0)))
    for _ in range(3):
        assert sim.step() <= 0.37
    free = Simulation(lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6), channel,
                      boundary=ImageBoundary(friction_coefficient=0.0),
                      hydrodynamics=UniformCurrent((0.6, 0.0)))
    assert free.step() > 0.37  # without the limit the step is longer: the cap acts


def test_channel_rejects_a_self_intersecting_bank_naming_segment_and_point():
    with pytest.raises(ValueError, match=r"left bank self-intersects: segment 0 .* segment 2 "
                                         r".* near \(75, 100\)"):
        Channel([[0, 100], [100, 100], [100, 150], [50, 50], [0, 120], [300, 120]],
                [[0, 0], [300, 0]])


def test_channel_rejects_a_boom_not_anchored_between_the_banks():
    ch = Channel.straight(1000.0, 100.0)
    with pytest.raises(ValueError, match=r"boom 'short' is not anchored between the banks: its "
                                         r"last end \(500, 60\) is 40 m from the nearest bank"):
        ch.add_boom(Boom([(500.0, 0.0), (500.0, 60.0)], name="short"))
    with pytest.raises(ValueError, match=r"boom 'b0' is not anchored.*both ends lie on the "
                                         r"right bank"):
        Channel([[0, 100], [1000, 100]], [[0, 0], [1000, 0]],
                booms=[Boom([(400, 0), (450, 50), (500, 0)], name="b0")])


def test_simulation_names_a_parcel_within_one_smoothing_length_outside_a_bank():
    ch = Channel.straight(600.0, 100.0)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    p.position[3] = [50.0, -5.0]
    with pytest.raises(ValueError, match=r"position\[3\] = \[50.0, -5.0\] is outside the banks.*"
                                         r"5 m outside the right bank, within one smoothing "
                                         r"length \(l = 20 m\)"):
        Simulation(p, ch)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    p.position[0] = [50.0, 160.0]
    with pytest.raises(ValueError, match=r"banks do not enclose the parcels: parcel 0 at "
                                         r"\(50, 160\) lies 60 m outside the left bank"):
        Simulation(p, ch)


@pytest.mark.parametrize("bad", [-0.5, float("inf")])
def test_bank_friction_coefficient_outside_zero_inf_is_rejected(bad):
    with pytest.raises(ValueError, match=r"friction_coefficient = .* \[0, inf\)"):
        ImageBoundary(friction_coefficient=bad, stick_slip=True)


def test_eq48_from_a_head_thickness_satisfies_the_same_ode():
    from riverice import analytic as A

    mu1, _ = A.pariset_hausser_coefficients()
    kw = dict(width=200.0, v_water=0.6, c_w=0.02)
    t_eq = A.equilibrium_thickness_eq49(**kw)
    x = np.linspace(0.0, 2000.0, 20001)
    t = A.jam_thickness_eq48(x, head_thickness=0.2, **kw)
    assert t[0] == pytest.approx(0.2)
    np.testing.assert_allclose(np.gradient(t**2, x)[1:-1],
                               (2 * mu1 / 200.0 * (t_eq**2 - t**2))[1:-1], rtol=1e-6)
    assert np.all(t > A.jam_thickness_eq48(x, **kw))


# --- a small jam with bank friction -----------------------------------------------------


def test_small_jam_with_bank_friction_follows_eq48_not_eq47():
    """Stick-slip + Pariset-Hausser rest state: the bank carries the drag (eq. 48 balance).

    A 100 m wide channel, 4 parcels of 25 m across, the paper's other parameters.
    With the old rest state (isotropic, held bank rows) this jam follows eq. 47.
    """
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from verification.fig4_bank_friction import PAPER, simulate_bank_jam

    cfg = dict(PAPER, length=1000.0, width=100.0, boom_from_end=100.0, fill_from=100.0,
               parcel_size=25.0, t_max=2500.0)
    r = simulate_bank_jam(**cfg)
    assert r["outside_at_end"] == 0 and abs(r["mass_change"]) < 1e-12
    assert r["l2"] < 0.10, r["l2"]  # eq. 48 (paper set-up size: see the verification case)
    assert r["l2"] < 0.5 * r["l2_vs_eq47"], (r["l2"], r["l2_vs_eq47"])
    assert r["friction_mobilised"] > 0.3  # the banks carry load


@pytest.mark.parametrize("hold", [True, False])
def test_stopped_wall_parcels_at_rest_along_the_bank_are_at_rest_across_it(hold):
    """``hold_stopped_at_walls``: a stopped parcel whose bank contact sticks does not move.

    Without the hold (False) a stopped wall parcel keeps a free normal velocity (its
    stress frozen at the critical state): measured here as parcels with no velocity
    along the bank and some across it, the creep of the paper-size Fig. 4 jam. (Whether
    the whole jam is at rest by 4500 s is not asserted: the head's last critical,
    unstopped parcels settle on a path that any change of the step alters.)
    """
    cfg = dict(_fig4().PAPER, length=1000.0, width=100.0, boom_from_end=100.0,
               fill_from=100.0, parcel_size=25.0, t_max=4500.0)
    r = _fig4().simulate_bank_jam(**cfg, integrator_options=dict(hold_stopped_at_walls=hold))
    at_wall = r["stopped"] & (np.minimum(r["y"], 100.0 - r["y"]) < 25.0)
    stuck = at_wall & (np.abs(r["vx"]) < 1e-9)  # at rest along the bank
    assert stuck.sum() >= 20  # the jam has formed along both banks
    creeping = stuck & (np.abs(r["vy"]) > 1e-6)  # but moving across it
    if hold:
        assert not creeping.any(), r["vy"][creeping]
    else:  # measured at t = 6000 s: wall parcels creeping across at up to 0.6 mm/s
        assert creeping.sum() >= 5, r["vy"][creeping]
    assert r["outside_at_end"] == 0


def test_hold_stopped_at_walls_must_be_a_bool():
    from riverice.integrators.implicit import LeapfrogImplicit

    with pytest.raises(ValueError, match="hold_stopped_at_walls"):
        LeapfrogImplicit(hold_stopped_at_walls="yes")


def test_implicit_step_with_the_rest_shear_matches_both_assemblies():
    """Compiled and reference assembly give the same step with the rest-state shear."""
    from riverice.integrators import INTEGRATORS

    out = {}
    for assembly in ("reference", "compiled"):
        channel = Channel.straight(400.0, 150.0)
        p = lattice_parcels(100, 300, 0, 150, 25.0, 1.0, 0.6)
        p.velocity[:] = [1e-4, 0.0]
        law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
        sim = Simulation(p, channel, law=law, boundary=ImageBoundary(stick_slip=True),
                         integrator=INTEGRATORS.create("leapfrog-implicit", assembly=assembly),
                         hydrodynamics=UniformCurrent((0.6, 0.0)))
        p.critical[: p.n // 2] = True  # half of them in the rest state
        p.pressure_c[:] = 500.0
        p.sxx_c[:], p.syy_c[:], p.sxy_c[:] = -500.0, -500.0 * law.lateral_stress_ratio, 0.0
        sim.step()
        out[assembly] = sim.parcels.velocity.copy()
    assert np.allclose(out["compiled"], out["reference"], rtol=1e-8, atol=1e-12)


# --- fixed boundary particles with the rest-state shear ---------------------------------


def _critical_rest_state(p, law, rng, pressure=500.0):
    """Every parcel frozen in a Pariset-Hausser rest state along a varied load direction."""
    p.critical[:] = True
    ang = rng.uniform(0, np.pi, p.n)
    k = law.lateral_stress_ratio
    p.pressure_c[:] = pressure
    p.sxx_c[:] = -pressure * (k + (1 - k) * np.cos(ang) ** 2)
    p.syy_c[:] = -pressure * (k + (1 - k) * np.sin(ang) ** 2)
    p.sxy_c[:] = -pressure * (1 - k) * np.cos(ang) * np.sin(ang)


def test_fixed_particles_carry_the_current_stress_and_the_implicit_step_knows_it():
    """Fixed particles take their parcel's stress of this step, and A is its derivative.

    The defect this pins (issue 4, Fig. 4 with fixed particles): the particles
    carried the stress their parcel had when they were made, i.e. the previous
    step's, outside the implicit step's Jacobian; with the rest-state shear
    (eta_c = P / (2 e^2 Delta_min)) that lagged explicit term blew the jam up.
    Here the internal acceleration of the step must be that of the particles
    carrying the parcels' current stress and N t, and the implicit step's
    linearisation (compiled assembly plus the rest-shear operator) must be the
    derivative of that acceleration with respect to the parcels' velocities.
    """
    from riverice.boundaries.fixed import FixedParticleBoundary
    from riverice.integrators import LeapfrogImplicit
    from riverice.sph import internal_acceleration, velocity_gradient

    rng = np.random.default_rng(12)
    channel = Channel.straight(400.0, 100.0, booms_at=(300.0,))
    p = lattice_parcels(150, 300, 0, 100, 25.0, 1.0, 0.6)
    p.position += rng.uniform(-3, 3, p.position.shape)
    p.position[:, 0] = np.clip(p.position[:, 0], 150.0, 299.0)
    p.position[:, 1] = np.clip(p.position[:, 1], 1.0, 99.0)
    p.velocity[:] = rng.normal(0, 1e-4, p.velocity.shape)
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
    integ = LeapfrogImplicit(assembly="compiled")
    sim = Simulation(p, channel, law=law, boundary=FixedParticleBoundary(),
                     integrator=integ, hydrodynamics=UniformCurrent((0.6, 0.1)),
                     damping_time=np.inf)
    _critical_rest_state(p, law, rng)
    p.sxx[:], p.syy[:], p.sxy[:] = 0.0, 0.0, 0.0  # the stress before this step's pass
    problem = sim.evaluate()
    g = problem.ghosts
    n = p.n
    assert g.n > 0 and np.all(g.source == -1) and np.all(g.stress_source >= 0)
    near = g.stress_source
    geom = problem.geometry

    def accel(vel):
        """Eqs. 20-21 of the law's stress at ``vel``, fixed particles copying it (m/s^2)."""
        vel_all = np.vstack([vel, np.zeros((g.n, 2))])
        rates = velocity_gradient(vel_all, problem.mass_all, problem.density_all, geom)
        s = law.stress(rates, problem.pressure, p.copy())
        conc = np.concatenate([p.concentration, p.concentration[near]])
        thick = np.concatenate([p.thickness, p.thickness[near]])
        return internal_acceleration(*(np.concatenate([c, c[near]]) for c in s), conc, thick,
                                     problem.mass_all, problem.density_all, geom)

    # the step's internal acceleration is that of the particles carrying the current stress
    a0 = accel(p.velocity)
    np.testing.assert_allclose(problem.internal_acceleration, a0, rtol=1e-10,
                               atol=1e-12 * np.abs(a0).max())
    assert np.abs(p.sxy).max() > 0  # this step's stress differs from the zeros before it
    # and the implicit linearisation is its derivative (of every parcel: the held ones,
    # which the step leaves out of its system, are let free here)
    assert problem.held.any()
    problem.held = np.zeros(n, dtype=bool)
    parts = integ.linear_parts(problem)
    dv = rng.normal(0, 1e-6, (n, 2))
    change = accel(p.velocity + dv) - a0
    lin = parts.jacobian.matrix @ np.concatenate([dv[:, 0], dv[:, 1]])
    np.testing.assert_allclose(np.column_stack([lin[:n], lin[n:]]), change, rtol=1e-6,
                               atol=1e-9 * np.abs(change).max())
    # the fixed particles' share of it is not negligible
    problem.ghost_stress_source = problem.ghost_stress_reflection = None
    problem._implicit_parts = None
    without = LeapfrogImplicit(assembly="reference").linear_parts(problem).jacobian.matrix
    lin0 = without @ np.concatenate([dv[:, 0], dv[:, 1]])
    assert np.abs(lin0 - lin).max() > 0.01 * np.abs(lin).max()


def test_small_fig4_jam_with_fixed_particles_and_the_rest_shear_stays_stable():
    """Regression: fixed particles + the Pariset-Hausser rest state + stick-slip (Fig. 4 set).

    The smallest failing set-up found: a 50 m wide channel, 2 x 8 parcels of 25 m
    against a boom. With the fixed particles carrying their parcel's stress of
    the previous step (before the fix) it blew up at step 13 (parcel 15 at
    20.4 m/s; the step-12 state had a rest shear |sigma_xy| = 2.8e3 P); with the
    current stress in the implicit step the largest speed over these 60 steps is
    0.74 m/s (a one-step transient at step 48; bound here 2 m/s, a tenth of the
    simulator's max_speed), and the jam is at rest by step 300 (0.2 mm/s).

    On 2026-12-24, on a new machine, the same run (whose trajectory differs between the
    Schur and bordered stick-slip solves by round-off that grows from step 18) solved to
    146 m/s at step 31 (dt = 19.8 s; 0.05 m/s at dt/2), and the parcels left through
    the banks unseen before the speed check. The check now comes before any parcel
    leaves, and the step is taken again with half the time step (Simulation
    max_step_halvings): one retry in these 60 steps, top speed 0.38 m/s, and 0.1 mm/s
    at step 300.
    """
    from riverice.boundaries.fixed import FixedParticleBoundary
    from riverice.forces import ExternalForces
    from riverice.kernels.gaussian import Gaussian

    channel = Channel.straight(400.0, 50.0, booms_at=(300.0,))
    p = lattice_parcels(100.0, 300.0, 0.0, 50.0, 25.0, 0.2, 0.6)
    law = ViscousPlasticLaw(delta_min=1e-7, stoppage="pariset-hausser", stop_speed=5e-4,
                            release="never", friction_angle_deg=46.0, max_concentration=0.6)
    sim = Simulation(p, channel, law=law, kernel=Gaussian(truncation=2.0),
                     boundary=FixedParticleBoundary(friction_coefficient=1.04, stick_slip=True),
                     hydrodynamics=UniformCurrent((0.6, 0.0)),
                     forces=ExternalForces(water_drag_coefficient=0.02), damping_time=60.0)
    top = 0.0
    critical_seen = False
    for _ in range(60):
        sim.step()
        v = sim.parcels.velocity
        top = max(top, float(np.hypot(v[:, 0], v[:, 1]).max()))
        critical_seen |= bool(sim.parcels.critical.any())
    assert critical_seen  # the rest shear was active next to the fixed particles
    assert top < 2.0, top
    assert sim.state.bank_escapes == 0 and sim.parcels.n == 16
    assert sim.state.rejected_steps <= 3, sim.state.rejected_steps


def test_explicit_time_step_resolves_the_rest_state_shear_viscosity():
    """leapfrog-rk4's viscous limit includes eta_c of the rest state (zero in the law's
    viscosities for critical parcels, which left the explicit step unlimited)."""
    from riverice.integrators import LeapfrogRK4
    from riverice.integrators.viscosity import viscous_time_step

    rng = np.random.default_rng(5)
    channel = Channel.straight(400.0, 150.0)
    p = lattice_parcels(100, 300, 0, 150, 25.0, 1.0, 0.6)
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
    sim = Simulation(p, channel, law=law, boundary=ImageBoundary(friction_coefficient=0.0),
                     integrator=LeapfrogRK4(), hydrodynamics=UniformCurrent((0.6, 0.0)))
    _critical_rest_state(p, law, rng)
    problem = sim.evaluate()
    n = p.n
    eta_c = law.rest_shear(problem.pressure, p)[0]
    limit = viscous_time_step(np.zeros(n), eta_c, problem.concentration_all[:n],
                              problem.thickness_all[:n], problem.density_all[:n],
                              p.smoothing_length, 0.1)
    assert np.isfinite(limit) and limit < 1e-3
    assert sim.integrator.time_step(problem) <= limit * (1 + 1e-12)


def test_force_balance_of_the_fig4_case_measures_the_unbalanced_drag():
    """An isolated parcel at rest in a current carries its whole drag unbalanced (1); one
    drifting with the water carries none (0)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from verification.fig4_bank_friction import force_balance

    def lone(velocity):
        channel = Channel.straight(2000.0, 500.0)
        p = lattice_parcels(975.0, 1025.0, 225.0, 275.0, 50.0, 0.2, 0.6)
        p.velocity[:] = velocity
        law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
        return Simulation(p, channel, law=law, boundary=ImageBoundary(stick_slip=True),
                          hydrodynamics=UniformCurrent((0.6, 0.0)))

    at_rest = force_balance(lone((0.0, 0.0)), 900.0, 200.0, 50.0)
    assert at_rest["residual_rms"] == pytest.approx(1.0)
    assert at_rest["unbalanced_drag_share"] == pytest.approx(1.0)
    drifting = force_balance(lone((0.6, 0.0)), 900.0, 200.0, 50.0)
    assert drifting["residual_rms"] == pytest.approx(0.0, abs=1e-12)


def _fig4():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from verification import fig4_bank_friction

    return fig4_bank_friction


@pytest.mark.parametrize("phi", [40.0, 46.0])
@pytest.mark.parametrize("aspect_ratio", [0.5, 1.76, 2.53, 6.0])
def test_eq48_bank_share_is_the_drag_eq48s_profile_does_not_take_to_the_boom(phi, aspect_ratio):
    """1 - boom load / drag, with the boom load C t(L)^2 from the analytic eq. 48 profile
    (C t_eq^2 = tau B / (2 mu_1), eq. 49): the formula and the profile agree."""
    from riverice import analytic

    f4 = _fig4()
    width = 150.0
    eq = dict(width=width, v_water=0.8, c_w=0.02, concentration=0.6, friction_angle_deg=phi)
    mu1, _ = analytic.pariset_hausser_coefficients(phi, 0.6)
    length = aspect_ratio * width
    t_l = analytic.jam_thickness_eq48(np.array([length]), **eq)[0]
    t_eq = analytic.equilibrium_thickness_eq49(**eq)
    expected = 1.0 - width / (2 * mu1 * length) * (t_l / t_eq) ** 2
    assert f4.eq48_bank_share(mu1, aspect_ratio) == pytest.approx(expected, rel=1e-9)
    assert f4.mu_from_bank_share(expected, aspect_ratio) == pytest.approx(mu1, rel=1e-7)


def test_bank_share_limits_and_its_inverse_refuses_what_no_mu_gives():
    f4 = _fig4()
    assert f4.eq48_bank_share(0.0, 2.0) == 0.0
    assert f4.eq48_bank_share(1e-6, 2.0) == pytest.approx(2e-6, rel=1e-5)  # a/2 for small a
    assert f4.eq48_bank_share(50.0, 2.0) == pytest.approx(1.0 - 1.0 / 200.0, rel=1e-12)
    shares = [f4.eq48_bank_share(mu, 2.0) for mu in (0.1, 0.2, 0.3, 0.5)]
    assert shares == sorted(shares)
    for bad in (0.0, -0.1, 1.0, float("nan")):
        assert math.isnan(f4.mu_from_bank_share(bad, 2.0))


def test_bank_share_summary_takes_the_forming_phase_and_the_last_step():
    """Rows (t, vmax, extent, share, critical fraction): the median share while 25-90 %
    of the parcels are critical, the last share, and the mu each implies at this L/B."""
    f4 = _fig4()
    crit = np.array([0.0, 0.1, 0.25, 0.5, 0.6, 0.9, 0.95, 1.0])
    share = np.array([0.9, 0.8, 0.38, 0.40, 0.45, 0.41, 0.35, 0.30])
    history = np.column_stack([np.arange(8.0), np.ones(8), np.zeros(8), share, crit])
    out = f4._bank_share_summary(history, 1.88, 46.0, 0.6)
    assert out["bank_share_forming"] == pytest.approx(np.median([0.38, 0.40, 0.45, 0.41]))
    assert out["bank_share_end"] == 0.30
    from riverice.analytic import pariset_hausser_coefficients

    mu1, _ = pariset_hausser_coefficients(46.0)
    assert out["bank_share_eq48"] == pytest.approx(f4.eq48_bank_share(mu1, 1.88))
    assert f4.eq48_bank_share(out["mu_from_share_end"], 1.88) == pytest.approx(0.30)
    assert out["mu_from_share_end"] < out["mu_from_share_forming"]
    empty = f4._bank_share_summary(np.empty((0, 5)), 1.88, 46.0, 0.6)
    assert math.isnan(empty["bank_share_forming"]) and math.isnan(empty["bank_share_end"])


def test_bank_share_of_a_step_is_zero_off_the_banks_and_nan_without_contacts():
    from riverice.integrators import INTEGRATORS

    f4 = _fig4()

    def lone(stick_slip, integrator):
        channel = Channel.straight(2000.0, 500.0)
        p = lattice_parcels(975.0, 1025.0, 225.0, 275.0, 50.0, 0.2, 0.6)
        law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
        sim = Simulation(p, channel, law=law, boundary=ImageBoundary(stick_slip=stick_slip),
                         hydrodynamics=UniformCurrent((0.6, 0.0)),
                         integrator=INTEGRATORS.create(integrator))
        sim.step()
        return sim

    assert f4._bank_share(lone(True, "leapfrog-implicit")) == 0.0
    assert math.isnan(f4._bank_share(lone(False, "leapfrog-rk4")))
    # a parcel left the channel in the step (as fixed particles can let one through the
    # boom): the step's arrays no longer match the parcels, so no share for it (this
    # raised a broadcast error in the method comparison)
    channel = Channel.straight(2000.0, 500.0)
    p = lattice_parcels(950.0, 1050.0, 200.0, 300.0, 50.0, 0.2, 0.6)  # 4 parcels
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="never", delta_min=1e-7)
    sim = Simulation(p, channel, law=law, boundary=ImageBoundary(stick_slip=True),
                     hydrodynamics=UniformCurrent((0.6, 0.0)),
                     integrator=INTEGRATORS.create("leapfrog-implicit"))
    sim.step()
    assert f4._bank_share(sim) == 0.0
    sim.state.parcels = sim.parcels.select(np.arange(sim.parcels.n) > 0)
    assert math.isnan(f4._bank_share(sim))


# --- release of a stopped parcel the jam pushes (release="load") ---------------------------


def test_release_loaded_frees_only_the_parcels_held_beyond_their_own_drag():
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="load", release_load_ratio=1.0)
    p = lattice_parcels(0.0, 100.0, 0.0, 25.0, 25.0, 0.2, 0.6)  # 4 parcels
    p.critical[:] = p.stopped[:] = True
    p.pressure_c[:] = 100.0
    held = np.array([True, True, True, False])
    net = np.array([[2.0, 0.0], [0.0, 0.9], [0.0, 0.0], [5.0, 0.0]])
    left = law.release_loaded(p, held, net, np.ones(4))
    assert left.tolist() == [True, False, False, False]  # |net| > load, held
    assert p.stopped.tolist() == [False, True, True, True]
    assert not p.critical[0] and np.isnan(p.pressure_c[0]) and p.pressure_c[1] == 100.0
    never = ViscousPlasticLaw(stoppage="pariset-hausser", release="never")
    assert not never.releases_on_load
    assert not never.release_loaded(p, p.stopped.copy(), net * 10, np.ones(4)).any()
    with pytest.raises(ValueError, match="release_load_ratio"):
        ViscousPlasticLaw(release="load", release_load_ratio=0.0)


@pytest.mark.parametrize(("ratio", "released"), [(0.5, True), (2.0, False)])
def test_simulation_releases_a_stopped_parcel_when_the_hold_exceeds_the_ratio(ratio, released):
    """A lone parcel stopped in a current is held against exactly its own drag at rest: a
    ratio below 1 releases it (it then drifts), one above keeps it held at V = 0."""
    channel = Channel.straight(2000.0, 500.0)
    p = lattice_parcels(975.0, 1025.0, 225.0, 275.0, 50.0, 0.2, 0.6)
    p.velocity[:] = 0.0
    law = ViscousPlasticLaw(stoppage="pariset-hausser", release="load", delta_min=1e-7,
                            release_load_ratio=ratio)
    sim = Simulation(p, channel, law=law, boundary=ImageBoundary(stick_slip=True),
                     hydrodynamics=UniformCurrent((0.6, 0.0)))
    sim.parcels.critical[:] = sim.parcels.stopped[:] = True
    sim.parcels.pressure_c[:] = 1.0
    sim.parcels.sxx_c[:] = sim.parcels.syy_c[:] = -1.0
    sim.parcels.sxy_c[:] = 0.0
    sim.step()
    assert bool(sim.parcels.stopped[0]) is not released
    speed = float(np.hypot(*sim.parcels.velocity[0]))
    assert (speed > 1e-3) if released else (speed == 0.0)
