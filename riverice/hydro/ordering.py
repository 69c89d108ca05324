"""Reverse Cuthill-McKee numbering of a mesh's nodes, started from a pseudo-peripheral node.

A banded node numbering keeps the finite-element step's gathers local in
memory (:meth:`riverice.hydro.mesh.TriangleMesh.renumbered`). The Cuthill-McKee
order (Cuthill & McKee 1969) numbers the nodes breadth first, each node's
unnumbered neighbours in increasing degree; reversed, it gives the same
bandwidth and a smaller profile. How banded the result is depends on the
start: from a node at one end of the graph's longest extent the levels are
narrow. The start here is the pseudo-peripheral node of George & Liu (1979):
from a node of least degree, breadth-first levels are built, a node of least
degree in the last level taken as the new start, and this repeated while the
number of levels grows.

``scipy.sparse.csgraph.reverse_cuthill_mckee`` starts from a node of least
degree instead, and its result moved with scipy's version (the bandwidth of
the renumbered 41 x 7 test mesh: 21 up to scipy 1.16, 27 with 1.17); this
module's is defined by the algorithm above and the tie rule below.

Each level is numbered at once (numpy, no per-node Python loop): a node of the
next level follows the earliest-numbered of its neighbours in the current level,
and nodes behind the same neighbour go in increasing degree, then index. That
is the Cuthill-McKee queue order.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, shortest_path


def _levels(adjacency: sp.csr_matrix, start: int) -> np.ndarray:
    """Breadth-first level (hops) of each node of ``start``'s component (-1: others)."""
    hops = shortest_path(adjacency, method="D", directed=False, unweighted=True,
                         indices=start)
    return np.where(np.isfinite(hops), hops, -1).astype(np.int64)


def pseudo_peripheral_node(adjacency: sp.csr_matrix, nodes: np.ndarray,
                           degree: np.ndarray) -> int:
    """A node at one end of the longest extent of the component ``nodes`` (George & Liu).

    Parameters
    ----------
    adjacency : scipy.sparse.csr_matrix
        Symmetric node adjacency.
    nodes : ndarray of int
        The nodes of one connected component.
    degree : ndarray of int
        Degree of every node.

    Returns
    -------
    int
    """
    start = int(nodes[np.lexsort((nodes, degree[nodes]))[0]])
    level = _levels(adjacency, start)
    depth = level.max()
    while True:
        last = np.flatnonzero(level == depth)
        candidate = int(last[np.lexsort((last, degree[last]))[0]])
        new_level = _levels(adjacency, candidate)
        if new_level.max() <= depth:
            return start
        start, level, depth = candidate, new_level, new_level.max()


def reverse_cuthill_mckee(adjacency: sp.spmatrix) -> np.ndarray:
    """The reverse Cuthill-McKee order of a symmetric adjacency (module docstring).

    Parameters
    ----------
    adjacency : scipy.sparse matrix, (n, n)
        Symmetric pattern of the node adjacency (values and diagonal ignored).

    Returns
    -------
    ndarray of int, (n,)
        ``order[k]`` is the node numbered k. Components are numbered one after
        the other, each from its own pseudo-peripheral node.
    """
    a = sp.csr_matrix(adjacency, copy=True)
    a.setdiag(0)
    a.eliminate_zeros()
    a = (a + a.T).tocsr()  # symmetric pattern whatever the input
    n = a.shape[0]
    degree = np.diff(a.indptr).astype(np.int64)
    _, component = connected_components(a, directed=False)
    position = np.full(n, -1, dtype=np.int64)  # Cuthill-McKee number of each node
    count = 0
    # components in the order of their smallest node, for a reproducible numbering
    first = np.full(component.max() + 1 if n else 0, n, dtype=np.int64)
    np.minimum.at(first, component, np.arange(n))
    for c in np.argsort(first, kind="stable"):
        nodes = np.flatnonzero(component == c)
        start = pseudo_peripheral_node(a, nodes, degree)
        position[start] = count
        count += 1
        front = np.array([start], dtype=np.int64)
        while front.size:
            # edges from the current level (in its numbering order) to unnumbered nodes
            lo, hi = a.indptr[front], a.indptr[front + 1]
            sizes = hi - lo
            parent = np.repeat(front, sizes)
            offsets = np.repeat(lo - np.cumsum(sizes) + sizes, sizes)
            child = a.indices[np.arange(sizes.sum()) + offsets].astype(np.int64)
            fresh = position[child] < 0
            parent, child = parent[fresh], child[fresh]
            if child.size == 0:
                break
            # each new node follows its earliest-numbered parent
            key = np.full(n, np.iinfo(np.int64).max, dtype=np.int64)
            np.minimum.at(key, child, position[parent])
            new = np.unique(child)
            new = new[np.lexsort((new, degree[new], key[new]))]
            position[new] = count + np.arange(new.size)
            count += new.size
            front = new
    order = np.empty(n, dtype=np.int64)
    order[position] = np.arange(n)
    return order[::-1].copy()
