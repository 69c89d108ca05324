"""Meshes, generators and finite-element operators of the hydrodynamic model."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from riverice.geometry.polyline import Polyline
from riverice.hydro.generators import bathymetry_mesh, channel_mesh, rectangle_mesh
from riverice.hydro.mesh import TriangleMesh, refine_uniform
from riverice.hydro.operators import MeshOperators


def test_rectangle_mesh_geometry_and_tags():
    mesh = rectangle_mesh(30.0, 6.0, 10, 3)
    assert mesh.n_nodes == 11 * 4 and mesh.n_triangles == 60
    assert np.all(mesh.area > 0)
    assert mesh.total_area() == pytest.approx(180.0)
    assert mesh.nodal_area.sum() == pytest.approx(180.0)
    assert mesh.boundary_node_length("inflow").sum() == pytest.approx(6.0)
    assert mesh.boundary_node_length("outflow").sum() == pytest.approx(6.0)
    assert mesh.boundary_node_length("wall").sum() == pytest.approx(60.0)
    # outward normals: inflow points to -x, outflow to +x
    assert np.allclose(mesh.edge_normal[mesh.edge_tags == "inflow"], [-1.0, 0.0])
    assert np.allclose(mesh.edge_normal[mesh.edge_tags == "outflow"], [1.0, 0.0])
    closed = rectangle_mesh(30.0, 6.0, 10, 3, closed=True)
    assert set(closed.edge_tags) == {"wall"}


@given(
    length=st.floats(1.0, 1e4),
    width=st.floats(0.5, 1e3),
    na=st.integers(1, 12),
    nc=st.integers(1, 6),
)
def test_rectangle_area_and_perimeter(length, width, na, nc):
    mesh = rectangle_mesh(length, width, na, nc)
    assert mesh.total_area() == pytest.approx(length * width, rel=1e-12)
    assert mesh.edge_length.sum() == pytest.approx(2 * (length + width), rel=1e-12)
    assert np.all(mesh.area > 0)


def test_renumbered_mesh_is_the_same_mesh_and_rcm_restores_a_banded_numbering():
    mesh = rectangle_mesh(400.0, 60.0, 40, 6, bed=lambda x, y: 1e-3 * x + 0.01 * y)
    assert mesh.bandwidth() == 8  # the generator's numbering: one column of 7 nodes + 1
    perm = np.random.default_rng(0).permutation(mesh.n_nodes)
    shuffled, order = mesh.renumbered(perm)
    np.testing.assert_array_equal(order, perm)
    assert shuffled.bandwidth() > 10 * mesh.bandwidth()
    rcm, order2 = shuffled.renumbered()
    assert rcm.bandwidth() <= 2 * mesh.bandwidth()  # measured: 12 (random: hundreds)
    for new, old_index in ((shuffled, perm), (rcm, perm[order2])):
        np.testing.assert_array_equal(new.nodes, mesh.nodes[old_index])
        np.testing.assert_array_equal(new.bed, mesh.bed[old_index])
        np.testing.assert_allclose(np.sort(new.area), np.sort(mesh.area), rtol=1e-14)
        for tag in ("inflow", "outflow", "wall"):
            assert set(old_index[new.nodes_tagged(tag)]) == set(mesh.nodes_tagged(tag))
    with pytest.raises(ValueError, match="permutation"):
        mesh.renumbered(np.zeros(mesh.n_nodes, dtype=int))


def test_inverted_and_degenerate_triangles_are_errors():
    nodes = [[0, 0], [1, 0], [0, 1], [1, 1]]
    with pytest.raises(ValueError, match="inverted"):
        TriangleMesh(nodes, [[0, 1, 2], [1, 2, 3]])  # second is clockwise
    with pytest.raises(ValueError, match="degenerate"):
        TriangleMesh([[0, 0], [1, 0], [2, 0]], [[0, 1, 2]])
    with pytest.raises(ValueError, match="outside"):
        TriangleMesh(nodes, [[0, 1, 7]])
    with pytest.raises(ValueError, match="not one of"):
        TriangleMesh(nodes, [[0, 1, 2], [1, 3, 2]], boundary_tags={"weir": [[0, 1]]})
    with pytest.raises(ValueError, match="not a boundary edge"):
        TriangleMesh(nodes, [[0, 1, 2], [1, 3, 2]], boundary_tags={"inflow": [[1, 2]]})


def test_refine_uniform_keeps_area_tags_and_linear_bed():
    mesh = rectangle_mesh(10.0, 4.0, 5, 2, bed=lambda x, y: 0.1 * x + 0.2 * y)
    fine = refine_uniform(mesh)
    assert fine.n_triangles == 4 * mesh.n_triangles
    assert fine.total_area() == pytest.approx(mesh.total_area())
    for tag in ("inflow", "outflow", "wall"):
        assert fine.boundary_node_length(tag).sum() == pytest.approx(
            mesh.boundary_node_length(tag).sum()
        )
    x, y = fine.nodes.T
    assert np.allclose(fine.bed, 0.1 * x + 0.2 * y)


def test_channel_mesh_follows_a_curved_centreline():
    radius, width = 500.0, 40.0

    def arc(u):
        a = 0.5 * np.pi * u
        return np.column_stack([radius * np.sin(a), radius * (1 - np.cos(a))])

    mesh = channel_mesh(arc, width, 40, 4, bed=lambda s, n: -0.001 * s)
    length = 0.5 * np.pi * radius
    # an annular sector has area width x centreline length
    assert mesh.total_area() == pytest.approx(width * length, rel=2e-3)
    assert mesh.boundary_node_length("inflow").sum() == pytest.approx(width, rel=1e-9)
    assert np.all(mesh.area > 0)
    assert mesh.bed.min() == pytest.approx(-0.001 * length, rel=1e-3)
    finer = channel_mesh(arc, width, 40, 4, refine=1)
    assert finer.n_triangles == 4 * mesh.n_triangles
    # a polyline centreline works too
    poly = channel_mesh(Polyline([[0, 0], [100, 0], [200, 50]]), 20.0, 20, 2)
    assert np.all(poly.area > 0)
    with pytest.raises(ValueError, match="width"):
        channel_mesh(arc, lambda s: np.where(s > 100, -1.0, 10.0), 10, 2)
    with pytest.raises(ValueError, match="inverted"):  # half-width beyond the radius
        channel_mesh(arc, 1500.0, 20, 4)


def test_bathymetry_mesh_clips_to_banks():
    x = np.linspace(0, 100, 51)
    y = np.linspace(-30, 30, 31)
    z = -np.abs(y)[None, :] * 0.1 + 0.0 * x[:, None]
    left = [[0, 20], [100, 20]]
    right = [[0, -20], [100, -20]]
    mesh = bathymetry_mesh(x, y, z, left, right)
    assert np.all(np.abs(mesh.nodes[:, 1]) <= 20 + 1e-9)
    assert set(mesh.edge_tags) == {"inflow", "outflow", "wall"}
    assert np.all(mesh.nodes[mesh.nodes_tagged("inflow"), 0] < 5)
    assert np.all(mesh.nodes[mesh.nodes_tagged("outflow"), 0] > 95)
    assert np.allclose(mesh.bed, -0.1 * np.abs(mesh.nodes[:, 1]))
    with pytest.raises(ValueError, match="shape"):
        bathymetry_mesh(x, y, z.T, left, right)


def test_operators_are_exact_for_linear_fields():
    mesh = refine_uniform(channel_mesh([[0, 0], [50, 10], [120, 0]], 15.0, 12, 3))
    ops = MeshOperators(mesh)
    x, y = mesh.nodes.T
    f = 2.0 * x - 3.0 * y + 1.0
    n = mesh.n_nodes
    g = ops.nodal_grad @ f
    assert np.allclose(g[:n], 2.0) and np.allclose(g[n:], -3.0)
    assert np.allclose(ops.fluctuation(f), 0.0, atol=1e-12)
    assert np.allclose(ops.diffuse(np.ones(n), np.ones(mesh.n_triangles)), 0.0, atol=1e-12)


def test_lumped_divergence_integrates_to_the_boundary_flux():
    mesh = rectangle_mesh(10.0, 5.0, 8, 4)
    ops = MeshOperators(mesh)
    x, y = mesh.nodes.T
    qx, qy = x**2 + y, np.sin(x) * y
    div = ops.nodal_grad_x @ qx + ops.nodal_grad_y @ qy
    e = mesh.boundary_edges
    qn = lambda k: qx[e[:, k]] * mesh.edge_normal[:, 0] + qy[e[:, k]] * mesh.edge_normal[:, 1]  # noqa: E731
    flux = np.sum(0.5 * (qn(0) + qn(1)) * mesh.edge_length)
    assert mesh.nodal_area @ div == pytest.approx(flux, rel=1e-12)


def test_checkerboard_is_invisible_to_the_nodal_gradient_but_damped():
    """The P1-P1 spurious mode exists (so the stabilisation is needed) and is diffused."""
    mesh = rectangle_mesh(10.0, 10.0, 10, 10)
    ops = MeshOperators(mesh)
    i, j = np.divmod(np.arange(mesh.n_nodes), 11)
    chk = (-1.0) ** (i + j)
    n = mesh.n_nodes
    interior = np.flatnonzero((i > 0) & (i < 10) & (j > 0) & (j < 10))
    g = ops.nodal_grad @ chk
    assert np.allclose(g[:n][interior], 0.0, atol=1e-12)
    rate = ops.diffuse(chk, np.ones(mesh.n_triangles), fluctuation=True)
    assert np.all(rate[interior] * chk[interior] < 0)  # pulls every node back


def test_mesh_file_round_trip(tmp_path):
    pytest.importorskip("meshio")
    from riverice.hydro.mesh_io import read_mesh, write_mesh

    mesh = channel_mesh([[0, 0], [50, 10], [120, 0]], 15.0, 12, 3, bed=lambda s, n: -1e-3 * s)
    back = read_mesh(write_mesh(mesh, tmp_path / "reach.vtu"))
    assert np.allclose(back.nodes, mesh.nodes) and np.array_equal(back.triangles, mesh.triangles)
    assert np.allclose(back.bed, mesh.bed)
    for tag in ("inflow", "outflow", "wall"):
        assert np.array_equal(back.nodes_tagged(tag), mesh.nodes_tagged(tag))


def test_float_indices_coincident_nodes_and_bed_shape_are_named():
    nodes = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match=r"triangles must hold integer node indices"):
        TriangleMesh(nodes, [[0, 1.7, 2.2], [1, 3, 2]])
    with pytest.raises(ValueError, match=r"bed has shape \(3,\); allowed: a scalar or \(4,\)"):
        TriangleMesh(nodes, [[0, 1, 2], [1, 3, 2]], bed=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"nodes 3 and 4 are both at \[1.0, 1.0\] m"):
        TriangleMesh(np.vstack([nodes, [[1.0, 1.0]]]), [[0, 1, 2], [1, 3, 2], [1, 4, 2]])
    # whole-number floats are indices all the same
    assert TriangleMesh(nodes, np.array([[0, 1, 2], [1, 3, 2]], float)).n_triangles == 2
