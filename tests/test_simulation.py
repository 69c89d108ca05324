"""The simulator: composition, bad input, instability, conservation, booms, integrators."""

import numpy as np
import pytest

from riverice import analytic
from riverice.boundaries.images import ImageBoundary
from riverice.forces import ExternalForces
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.inflow import IceInflow
from riverice.integrators import INTEGRATORS, sound_speed, update_smoothing_length
from riverice.laws import LinearViscousLaw, ViscousPlasticLaw
from riverice.parcels import Parcels
from riverice.simulation import Simulation, SimulationError, lattice_parcels


def small(**kw):
    ch = Channel.straight(600, 100, booms_at=(500,))
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    args = dict(boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                hydrodynamics=UniformCurrent((0.6, 0.0)))
    args.update(kw)
    return Simulation(p, ch, **args)


def test_bad_input_errors_name_the_problem():
    ch = Channel.straight(600, 100)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    p.position[3] = [700.0, 50.0]
    with pytest.raises(ValueError, match=r"position\[3\] = \[700.0, 50.0\] is outside the banks"):
        Simulation(p, ch)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    p.concentration[5] = 0.7
    with pytest.raises(ValueError, match=r"concentration\[5\] = 0.7 is above N_max = 0.6"):
        Simulation(p, ch)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    p.mass[2] = -1.0
    with pytest.raises(ValueError, match=r"mass\[2\] = -1.0"):
        Simulation(p, ch)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    p.thickness[1] = 0.0
    with pytest.raises(ValueError, match=r"thickness\[1\] = 0.0"):
        Simulation(p, ch)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    with pytest.raises(ValueError, match=r"unknown constitutive law 'hibler'; known: .*viscous"):
        Simulation(p, ch, law="hibler")
    with pytest.raises(ValueError, match=r"unknown kernel 'gauss'.*gaussian"):
        Simulation(p, ch, kernel="gauss")
    with pytest.raises(ValueError, match=r"unknown integrator"):
        Simulation(p, ch, integrator="euler")


def test_instability_stops_with_step_parcel_quantity_and_last_good_state():
    sim = small(max_speed=0.05)
    with pytest.raises(SimulationError) as info:
        sim.run(2000.0)
    err = info.value
    assert err.quantity == "speed" and err.step >= 1 and err.parcel >= 0
    assert f"step {err.step}" in str(err) and f"parcel {err.parcel}" in str(err)
    good = err.last_good_state
    assert good.step_count == err.step - 1
    assert sim.state.step_count == good.step_count
    speed = np.hypot(*good.parcels.velocity.T)
    assert speed.max() <= 0.05


@pytest.fixture(scope="module")
def jammed():
    sim = small(law=ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic", release="never"))
    m0 = sim.total_mass()
    loads = []
    sim.run(2000.0, observers=[lambda s: loads.append(s.channel.booms[0].load_history[-1].sum())])
    return sim, m0, loads


def test_drifting_ice_reaches_boom_is_held_and_mass_is_conserved(jammed):
    sim, m0, loads = jammed
    p = sim.parcels
    assert np.all(p.position[:, 0] < 500.0)
    assert sim.mass_balance_error(m0) == 0.0
    assert loads[-1] > 0
    times, per_length = sim.channel.booms[0].load_series()
    assert per_length.shape == (len(times), sim.channel.booms[0].n_bins)


def test_inflow_and_outflow_keep_the_mass_balance():
    ch = Channel.straight(400, 50)
    p = lattice_parcels(200, 380, 0, 50, 10, 0.2, 0.5)
    sim = Simulation(p, ch, inflow=IceInflow(0.2, 0.5, 0.2, 10.0),
                     boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                     hydrodynamics=UniformCurrent((1.0, 0.0)))
    m0 = sim.total_mass()
    sim.run(300.0)
    assert sim.state.mass_out > 0 and sim.state.mass_in > 0
    assert abs(sim.mass_balance_error(m0)) < 1e-12


def test_single_parcel_free_drift_matches_closed_form():
    """Eqs. 19, 31-32 with eq. 35 + RK4 against the exact free drift."""
    ch = Channel.straight(4000, 400)
    p = Parcels.from_arrays(np.array([[100.0, 200.0]]), 917 * 0.6 * 0.2 * 2500, 50.0, 0.2, 0.6)
    p.density[:] = 917 * 0.6 * 0.2
    p.initial_density[:] = p.density
    for name in ("leapfrog-rk4", "leapfrog-implicit"):
        sim = Simulation(p.copy(), ch, integrator=INTEGRATORS.create(name, max_time_step=5.0),
                         boundary=ImageBoundary(friction_coefficient=0.0),
                         hydrodynamics=UniformCurrent((0.6, 0.0)), max_concentration=0.6,
                         forces=ExternalForces(water_drag_coefficient=0.02))
        sim.run(300.0)
        # an isolated parcel sees only its own kernel: M = m W(0, l), so k = N rho C_w / M
        q = sim.parcels
        k = q.concentration[0] * 1000 * 0.02 / q.density[0]
        v_exact = analytic.free_drift_velocity(np.array([sim.time]), np.zeros(2),
                                               np.array([0.6, 0.0]), k)
        tol = 2e-3 if name == "leapfrog-rk4" else 2e-2
        assert q.velocity[0, 0] == pytest.approx(v_exact[0, 0], rel=tol)


def test_implicit_and_explicit_agree_on_a_viscous_compaction():
    """Same physics, different stress integration: short run, same velocities."""
    law = LinearViscousLaw(zeta=2e5)
    out = {}
    for name in ("leapfrog-rk4", "leapfrog-implicit"):
        sim = small(law=law, integrator=INTEGRATORS.create(name, max_time_step=0.5))
        sim.run(30.0)
        out[name] = sim.parcels.velocity.copy()
    diff = np.abs(out["leapfrog-rk4"] - out["leapfrog-implicit"]).max()
    assert diff < 0.02 * np.abs(out["leapfrog-rk4"]).max()


def test_sound_speed_and_smoothing_floor():
    c = sound_speed(np.array([1000.0, 1000.0]), np.array([0.3, 0.6]), np.array([0.2, 1.0]),
                    np.array([50.0, 550.0]), 0.6, 15.0)
    np.testing.assert_allclose(c, np.sqrt([16 * 1000 * 0.06 / 50, 2 * 1000 * 0.6 / 550]))
    l0 = np.array([50.0, 50.0])
    l_new = update_smoothing_length(l0, np.array([100.0, 100.0]), np.array([800.0, 25.0]),
                                    np.zeros(2), 1.0, floor_fraction=1.0)
    np.testing.assert_allclose(l_new, [50.0, 100.0])
    l_paper = update_smoothing_length(l0, np.array([100.0]), np.array([800.0]), np.zeros(1), 1.0,
                                      floor_fraction=0.0)
    assert l_paper[0] == pytest.approx(50.0 / np.sqrt(8.0))


def test_stoppage_freezes_the_plastic_state_in_the_simulator(jammed):
    p = jammed[0].parcels
    assert p.critical.any()
    np.testing.assert_allclose(p.sxx_c[p.critical] / p.pressure_c[p.critical], -1.0)
    held = p.stopped
    if held.any():
        np.testing.assert_array_equal(p.velocity[held], 0.0)


def test_wall_standoff_keeps_a_parcel_off_its_own_image():
    """Pitfall 4: with exact images a parcel driven onto the boom would sit on its image."""
    ch = Channel.straight(200, 100, booms_at=(150,))
    p = lattice_parcels(100, 150, 0, 100, 25, 0.2, 0.6, velocity=(3.0, 0.0))
    sim = Simulation(p, ch, wall_standoff=0.5, integrator=INTEGRATORS.create(
                         "leapfrog-rk4", max_time_step=5.0),
                     boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                     hydrodynamics=UniformCurrent((3.0, 0.0)))
    for _ in range(5):
        sim.step()
        q = sim.parcels
        gap = 150.0 - q.position[:, 0]
        d = np.hypot(*(q.position[:, None, :] - q.position[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(d, np.inf)
        rnn_before = sim.last_problem.geometry  # pairs of the step just taken
        assert gap.min() > 0.0
        # the image (at 2 * gap) is never nearer than half the nearest-neighbour spacing
        # that the step saw (the stand-off uses the pre-move pair distances)
        assert rnn_before is not None
        assert np.all(2 * gap >= 0.5 * np.minimum(d.min(axis=1), q.smoothing_length) * 0.5)


@pytest.mark.parametrize("boundary", ["images", "fixed"])
def test_ghost_fields_match_refreshed(boundary):
    # the per-field ghost refresh of Simulation.evaluate equals Ghosts.refreshed
    from riverice.boundaries import get as get_boundary
    from riverice.simulation import _GhostState

    rng = np.random.default_rng(5)
    p = lattice_parcels(0.0, 200.0, 0.0, 100.0, 20.0, 0.2, 0.6)
    p.velocity[:] = rng.normal(size=p.velocity.shape)
    p.sxx[:], p.syy[:], p.sxy[:] = rng.normal(size=(3, p.n)) * 100.0
    p.density[:] = rng.uniform(100.0, 200.0, p.n)
    walls = Channel.straight(220.0, 100.0, booms_at=(200.0,)).walls
    ghosts = get_boundary(boundary)().ghosts(p, walls)
    assert ghosts.n > 0
    ref = ghosts.refreshed(p)
    gs = _GhostState(ghosts, p)
    for name in ("mass", "smoothing_length", "density", "concentration", "thickness"):
        np.testing.assert_array_equal(gs.scalar(name), getattr(ref, name))
    np.testing.assert_array_equal(gs.velocity(), ref.velocity)
    for a, b in zip(gs.stress(), (ref.sxx, ref.syy, ref.sxy), strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(gs.reflection_all, ghosts.reflections(p.position))


def test_infinite_damping_time_switches_the_zigzag_damping_off():
    """``damping_time=inf`` is documented as "off": accepted, and the damping rate is zero."""
    sim = small(damping_time=float("inf"))
    assert sim.evaluate().damping_rate == 0.0
    sim.step(max_dt=1.0)
    assert np.isfinite(sim.parcels.velocity).all()
    with pytest.raises(ValueError, match=r"damping_time = 0.0 .*\(0, inf\]"):
        small(damping_time=0.0)


@pytest.mark.parametrize("integrator", ["leapfrog-rk4", "leapfrog-implicit"])
def test_a_prognostic_law_starts_from_the_parcels_stress(integrator):
    """The EVP law needs dt; on the first step there is none, so the initial stress is used."""
    from riverice.integrators import INTEGRATORS
    from riverice.laws import ElasticViscousPlasticLaw

    channel = Channel.straight(400, 100, booms_at=(300,))
    p = lattice_parcels(100, 300, 0, 100, 20, 0.2, 0.6)
    p.sxx[:] = -5.0
    sim = Simulation(p, channel, law=ElasticViscousPlasticLaw(),
                     integrator=INTEGRATORS.create(integrator),
                     hydrodynamics=UniformCurrent((0.6, 0.0)))
    problem = sim.evaluate()
    np.testing.assert_array_equal(problem.parcels.sxx, -5.0)
    sim.run(60.0)
    assert sim.step_count >= 2
    assert np.all(np.isfinite(sim.parcels.sxx))
    assert not np.allclose(sim.parcels.sxx, -5.0)  # later steps advance the EVP stress


def test_run_takes_at_most_max_steps_and_none_for_zero():
    sim = small()
    sim.run(2000.0, max_steps=0)
    assert sim.step_count == 0 and sim.time == 0.0
    sim.run(2000.0, max_steps=3)
    assert sim.step_count == 3
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match=r"max_steps = .*allowed: an integer >= 0"):
            sim.run(2000.0, max_steps=bad)


def test_the_previous_steps_pairs_are_released_before_the_next_search():
    """Memory: at most one step's pair arrays are alive (the peak at 1e6 parcels halves)."""
    import weakref

    sim = small()
    sim.step()
    seen = []
    search = sim.neighbour_search
    previous = weakref.ref(sim.last_problem.geometry.w)

    class Watching:
        def __getattr__(self, name):
            return getattr(search, name)

        def pairs(self, *args, **kwargs):
            seen.append(previous() is None)  # the last step's geometry already let go
            return search.pairs(*args, **kwargs)

    sim.neighbour_search = Watching()
    sim.step()
    assert seen == [True]
    assert sim.last_problem is not None and len(sim.last_problem.geometry) > 0


def test_drop_ghost_pairs_keeps_every_pair_with_a_real_particle():
    from riverice.sph import drop_ghost_pairs

    i = np.array([0, 1, 3, 4, 2])
    j = np.array([3, 4, 4, 5, 5])
    ki, kj = drop_ghost_pairs(i, j, 3)
    assert ki.tolist() == [0, 1, 2] and kj.tolist() == [3, 4, 5]
    real_i, real_j = i[:2], j[:2]
    out_i, out_j = drop_ghost_pairs(real_i, real_j, 3)
    assert out_i is real_i and out_j is real_j  # nothing to drop: no copy


def test_one_max_concentration_and_ice_density_for_every_part():
    """N_max and rho_i are material constants: parts that disagree are refused, by name."""
    from riverice.forces import ExternalForces

    with pytest.raises(ValueError, match=r"max_concentration differs .*Simulation 0.95, law 0.6"):
        small(law=ViscousPlasticLaw(max_concentration=0.6), max_concentration=0.95)
    with pytest.raises(ValueError, match=r"rho_ice differs .*law 900.0, boundary 917.0"):
        small(law=ViscousPlasticLaw(rho_ice=900.0))
    # the law's value is the default, and one value given everywhere is accepted
    assert small(law=ViscousPlasticLaw(max_concentration=0.7)).max_concentration == 0.7
    sim = small(law=ViscousPlasticLaw(rho_ice=900.0), forces=ExternalForces(rho_ice=900.0),
                boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0,
                                       rho_ice=900.0), rho_ice=900.0)
    assert sim.rho_ice == 900.0 and sim.outflow.rho_ice == 900.0
    with pytest.raises(ValueError, match=r"rho_ice = nan"):
        small(rho_ice=float("nan"))


def test_the_simulations_material_constants_reach_the_parts_it_makes_itself():
    """Parts given by name (or left to their default) are made with the Simulation's
    rho_ice and N_max; only parts the user built are held to agree."""
    sim = small(boundary="images", rho_ice=900.0, max_concentration=0.7)
    assert sim.rho_ice == 900.0 and sim.max_concentration == 0.7
    assert sim.law.rho_ice == 900.0 and sim.law.max_concentration == 0.7
    assert sim.boundary.rho_ice == 900.0 and sim.forces.rho_ice == 900.0
    assert sim.outflow.rho_ice == 900.0
    by_name = small(law="viscous-plastic", boundary="fixed", rho_ice=900.0)
    assert by_name.law.rho_ice == 900.0 and by_name.boundary.rho_ice == 900.0


def test_time_inputs_are_checked_by_name():
    with pytest.raises(ValueError, match=r"start_time = nan"):
        small(start_time=float("nan"))
    sim = small()
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match=r"max_dt = .*allowed: a time step > 0"):
            sim.step(max_dt=bad)
    assert sim.step_count == 0  # nothing happened
    sim.run(10.0)
    with pytest.raises(ValueError, match=r"until = 5.0 s is before the current time 10.0"):
        sim.run(5.0)
    with pytest.raises(ValueError, match=r"until = nan"):
        sim.run(float("nan"))
    with pytest.raises(ValueError, match=r"would never end"):
        sim.run(float("inf"))
    sim.run(float("inf"), max_steps=1)
    assert sim.time > 10.0
    with pytest.raises(ValueError, match=r"observers\[0\] = 3 is neither callable"):
        sim.run(sim.time + 10.0, observers=[3])
    with pytest.raises(ValueError, match=r"observers = .*an iterable of callables"):
        sim.run(sim.time + 10.0, observers=print)


def test_parcel_inputs_are_checked_by_name():
    ch = Channel.straight(200, 40, booms_at=(150,))
    on_boom = Parcels.from_arrays([[150.0, 20.0]], 500.0, 5.0, 0.5, 0.5)
    with pytest.raises(ValueError, match=r"lies on the boom 'boom0'"):
        Simulation(on_boom, ch)
    for y, bank in ((0.0, "right"), (40.0, "left")):
        with pytest.raises(ValueError, match=rf"lies on the {bank} bank"):
            Simulation(Parcels.from_arrays([[100.0, y]], 500.0, 5.0, 0.5, 0.5), ch)
    p = Parcels.from_arrays([[10.0, 10.0], [20.0, 20.0], [30.0, 30.0]], 500.0, 5.0, 0.5, 0.5)
    p.mass = p.mass[:-1]
    with pytest.raises(ValueError, match=r"parcels.mass has shape \(2,\), expected \(3,\)"):
        Simulation(p, ch)
    with pytest.raises(ValueError, match=r"parcels = None; must be a riverice Parcels"):
        Simulation(None, ch)
    for ids, words in (([0, 1], "ids must have shape"), ([0, 0, 1], "ids has 0 more than once"),
                       ([0.5, 1.0, 2.0], r"ids\[0\] = 0.5 is not an integer")):
        with pytest.raises(ValueError, match=words):
            Parcels.from_arrays(np.zeros((3, 2)), 1.0, 1.0, 1.0, 0.5, ids=ids)
    with pytest.raises(ValueError, match=r"concentration\[0\] = 1.3 is outside .*\(0, 1\]"):
        Parcels.from_arrays(np.zeros((1, 2)), 1.0, 1.0, 1.0, 1.3)


@pytest.mark.parametrize("args, words", [
    ((0, 100, 0, 50, 0.0), r"size = 0.0 is outside the allowed range"),
    ((0, 100, 0, 50, float("nan")), r"size = nan"),
    ((100, 0, 0, 50, 10.0), r"x1 = 0 m is not above x0 = 100"),
    ((0, 100, 50, 50, 10.0), r"y1 = 50 m is not above y0 = 50"),
])
def test_lattice_parcels_box_and_size_are_checked(args, words):
    with pytest.raises(ValueError, match=words):
        lattice_parcels(*args, 0.2, 0.6)


def test_inflow_above_n_max_is_refused():
    with pytest.raises(ValueError, match=r"inflow.concentration = 0.9 is above N_max = 0.6"):
        small(inflow=IceInflow(1.0, 0.9, 0.2, 20.0))


@pytest.mark.parametrize("kw, words", [
    (dict(concentration=0.0), r"concentration = 0.0"),
    (dict(thickness=-0.2), r"thickness = -0.2"),
    (dict(velocity=0.5), r"velocity = 0.5; allowed: one finite \(u, v\) pair"),
])
def test_lattice_parcels_name_the_bad_argument(kw, words):
    args = dict(x0=0.0, x1=100.0, y0=0.0, y1=50.0, size=10.0, thickness=0.2,
                concentration=0.6)
    args.update(kw)
    with pytest.raises(ValueError, match=words):
        lattice_parcels(**args)


@pytest.mark.parametrize("kw, words", [
    (dict(forces="default"), r"forces = 'default'; allowed: an ExternalForces instance"),
    (dict(inflow=2.0), r"inflow = 2.0; allowed: an IceInflow instance"),
    (dict(remove_outflow="no"), r"remove_outflow = 'no'; allowed: True or False"),
    (dict(damping_time=None), r"damping_time = None; allowed: a time in \(0, inf\]"),
])
def test_simulation_parts_of_the_wrong_kind_are_refused_by_name(kw, words):
    with pytest.raises(ValueError, match=words):
        small(**kw)


def test_a_water_model_spun_up_to_another_time_is_warned_about():
    water = UniformCurrent((0.6, 0.0))
    water.time = 900.0
    with pytest.warns(UserWarning, match=r"hydrodynamics.time = 900 s is set to start_time = "
                                         r"0 s"):
        sim = small(hydrodynamics=water)
    assert sim.hydrodynamics.time == 0.0
    water.time = 900.0
    assert small(hydrodynamics=water, start_time=900.0).time == 900.0  # no warning needed


class _Plugin:
    """A neighbour search from outside riverice wrapping the linked list, spoilt on demand."""

    @staticmethod
    def make(spoil):
        from riverice.neighbours import get as get_search
        from riverice.neighbours.base import NeighbourSearch, Pairs

        inner = get_search("linked-list")()

        class PluginSearch(NeighbourSearch):
            def pairs(self, positions, radius, window="circle"):
                p = inner.pairs(positions, radius, window=window)
                return Pairs(*spoil(np.asarray(p.i), np.asarray(p.j)))

        return PluginSearch()


@pytest.mark.parametrize("spoil, words", [
    (lambda i, j: (np.concatenate([i, i[:3]]), np.concatenate([j, j[:3]])),
     "a pair more than once"),
    (lambda i, j: (np.concatenate([i, [0]]), np.concatenate([j, [0]])),
     r"pair \d+ = \(0, 0\) with i >= j"),
    (lambda i, j: (j, i), r"pair 0 = .* with i >= j"),
    (lambda i, j: (np.concatenate([i, [0]]), np.concatenate([j, [10**6]])),
     r"an index outside"),
])
def test_a_plugin_search_that_breaks_the_contract_is_named_on_the_first_step(spoil, words):
    sim = small(neighbour_search=_Plugin.make(spoil))
    with pytest.raises(ValueError, match=rf"neighbour search PluginSearch returned {words}"):
        sim.step()


def test_a_plugin_search_that_keeps_the_contract_runs():
    sim = small(neighbour_search=_Plugin.make(lambda i, j: (i, j)))
    sim.step()
    assert sim.step_count == 1


def test_the_laws_density_is_the_default_of_the_parts_made_here():
    """``rho_ice`` not given: the law's, for the boundary and forces the simulation makes."""
    ch = Channel.straight(300.0, 40.0, booms_at=(250.0,))
    sim = Simulation(lattice_parcels(50.0, 150.0, 0.0, 40.0, 10.0, 0.2, 0.6, rho_ice=900.0), ch,
                     law=ViscousPlasticLaw(rho_ice=900.0), hydrodynamics=UniformCurrent((0.6, 0)))
    assert sim.rho_ice == sim.boundary.rho_ice == sim.forces.rho_ice == 900.0


def test_boom_loads_do_not_depend_on_the_neighbour_search():
    """The ice state agrees to round-off across searches, and so must the boom's loads: the
    corner images at the boom's ends on the banks were counted or not by round-off (the
    segment to them passes through the boom's end), 5e-4 of the load here and 8 % in a
    bin of the Fig. 3 case."""
    loads, positions = {}, {}
    for search in ("heapsort", "linked-list", "kdtree"):
        ch = Channel.straight(200.0, 40.0, booms_at=(120.0,))
        sim = Simulation(lattice_parcels(40.0, 110.0, 0.0, 40.0, 5.0, 0.2, 0.6), ch,
                         neighbour_search=search, hydrodynamics=UniformCurrent((0.6, 0.0)))
        sim.run(300.0)
        positions[search] = sim.parcels.position
        loads[search] = sim.channel.booms[0].load_series()[1]
    ref = loads["heapsort"]
    assert ref.max() > 0
    for search in ("linked-list", "kdtree"):
        assert np.abs(positions[search] - positions["heapsort"]).max() < 1e-6
        assert np.abs(loads[search] - ref).max() < 1e-7 * ref.max(), search


def test_the_explicit_integrator_says_when_its_viscous_limit_holds_the_step():
    from riverice.integrators.leapfrog_rk4 import LeapfrogRK4

    with pytest.warns(UserWarning, match="viscous_coefficient = 1.0 is above 0.5"):
        LeapfrogRK4(viscous_coefficient=1.0)
    ch = Channel.straight(300.0, 40.0, booms_at=(250.0,))
    sim = Simulation(lattice_parcels(50.0, 240.0, 0.0, 40.0, 10.0, 0.2, 0.6), ch,
                     integrator="leapfrog-rk4", hydrodynamics=UniformCurrent((0.6, 0)))
    with pytest.warns(UserWarning, match=r"leapfrog-rk4: the explicit viscous limit holds the "
                                         r"time step at .* s, where eq. 36 alone would allow"):
        sim.run(1.0)
