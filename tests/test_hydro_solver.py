"""The finite-element shallow-water model: contract, bad input, balance, friction, ice layer."""

import warnings

import numpy as np
import pytest

from riverice.hydro import HYDRODYNAMICS
from riverice.hydro.fem import FiniteElementShallowWater, NegativeDepthError
from riverice.hydro.friction import friction_coefficients, friction_slope, unit_conveyance
from riverice.hydro.generators import rectangle_mesh
from riverice.hydro.ice_layer import IceCover, seepage_discharge


def channel(**kw):
    mesh = rectangle_mesh(1000.0, 100.0, 10, 2, bed=lambda x, y: 1e-3 * (1000.0 - x))
    params = dict(inflow_discharge=200.0, outflow_stage=2.0, manning_bed=0.03)
    params.update(kw)
    return mesh, FiniteElementShallowWater(mesh, np.maximum(mesh.bed + 1.5, 2.0), **params)


def test_registered_as_finite_element():
    assert "finite-element" in HYDRODYNAMICS.available()
    assert HYDRODYNAMICS.get("finite-element") is FiniteElementShallowWater


def test_negative_initial_depth_names_the_node():
    mesh = rectangle_mesh(10.0, 2.0, 5, 1, closed=True, bed=lambda x, y: 0.1 * x)
    with pytest.raises(ValueError, match=r"initial depth at node \d+ .* must be > 0"):
        FiniteElementShallowWater(mesh, 0.5)


def test_ill_posed_boundary_tags():
    mesh = rectangle_mesh(10.0, 2.0, 5, 1)
    inflow_only = rectangle_mesh(10.0, 2.0, 5, 1, closed=True)
    from riverice.hydro.mesh import TriangleMesh

    tags = {"inflow": inflow_only.boundary_edges[inflow_only.edge_midpoint[:, 0] < 1e-9]}
    no_outflow = TriangleMesh(inflow_only.nodes, inflow_only.triangles, 0.0, tags)
    with pytest.raises(ValueError, match="no outflow"):
        FiniteElementShallowWater(no_outflow, 1.0, inflow_discharge=1.0)
    with pytest.raises(ValueError, match="inflow_discharge"):
        FiniteElementShallowWater(mesh, 1.0, outflow_stage=1.0)
    with pytest.raises(ValueError, match="outflow_stage"):
        FiniteElementShallowWater(mesh, 1.0, inflow_discharge=1.0)
    with pytest.raises(ValueError, match="courant"):
        FiniteElementShallowWater(mesh, 1.0, inflow_discharge=1.0, outflow_stage=1.0, courant=2.0)


def test_time_step_above_the_limit_is_an_error():
    mesh, model = channel()
    limit = model.stable_time_step()
    with pytest.raises(ValueError, match="above the stability limit"):
        model.step(1.5 * limit)
    assert model.steps == 0
    with pytest.raises(ValueError, match=r"time_step = .* above the stability limit .* of the "
                                         r"initial state.*allowed: \(0, "):
        FiniteElementShallowWater(
            mesh, model.eta, inflow_discharge=200.0, outflow_stage=2.0, time_step=2 * limit
        )
    fixed = FiniteElementShallowWater(
        mesh, model.eta, inflow_discharge=200.0, outflow_stage=2.0, time_step=0.5 * limit
    )
    fixed.step()
    model.step(0.9 * limit)  # below it: fine


def test_per_node_inputs_of_the_wrong_shape_or_not_finite_are_named():
    mesh, model = channel()
    n = mesh.n_nodes
    with pytest.raises(ValueError, match=r"initial_stage has shape \(5,\); allowed: a scalar"):
        FiniteElementShallowWater(mesh, np.ones(5), inflow_discharge=200.0, outflow_stage=2.0)
    with pytest.raises(ValueError, match=rf"initial_discharge has shape \({n}, 3\)"):
        FiniteElementShallowWater(mesh, model.eta, initial_discharge=np.zeros((n, 3)),
                                  inflow_discharge=200.0, outflow_stage=2.0)
    with pytest.raises(ValueError, match=r"initial_discharge\[\(0, 0\)\] = nan is not finite"):
        FiniteElementShallowWater(mesh, model.eta, initial_discharge=(np.nan, 0.0),
                                  inflow_discharge=200.0, outflow_stage=2.0)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_negative_depth_during_a_run_stops_and_keeps_the_last_good_state(backend):
    mesh = rectangle_mesh(100.0, 10.0, 20, 2, closed=True)
    model = FiniteElementShallowWater(
        mesh, 0.05, initial_discharge=(0.5, 0.0), manning_bed=0.0, backend=backend
    )
    with pytest.raises(NegativeDepthError, match=r"node \d+ .* t = ") as info:
        for _ in range(10_000):
            model.step()
    err = info.value
    assert err.depth <= 0 and err.time > model.time
    assert np.all(model.depth > 0)  # last good state kept
    assert model.time == pytest.approx(err.time - model._dt_prev)


def test_lake_at_rest_with_floating_ice_and_seepage_stays_exact():
    mesh = rectangle_mesh(
        25.0,
        2.0,
        25,
        2,
        closed=True,
        bed=lambda x, y: np.where(abs(x - 10) < 2, 0.2 - 0.05 * (x - 10) ** 2, 0),
    )
    ice = IceCover.uniform(mesh.n_nodes, 0.6, 0.3)
    model = FiniteElementShallowWater(mesh, 0.8, ice_cover=ice, eddy_viscosity=0.5)
    for _ in range(1000):  # quick variant; verification/hydro_bump.py runs 1e4 steps
        model.step()
    assert np.abs(model.eta - 0.8).max() < 1e-13
    assert np.abs(model.discharge).max() < 1e-13


def test_uniform_flow_is_a_steady_state():
    """Normal depth with Manning friction on a slope: the discrete operators keep it."""
    n_b, slope, q = 0.03, 1e-3, 2.0
    h_n = (q * n_b / np.sqrt(slope)) ** 0.6
    mesh = rectangle_mesh(2000.0, 100.0, 20, 2, bed=lambda x, y: slope * (2000.0 - x))
    model = FiniteElementShallowWater(
        mesh,
        mesh.bed + h_n,
        initial_discharge=(q, 0.0),
        inflow_discharge=q * 100.0,
        outflow_stage=h_n,
        manning_bed=n_b,
        eddy_viscosity=1.0,
    )
    model.run(2000.0)
    assert np.abs(model.depth - h_n).max() < 1e-9
    assert np.abs(model.discharge[:, 0] - q).max() < 1e-9


def test_strong_friction_is_stable():
    mesh, model = channel(manning_bed=5.0)
    model.run(600.0)
    assert np.all(np.isfinite(model.eta)) and np.all(model.depth > 0)


def test_closed_basin_conserves_volume_with_ice_and_seepage():
    mesh = rectangle_mesh(200.0, 20.0, 20, 2, closed=True)
    x = mesh.nodes[:, 0]
    ice = IceCover.uniform(mesh.n_nodes, 0.5, 0.4, velocity=(0.1, 0.0))
    ice.grounded[x > 150] = True
    ice.thickness[x > 150] = 3.0
    model = FiniteElementShallowWater(mesh, 2.0 + 0.05 * np.cos(np.pi * x / 200), ice_cover=ice)
    v0 = model.volume()
    for _ in range(300):
        model.step()
    assert model.volume() == pytest.approx(v0, rel=1e-13)
    assert abs(model.mass_error()) < 1e-13


def test_set_ice_cover_conserves_water_volume():
    mesh = rectangle_mesh(100.0, 10.0, 10, 2, closed=True)
    model = FiniteElementShallowWater(mesh, 3.0)
    v0 = model.volume()
    ice = IceCover.uniform(mesh.n_nodes, 0.6, 1.0)
    ice.grounded[:5] = True
    model.set_ice_cover(ice)
    assert model.volume() == pytest.approx(v0, rel=1e-14)
    floating = ~ice.grounded
    # floating ice displaces its submerged volume: eta rises by N t'
    assert np.allclose(model.depth[floating], 3.0 + 0.6 * 0.917)


def test_friction_limits():
    q, h = 2.0, 3.0
    # open water: Manning
    assert friction_slope(q, h, 0.03) == pytest.approx(0.03**2 * q**2 / h ** (10 / 3))
    # fixed full cover: Sabaneev composite on R = H'/2
    n_c = ((0.03**1.5 + 0.05**1.5) / 2) ** (2 / 3)
    expected = n_c**2 * q**2 / (h**2 * (h / 2) ** (4 / 3))
    assert friction_slope(q, h, 0.03, 0.05, 1.0) == pytest.approx(expected, rel=1e-12)
    kb, ks = friction_coefficients(
        np.array([q / h]), np.array([q / h]), np.array([h]), 0.03, 0.05, np.array([1.0])
    )
    assert (kb + ks) * q == pytest.approx(9.81 * h * expected, rel=1e-12)
    # conveyance inverts the friction slope
    k = unit_conveyance(h, 0.03, 0.05, 1.0)
    assert k * np.sqrt(expected) == pytest.approx(q, rel=1e-12)


def test_seepage_law_and_ice_carried_flux():
    j = 4e-4
    qx, qy = seepage_discharge(np.array([-j]), np.array([0.0]), np.array([2.0]))
    assert qx[0] == pytest.approx(1.6 * 2.0 * np.sqrt(j))  # V_s = lambda sqrt(J), eq. 9
    assert qy[0] == 0.0
    mesh = rectangle_mesh(100.0, 10.0, 10, 2, closed=True)
    ice = IceCover.uniform(mesh.n_nodes, 0.5, 0.5, velocity=(0.3, 0.0))
    model = FiniteElementShallowWater(mesh, 3.0, ice_cover=ice)
    qi = model.total_discharge()[:, 0]
    x = mesh.nodes[:, 0]
    inner = (x > 0) & (x < 100)
    assert np.allclose(qi[inner], 0.3 * 0.917 * 0.5 * 0.5)  # q_i = V dH (1 - N), eq. 8
    assert np.allclose(qi[~inner], 0.0)  # no ice-carried water through the end walls


def test_hydrograph_and_stage_series():
    mesh, model = channel(
        inflow_discharge=([0.0, 600.0], [200.0, 400.0]), outflow_stage=lambda t: 2.0 + 1e-4 * t
    )
    model.run(300.0)
    assert model.boundary_discharge()["inflow"] == pytest.approx(300.0, rel=1e-9)
    assert model.eta[model.boundary.outflow] == pytest.approx(2.03)


def _mixed_ice_model(backend, mesh=None, **kw):
    """A reach with ice of all kinds: floating moving ice with seepage, grounded ice in the
    downstream third and at part of the inflow section, inflow, outflow and walls."""
    if mesh is None:
        mesh = rectangle_mesh(200.0, 40.0, 12, 4, bed=lambda x, y: 1e-3 * (200 - x) + 0.01 * y)
    x, y = mesh.nodes.T
    ice = IceCover.uniform(mesh.n_nodes, 0.4, 0.3, velocity=(0.2, 0.05))
    grounded = (x > 150) | ((x < 20) & (y > 20))
    ice.grounded[grounded] = True
    ice.thickness[grounded] = 3.0
    eta0 = 1.5 + 0.05 * np.sin(x / 17.0) + 0.02 * np.cos(y / 5.0)
    params = dict(
        initial_discharge=(0.5, 0.1),
        inflow_discharge=20.0,
        outflow_stage=lambda t: 1.5 + 1e-4 * t,
        ice_cover=ice,
        eddy_viscosity=0.3,
        manning_bed=0.03 + 0.01 * (y > 20),
        backend=backend,
    )
    params.update(kw)
    return FiniteElementShallowWater(mesh, eta0, **params)


def _run_mixed(model, steps=30):
    """Steps with a change of dt in the middle (a leapfrog restart); the observables."""
    limits = []
    for k in range(steps):
        limits.append(model.stable_time_step())
        model.step(0.5 * model._auto_time_step() if k == steps // 2 else None)
    return {
        "eta": model.eta,
        "discharge": model.discharge,
        "limits": np.array(limits),
        "net_inflow_volume": model.net_inflow_volume,
        "last_rate": model.last_rate,
        "mass_error": model.mass_error(),
        "grounded": model.node_fields()["grounded"],
    }


@pytest.mark.parametrize("robert", [0.05, 0.0], ids=["raw-filter", "no-filter"])
def test_compiled_and_reference_steps_agree(robert):
    # the compiled kernels (backend "numba") against the readable numpy reference
    runs = {
        b: _run_mixed(_mixed_ice_model(b, robert_coefficient=robert)) for b in ("numpy", "numba")
    }
    ref, fast = runs["numpy"], runs["numba"]
    assert ref["grounded"].any() and not ref["grounded"].all()
    np.testing.assert_array_equal(ref["grounded"], fast["grounded"])
    for key in ("eta", "discharge", "limits", "net_inflow_volume", "last_rate"):
        np.testing.assert_allclose(fast[key], ref[key], rtol=1e-12, atol=1e-13, err_msg=key)
    assert fast["mass_error"] == pytest.approx(ref["mass_error"], rel=1e-9, abs=1e-15)


def _renumbered(mesh, seed):
    """The same mesh with its nodes in a random order (tags and bed carried along)."""
    return mesh.renumbered(np.random.default_rng(seed).permutation(mesh.n_nodes))[0]


def _brute_force_ring_check(schedule, row_start, columns, triangles):
    """Run the schedule's stages symbolically: no ring row may be reused while live."""
    n = row_start.size - 1
    size = schedule["ring_size"]
    last = triangles.max(axis=1)[schedule["order"]]
    tri = triangles[schedule["order"]]
    slot = {}  # ring row -> node living there
    done = {"pre": set(), "gather": set(), "tri": [0] * n, "upd": set()}
    n_tri = np.bincount(triangles.ravel(), minlength=n)
    pre = upd = 0
    for b, (pe, ue) in enumerate(zip(schedule["pre_end"], schedule["upd_end"], strict=True)):
        for j in range(pre, pe):
            old = slot.get(j % size)
            assert old is None or old in done["upd"], (j, old)  # the old node is finished
            slot[j % size] = j
            done["pre"].add(j)
        pre = pe
        r0, r1 = b * schedule["block"], min((b + 1) * schedule["block"], n)
        for i in range(r0, r1):
            for j in columns[row_start[i] : row_start[i + 1]]:
                assert j in done["pre"] and slot[j % size] == j, (i, j)
            done["gather"].add(i)
        for e in range(schedule["tri_start"][b], schedule["tri_start"][b + 1]):
            assert r0 <= last[e] < r1
            for a in tri[e]:
                assert a in done["gather"] and slot[a % size] == a, (e, a)
                done["tri"][a] += 1
        for u in range(upd, ue):
            assert done["tri"][u] == n_tri[u] and slot[u % size] == u, u
            done["upd"].add(u)
        upd = ue
    assert upd == n and len(done["upd"]) == n


@pytest.mark.parametrize("seed, block", [(None, 4), (1, 8), (2, 64)])
def test_wavefront_schedule_orders_every_stage_after_its_inputs(seed, block):
    # any node numbering: banded (the generator's), or random (a bandwidth of the whole mesh)
    import scipy.sparse as sp

    from riverice.hydro.fem_kernels import wavefront_schedule

    mesh = rectangle_mesh(300.0, 60.0, 15, 6)
    if seed is not None:
        mesh = _renumbered(mesh, seed)
    t = mesh.triangles
    adjacency = sp.csr_matrix(
        (np.ones(9 * len(t)), (np.repeat(t, 3, axis=1).ravel(), np.tile(t, (1, 3)).ravel()))
    )
    schedule = wavefront_schedule(adjacency.indptr, adjacency.indices, t, block)
    assert np.array_equal(np.sort(schedule["order"]), np.arange(len(t)))
    if seed is None:
        assert schedule["ring_size"] < mesh.n_nodes  # the ring wraps around: tested
    _brute_force_ring_check(schedule, adjacency.indptr, adjacency.indices, t)
    if schedule["ring_size"] < mesh.n_nodes:  # the check fails on a ring half as long
        halved = dict(schedule, ring_size=schedule["ring_size"] // 2)
        with pytest.raises(AssertionError):
            _brute_force_ring_check(halved, adjacency.indptr, adjacency.indices, t)
    with pytest.raises(ValueError, match="block"):
        wavefront_schedule(adjacency.indptr, adjacency.indices, t, 0)


@pytest.mark.parametrize("renumber", [False, True], ids=["banded", "random-numbering"])
def test_compiled_step_with_a_wrapping_ring_agrees_with_the_reference(monkeypatch, renumber):
    # small blocks on a larger mesh: the ring is shorter than the node count and wraps
    import riverice.hydro.fem_kernels as kernels

    monkeypatch.setattr(kernels, "WAVEFRONT_BLOCK", 8)
    mesh = rectangle_mesh(400.0, 40.0, 24, 4, bed=lambda x, y: 1e-3 * (400 - x) + 0.01 * y)
    if renumber:
        mesh = _renumbered(mesh, 3)
    runs = {b: _run_mixed(_mixed_ice_model(b, mesh=mesh), steps=16) for b in ("numpy", "numba")}
    model = _mixed_ice_model("numba", mesh=mesh)
    model.step()
    if not renumber:
        ring_rows = model._compiled().ring.size // kernels.RING_WIDTH
        assert ring_rows < mesh.n_nodes
    ref, fast = runs["numpy"], runs["numba"]
    assert ref["grounded"].any() and not ref["grounded"].all()
    np.testing.assert_array_equal(ref["grounded"], fast["grounded"])
    for key in ("eta", "discharge", "limits", "net_inflow_volume", "last_rate"):
        np.testing.assert_allclose(fast[key], ref[key], rtol=1e-12, atol=1e-13, err_msg=key)


def test_cube_root_matches_numpy_and_its_plain_python_version():
    from riverice.hydro.fem_kernels import CBRT_RANGE, cube_root

    rng = np.random.default_rng(5)
    z = np.concatenate(
        [
            10.0 ** rng.uniform(-300, 300, 2000),
            rng.uniform(0.5, 8.0, 2000),  # every mantissa of the estimate
            [1e-300, 1.0, 8.0, 1e300],
        ]
    )
    assert z.min() >= CBRT_RANGE[0] and z.max() <= CBRT_RANGE[1]
    compiled = np.array([cube_root(v) for v in z])
    plain = np.array([cube_root.py_func(v) for v in z])
    np.testing.assert_array_equal(compiled, plain)
    # z y^2 after four Newton steps: within a few ulp (measured: 8.4e-16 at most)
    np.testing.assert_allclose(compiled, np.cbrt(z), rtol=1e-15, atol=0)
    for special in (0.0, np.inf):  # outside the range: exact at zero and infinity
        assert cube_root(special) == np.cbrt(special) == cube_root.py_func(special)
    assert np.isnan(cube_root(np.nan)) and np.isnan(cube_root.py_func(np.nan))


def test_compiled_path_follows_a_new_bed_roughness():
    # the compiled path keeps n_b^(3/2); a new manning_bed array must be picked up
    runs = {}
    for backend in ("numpy", "numba"):
        model = _mixed_ice_model(backend)
        model.step()
        model.manning_bed = np.full(model.mesh.n_nodes, 0.05)
        for _ in range(5):
            model.step()
        runs[backend] = model.discharge
    np.testing.assert_allclose(runs["numba"], runs["numpy"], rtol=1e-12, atol=1e-13)
    with pytest.raises(ValueError, match="read-only"):
        _mixed_ice_model("numba").manning_bed[0] = 0.1  # in place would go unnoticed


def test_kernels_run_as_plain_python_with_the_same_numbers(monkeypatch):
    # what NUMBA_DISABLE_JIT=1 runs: the kernels' Python functions
    import riverice.hydro.fem as fem

    compiled = _run_mixed(_mixed_ice_model("numba"), steps=8)
    for name in ("leapfrog_step", "finish_step", "stability_rates"):
        monkeypatch.setattr(fem, name, getattr(fem, name).py_func)
    plain = _run_mixed(_mixed_ice_model("numba"), steps=8)
    for key in ("eta", "discharge", "limits", "net_inflow_volume"):
        np.testing.assert_allclose(plain[key], compiled[key], rtol=1e-13, atol=1e-14, err_msg=key)


def test_steady_flow_through_a_curved_reach_conserves_discharge():
    from riverice.hydro.generators import channel_mesh
    from riverice.hydro.steady import run_to_steady

    def arc(u):
        a = 0.5 * np.pi * u
        return np.column_stack([300.0 * np.sin(a), 300.0 * (1 - np.cos(a))])

    mesh = channel_mesh(arc, 40.0, 20, 4, bed=lambda s, n: 1e-3 * (471.2 - s))
    model = FiniteElementShallowWater(
        mesh,
        np.maximum(mesh.bed + 1.5, 1.5),
        inflow_discharge=60.0,
        outflow_stage=1.5,
        manning_bed=0.03,
        eddy_viscosity=0.5,
    )
    result = run_to_steady(model, tol=1e-6, max_time=2e4)
    assert result.converged and result.residual < 1e-6
    flux = model.boundary_discharge()
    assert flux["inflow"] == pytest.approx(60.0, rel=1e-12)
    assert flux["outflow"] == pytest.approx(60.0, rel=2e-3)
    # walls: no normal discharge at the bank nodes
    b = model.boundary
    qn = np.einsum("ij,ij->i", model.discharge[b.wall], b.wall_normal)
    assert np.abs(qn).max() < 1e-12


def test_inflow_distribution_follows_conveyance_under_a_level_surface():
    """Deeper parts of the section take more of Q (K ~ H^(5/3)/n), and a local rise of
    eta acts only through the section-mean level (the local feedback was unstable)."""
    mesh = rectangle_mesh(100.0, 20.0, 5, 4, bed=lambda x, y: -0.05 * y)
    model = FiniteElementShallowWater(mesh, 1.0, inflow_discharge=20.0, outflow_stage=1.0)
    b = model.boundary
    st = model._ice_state(model.eta, b.inflow)  # the inflow nodes' ice-layer state
    q = model._inflow_targets(0.0, st)
    depth = 1.0 + 0.05 * mesh.nodes[b.inflow, 1]
    assert np.allclose(q / q.max(), (depth / depth.max()) ** (5 / 3))
    assert np.sum(q * b.inflow_length) == pytest.approx(20.0)
    bumped = model.eta
    bumped[b.inflow[1]] += 0.1
    q2 = model._inflow_targets(0.0, model._ice_state(bumped, b.inflow))
    level = model.eta
    level[b.inflow] += 0.1 * b.inflow_length[1] / b.inflow_length.sum()
    q3 = model._inflow_targets(0.0, model._ice_state(level, b.inflow))
    assert np.allclose(q2, q3, rtol=1e-12)  # only the section-mean level matters


def test_repeated_short_runs_keep_the_time_step_near_the_limit():
    """Regression (bug report: sub-steps fell from ~1.3 s to ~0.02 s on a 5 km reach).

    ``run`` used to shorten its last steps to land on ``until`` and the next call kept
    that shortened step (to avoid a leapfrog restart), so every coupling interval that
    was not a multiple of the step ratcheted the step down, without limit.
    """
    mesh, model = channel()
    limit = model.stable_time_step()
    taken = []
    for _ in range(30):
        until = model.time + 7.3 * limit  # not a multiple of the step
        start = model.steps
        model.run(until)
        taken.append((until - model.time, model._dt_prev, model.steps - start))
    assert abs(model.time - 30 * 7.3 * limit) < 1e-9 * model.time
    smallest = min(dt for _, dt, _ in taken)
    assert smallest > 0.5 * limit, (smallest, limit)
    # no drift: the number of steps per call stays that of the first calls
    counts = [k for _, _, k in taken]
    assert max(counts) <= counts[0] + 1, counts


def test_node_fields_are_consistent_copies():
    mesh, model = channel(ice_cover=IceCover.uniform(33, 0.6, 0.5))
    f = model.node_fields()
    assert set(f) == {
        "depth",
        "eta",
        "bed",
        "discharge",
        "under_ice_depth",
        "ice_concentration",
        "ice_thickness",
        "grounded",
    }
    np.testing.assert_allclose(f["depth"], f["eta"] - f["bed"])
    assert f["discharge"].shape == (mesh.n_nodes, 2)
    np.testing.assert_allclose(f["under_ice_depth"], f["depth"] - 0.917 * 0.5, rtol=1e-12)
    assert f["grounded"].dtype == bool and not f["grounded"].any()
    f["eta"][:] = 0.0  # a copy: the model is unchanged
    assert np.all(model.eta > 0.0)


@pytest.mark.parametrize("boundary_bad, expected", [(3, 3), (9, 7), (None, 7)])
def test_first_bad_node_combines_the_interior_and_the_boundary_checks(boundary_bad, expected):
    # leapfrog_step checks the nodes off the boundary and passes its first bad node
    # (here 7) to finish_step, which checks the boundary nodes: the smaller index wins
    from riverice.hydro.fem_kernels import finish_step

    n = 12
    eta = np.full(n, 1.0)
    bed = np.zeros(n)
    new = [np.full(n, 1.0), np.zeros(n), np.zeros(n)]
    boundary = np.array([0, 3, 9, 11])
    if boundary_bad is not None:
        new[0][boundary_bad] = -0.5  # depth -0.5 m at a boundary node
    none = np.zeros(0, dtype=np.int64)
    bad, change = finish_step(
        eta, eta * 0, eta * 0, eta, eta * 0, eta * 0, new[0], new[1], new[2],
        np.zeros(n, dtype=np.bool_), np.empty(n), np.empty(n), np.empty(n), False, 0.05, 0.53,
        bed, boundary, none, np.zeros((0, 2)), np.zeros(0, dtype=np.bool_), none, 0.0, none,
        np.zeros(0), np.zeros(0), 7, 0.25,
    )  # fmt: skip
    assert bad == expected
    assert change == 0.25  # no good boundary node changed eta by more


def test_negative_depth_off_the_boundary_names_the_same_node_in_both_backends():
    # a bump in the middle of a closed basin runs dry first: the node loop's own check
    def bump(x, y):
        return 0.3 * np.exp(-((x - 50.0) ** 2 + (y - 10.0) ** 2) / 20.0)

    errors = {}
    for backend in ("numpy", "numba"):
        mesh = rectangle_mesh(100.0, 20.0, 20, 4, closed=True, bed=bump)
        model = FiniteElementShallowWater(
            mesh, 0.35, initial_discharge=(0.3, 0.0), manning_bed=0.0, backend=backend
        )
        with pytest.raises(NegativeDepthError) as info:
            for _ in range(10_000):
                model.step()
        errors[backend] = info.value
    ref, fast = errors["numpy"], errors["numba"]
    assert fast.node == ref.node and fast.time == ref.time
    assert fast.depth == pytest.approx(ref.depth, rel=1e-9)
    assert mesh.nodes[fast.node].tolist() == [50.0, 10.0]  # the bump's top, off the walls


def test_a_mesh_numbering_with_a_large_bandwidth_gets_a_warning(monkeypatch):
    import riverice.hydro.fem as fem
    import riverice.hydro.fem_kernels as kernels

    mesh = _renumbered(rectangle_mesh(300.0, 60.0, 15, 6), 4)
    # this small mesh as a large one: blocks of 4 nodes, and a ring of 100 rows fits
    monkeypatch.setattr(kernels, "WAVEFRONT_BLOCK", 4)
    monkeypatch.setattr(fem, "RING_ROWS_IN_CACHE", 100)
    with pytest.warns(UserWarning, match=r"bandwidth \d+ .*renumbered\(\)"):
        FiniteElementShallowWater(mesh, 1.0, inflow_discharge=1.0, outflow_stage=1.0).step()
    banded, _order = mesh.renumbered()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FiniteElementShallowWater(banded, 1.0, inflow_discharge=1.0, outflow_stage=1.0).step()
