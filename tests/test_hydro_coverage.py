"""The scenario's finite-element mesh follows its banks; a mesh leaving them dry is refused."""

import warnings

import numpy as np
import pytest

from riverice.hydro.coverage import bank_gap, distance_outside
from riverice.hydro.generators import bank_mesh, channel_mesh, rectangle_mesh
from riverice.scenario import ScenarioError, load_scenario
from riverice.scenario.build import banks_of, build_hydrodynamics

FE = ["methods.hydrodynamics=finite-element", "hydraulics.discharge=500",
      "hydraulics.mesh_spacing=50"]


def polygon_area(left, right):
    """Area of the channel between two banks (the shoelace formula), m^2."""
    x, y = np.vstack([left, right[::-1]]).T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_distance_outside_a_square():
    mesh = rectangle_mesh(1.0, 1.0, 4, 4)
    d = distance_outside(mesh, np.array([[0.5, 0.5], [2.0, 0.5], [-1.0, -1.0], [1.0, 1.0]]))
    np.testing.assert_allclose(d, [0.0, 1.0, np.sqrt(2.0), 0.0], atol=1e-12)


def test_bank_mesh_of_a_straight_reach_is_the_centreline_mesh():
    m = bank_mesh([[0, 500], [5000, 500]], [[0, 0], [5000, 0]], 100, 10)
    c = channel_mesh([[0, 250], [5000, 250]], 500.0, 100, 10)
    np.testing.assert_allclose(m.nodes, c.nodes, atol=1e-9)
    np.testing.assert_array_equal(m.triangles, c.triangles)
    for tag in ("inflow", "outflow", "wall"):
        np.testing.assert_array_equal(m.edges_tagged(tag), c.edges_tagged(tag))


@pytest.mark.parametrize("left, right", [
    ([[0, 500], [5000, 300]], [[0, 0], [5000, 0]]),                           # narrowing
    ([[0, 300], [2000, 300], [3000, 600], [5000, 600]], [[0, 0], [5000, 100]]),  # 4 vs 2
])
def test_a_scenario_mesh_covers_its_banks_and_no_more(left, right):
    boom = f"geometry.booms=[[[4500, {np.interp(4500, *np.array(right).T)}], [4500, " \
           f"{np.interp(4500, *np.array(left).T)}]]]"
    scenario = load_scenario("default", [*FE, f"geometry.left_bank={left}",
                                         f"geometry.right_bank={right}", boom])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = build_hydrodynamics(scenario.data)
    lb, rb = banks_of(scenario.data)
    gap, _ = bank_gap(model.mesh, lb, rb, step=5.0)
    assert gap < 1e-6
    assert model.mesh.total_area() == pytest.approx(polygon_area(lb, rb), rel=1e-9)  # no more


def test_a_right_angle_bend_is_covered_through_its_corners():
    left = [[0, 100], [500, 100], [500.0, 600.0]]
    right = [[0, 0], [600, 0], [600.0, 600.0]]
    scenario = load_scenario("default", [
        "methods.hydrodynamics=finite-element", "hydraulics.discharge=100",
        "hydraulics.mesh_spacing=25", f"geometry.left_bank={left}",
        f"geometry.right_bank={right}", "geometry.booms=[[[500, 550], [600, 550]]]",
        "ice.extent=[0, 10]"])
    model = build_hydrodynamics(scenario.data)
    lb, rb = banks_of(scenario.data)
    assert bank_gap(model.mesh, lb, rb, step=2.0)[0] < 1e-6
    assert model.mesh.total_area() == pytest.approx(polygon_area(lb, rb), rel=1e-9)


def test_a_mesh_that_cannot_be_built_names_the_spacing(monkeypatch):
    import riverice.hydro.generators as generators

    def inverted(*args, **kwargs):
        raise ValueError("triangle 7 is inverted")

    monkeypatch.setattr(generators, "bank_mesh", inverted)
    scenario = load_scenario("default", FE)
    with pytest.raises(ScenarioError, match=r"hydraulics.mesh_spacing = 50.0 m: the mesh "
                                            r"between the banks cannot be built \(triangle 7"):
        build_hydrodynamics(scenario.data)


def write_grid(path, x, y):
    xx, yy = np.meshgrid(x, y, indexing="ij")
    np.savez(path, x=x, y=y, z=100.0 - 1e-4 * xx + 0.0 * yy)
    return path


def test_a_bathymetry_grid_spanning_the_banks_is_accepted(tmp_path):
    # the default channel: 600 m x 60 m
    grid = write_grid(tmp_path / "bed.npz", np.linspace(-10, 610, 63), np.linspace(-5, 65, 15))
    scenario = load_scenario("default", [*FE, f"hydraulics.bathymetry={grid}",
                                         "hydraulics.downstream_stage=103"])
    model = build_hydrodynamics(scenario.data)
    lb, rb = banks_of(scenario.data)
    gap, _ = bank_gap(model.mesh, lb, rb, step=5.0)
    assert 0.0 < gap < 2 * np.hypot(10, 5)  # the strip of the clipped cells


def test_a_bathymetry_grid_covering_half_the_channel_is_refused(tmp_path):
    grid = write_grid(tmp_path / "half.npz", np.linspace(-10, 610, 63), np.linspace(-5, 30, 8))
    scenario = load_scenario("default", [*FE, f"hydraulics.bathymetry={grid}",
                                         "hydraulics.downstream_stage=103"])
    with pytest.raises(ScenarioError, match="hydraulics.bathymetry = .*the grid does not "
                                            "cover the channel") as caught:
        build_hydrodynamics(scenario.data)
    assert "y -5...30" in str(caught.value)


def test_a_downstream_stage_below_the_bed_is_refused_before_the_run():
    scenario = load_scenario("default", [*FE, "hydraulics.bed_elevation=100",
                                         "hydraulics.downstream_stage=2.7"])  # a depth
    with pytest.raises(ScenarioError, match=r"hydraulics.downstream_stage = 2.7 m is not above "
                                            r"the bed at the outflow section \(100\.\.100 m\)"):
        build_hydrodynamics(scenario.data)


def test_an_outflow_stage_from_the_depth_is_said():
    scenario = load_scenario("default", [*FE, "hydraulics.bed_elevation=100",
                                         "hydraulics.depth=3"])
    with pytest.warns(UserWarning, match=r"downstream_stage is not set: the outflow stage is "
                                         r"the outflow bed 100 m \+ hydraulics.depth 3 m = 103 m"):
        model = build_hydrodynamics(scenario.data)
    np.testing.assert_allclose(model.eta, 103.0)


def test_a_failed_spin_up_names_the_key(monkeypatch):
    from riverice.hydro.fem import FiniteElementShallowWater, NegativeDepthError

    def dries(self, until):
        raise NegativeDepthError(7, 12.0, -0.1, 99.9, 100.0, (5.0, 6.0))

    monkeypatch.setattr(FiniteElementShallowWater, "run", dries)
    scenario = load_scenario("default", [*FE, "hydraulics.downstream_stage=3",
                                         "hydraulics.spin_up=600"])
    with pytest.raises(ScenarioError, match=r"hydraulics.spin_up = 600.0 s: the open-water "
                                            r"spin-up failed \(depth at node 7"):
        build_hydrodynamics(scenario.data)


def test_a_finite_element_key_under_the_prescribed_current_says_how_to_use_it():
    with pytest.warns(UserWarning, match=r"hydraulics.discharge = 600 has no effect with "
                                         r"methods.hydrodynamics = 'uniform' \(only "
                                         r"'finite-element' reads it: set methods.hydrodynamics "
                                         r"= 'finite-element' to use it\)"):
        load_scenario("default", ["hydraulics.discharge=600"])


def test_a_mesh_too_coarse_across_or_very_large_is_warned_about(monkeypatch):
    import riverice.hydro.generators as generators

    coarse = load_scenario("default", [*FE, "hydraulics.downstream_stage=3",
                                       "hydraulics.mesh_spacing=400"])  # 60 m wide
    with pytest.warns(UserWarning, match=r"mesh_spacing = 400.0 m is wider than the 60 m "
                                         r"channel: the mesh takes its least, 2 cells across"):
        build_hydrodynamics(coarse.data)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # 2 cells asked for (the 1-D backwater case): no word
        build_hydrodynamics(load_scenario("backwater").data)
    built = []
    monkeypatch.setattr(generators, "bank_mesh",
                        lambda *a, **k: built.append(a[2:4]) or (_ for _ in ()).throw(
                            ValueError("stop here")))
    fine = load_scenario("default", [*FE, "hydraulics.downstream_stage=3",
                                     "hydraulics.mesh_spacing=0.05"])
    with pytest.warns(UserWarning, match=r"a mesh of about 1.44e\+07 nodes \(12000 x 1200 "
                                         r"cells\).*about 45 GB"), \
            pytest.raises(ScenarioError, match="stop here"):
        build_hydrodynamics(fine.data)
    assert built == [(12000, 1200)]  # warned before it was built


def test_vertex_pairs_that_would_turn_a_cell_inside_out_fall_back_to_arclength():
    """Banks a Channel accepts, with as many vertices each, whose vertex pairs skew across
    each other (found by a review): meshed by arclength instead of refused."""
    left = [[0, 108.8], [104, 99.2], [193.5, 92.5], [1000, 95]]
    right = [[0, -1.8], [658, 2.2], [671, -2.8], [1000, -1.3]]
    mesh = bank_mesh(left, right, 100, 4)
    lb, rb = np.asarray(left, float), np.asarray(right, float)
    assert mesh.total_area() == pytest.approx(polygon_area(lb, rb), rel=1e-9)
    assert bank_gap(mesh, lb, rb, step=2.0)[0] < 1e-6
