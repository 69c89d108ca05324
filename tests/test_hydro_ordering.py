"""The reverse Cuthill-McKee numbering of :mod:`riverice.hydro.ordering`."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given
from hypothesis import strategies as st

from riverice.hydro.generators import rectangle_mesh
from riverice.hydro.ordering import pseudo_peripheral_node, reverse_cuthill_mckee


def _bandwidth(adjacency, order):
    a = sp.coo_matrix(adjacency)
    new = np.empty_like(order)
    new[order] = np.arange(order.size)
    return int(np.abs(new[a.row] - new[a.col]).max()) if a.nnz else 0


def _path(n, perm):
    """A path graph 0-1-...-(n-1) with its nodes relabelled by ``perm``."""
    i, j = perm[:-1], perm[1:]
    return sp.coo_matrix((np.ones(2 * (n - 1)), (np.r_[i, j], np.r_[j, i])), shape=(n, n))


def test_a_shuffled_path_gets_bandwidth_one_from_one_of_its_ends():
    perm = np.random.default_rng(1).permutation(30)
    a = _path(30, perm).tocsr()
    order = reverse_cuthill_mckee(a)
    assert _bandwidth(a, order) == 1
    assert order[-1] in (perm[0], perm[-1])  # started (then reversed) from an end
    degree = np.diff(a.indptr)
    assert pseudo_peripheral_node(a, np.arange(30), degree) in (perm[0], perm[-1])


def test_components_are_numbered_one_after_the_other():
    a = sp.block_diag([_path(5, np.arange(5)), _path(4, np.arange(4)), sp.csr_matrix((1, 1))])
    order = reverse_cuthill_mckee(a)
    np.testing.assert_array_equal(np.sort(order), np.arange(10))
    assert _bandwidth(a, order) == 1
    position = np.empty(10, dtype=int)
    position[order] = np.arange(10)
    for comp in (range(0, 5), range(5, 9)):  # each component is a contiguous block
        p = np.sort(position[list(comp)])
        assert p[-1] - p[0] == len(comp) - 1


@given(na=st.integers(2, 30), nc=st.integers(1, 8), seed=st.integers(0, 2**31 - 1))
def test_a_shuffled_strip_mesh_is_numbered_across_its_short_side(na, nc, seed):
    """A structured strip: the numbering's bandwidth is within twice the generator's."""
    mesh = rectangle_mesh(10.0 * max(na, nc), 10.0 * min(na, nc), max(na, nc), min(na, nc))
    perm = np.random.default_rng(seed).permutation(mesh.n_nodes)
    shuffled, _ = mesh.renumbered(perm)
    renumbered, order = shuffled.renumbered()
    np.testing.assert_array_equal(np.sort(order), np.arange(mesh.n_nodes))
    assert renumbered.bandwidth() <= 2 * mesh.bandwidth()


def test_the_numbering_does_not_depend_on_the_input_labels_beyond_ties():
    """Relabelling the nodes relabels the order when no two candidates tie (a path)."""
    rng = np.random.default_rng(4)
    perm = rng.permutation(12)
    relabel = rng.permutation(12)
    a = _path(12, perm)
    b = _path(12, relabel[perm])
    oa, ob = reverse_cuthill_mckee(a), reverse_cuthill_mckee(b)
    assert np.array_equal(relabel[oa], ob) or np.array_equal(relabel[oa], ob[::-1])


@pytest.mark.parametrize("n", [0, 1])
def test_empty_and_single_node_graphs(n):
    np.testing.assert_array_equal(reverse_cuthill_mckee(sp.csr_matrix((n, n))), np.arange(n))
