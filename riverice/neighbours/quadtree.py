"""A bucket quadtree on tight bounding boxes, stored in flat (numba-friendly) arrays.

Each node covers a contiguous range of the parcels laid out in tree order and
stores the tight bounding box of its parcels and their largest radius. A node
with more than ``leaf_size`` parcels is split at the centre of its bounding box
into up to four children (empty quadrants get no node). Because the box is
tight, every split separates at least two parcels, so there are at most
2n - 1 nodes; parcels that cannot be separated (duplicates) stay in one leaf.

The search walks the tree once per leaf L: a node is skipped when the gap
between its box and L's box is at least max(largest radius in L, largest
radius in the node) (the variable-radius bound), or when all its parcels come
before L's in tree order (each pair is emitted once, by the earlier parcel).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from riverice.neighbours._pairtest import (
    DEFAULT_PAIRS_PER_PARCEL,
    run_search_pass,
)
from riverice.neighbours.base import (
    NEIGHBOUR_SEARCHES,
    NeighbourSearch,
    Pairs,
    empty_pairs,
    validate_search_input,
)


# Kept in this module (not imported) so that numba's cache, which tracks only
# this file, recompiles the kernels below when the pair rule changes.
@njit(cache=True, inline="always")
def in_window(dx: float, dy: float, r_a: float, r_b: float, square: bool) -> bool:
    """True when parcels a, b at offset (dx, dy), m, are neighbours.

    The contract's pair rule: with R = max(r_a, r_b), a circle pair has
    dx² + dy² < R², a square pair (the paper's window, §3.4) has |dx| < R and
    |dy| < R.
    """
    r = r_a if r_a > r_b else r_b
    if square:
        return abs(dx) < r and abs(dy) < r
    return dx * dx + dy * dy < r * r


@njit(cache=True, inline="always")
def emit(out_i: np.ndarray, out_j: np.ndarray, k: int, i: int, j: int) -> None:
    """Write pair (i, j) at slot ``k`` with the smaller index first."""
    if i < j:
        out_i[k] = i
        out_j[k] = j
    else:
        out_i[k] = j
        out_j[k] = i


@njit(cache=True)
def _fit_node(x, y, r, perm, lo, hi, box, rmax, node):
    """Store the tight box and largest radius of perm[lo:hi] as ``node``'s."""
    p = perm[lo]
    x0 = x1 = x[p]
    y0 = y1 = y[p]
    rm = r[p]
    for k in range(lo + 1, hi):
        p = perm[k]
        x0 = min(x0, x[p])
        x1 = max(x1, x[p])
        y0 = min(y0, y[p])
        y1 = max(y1, y[p])
        rm = max(rm, r[p])
    box[node, 0] = x0
    box[node, 1] = x1
    box[node, 2] = y0
    box[node, 3] = y1
    rmax[node] = rm


@njit(cache=True)
def build_quadtree(x: np.ndarray, y: np.ndarray, r: np.ndarray, leaf_size: int):
    """Build the tree breadth first.

    Returns
    -------
    perm : ndarray of int64, shape (n,)
        Tree order: node k covers parcels ``perm[start[k]:stop[k]]``.
    start, stop : ndarray of int64, shape (nodes,)
    child : ndarray of int64, shape (nodes, 4)
        Child node indices (-1 for none); a leaf has none.
    box : ndarray, shape (nodes, 4)
        Tight box (xmin, xmax, ymin, ymax), m.
    rmax : ndarray, shape (nodes,)
        Largest radius in the node, m.
    depth : int
        Depth of the deepest node (root = 0).
    """
    n = x.shape[0]
    cap = 2 * n
    perm = np.arange(n, dtype=np.int64)
    tmp = np.empty(n, dtype=np.int64)
    quad = np.empty(n, dtype=np.int64)
    start = np.empty(cap, dtype=np.int64)
    stop = np.empty(cap, dtype=np.int64)
    level = np.zeros(cap, dtype=np.int64)
    child = np.full((cap, 4), -1, dtype=np.int64)
    box = np.empty((cap, 4))
    rmax = np.empty(cap)
    start[0] = 0
    stop[0] = n
    _fit_node(x, y, r, perm, 0, n, box, rmax, 0)
    nodes = 1
    depth = 0
    k = 0
    while k < nodes:
        lo = start[k]
        hi = stop[k]
        if hi - lo > leaf_size:
            mx = 0.5 * (box[k, 0] + box[k, 1])
            my = 0.5 * (box[k, 2] + box[k, 3])
            count = np.zeros(4, dtype=np.int64)
            for m in range(lo, hi):
                p = perm[m]
                q = (1 if x[p] >= mx else 0) + (2 if y[p] >= my else 0)
                quad[m] = q
                count[q] += 1
            if count.max() < hi - lo:  # the split separates something
                first = np.empty(4, dtype=np.int64)
                first[0] = lo
                for q in range(1, 4):
                    first[q] = first[q - 1] + count[q - 1]
                fill = first.copy()
                for m in range(lo, hi):
                    q = quad[m]
                    tmp[fill[q]] = perm[m]
                    fill[q] += 1
                for m in range(lo, hi):
                    perm[m] = tmp[m]
                for q in range(4):
                    if count[q] > 0:
                        c = nodes
                        nodes += 1
                        start[c] = first[q]
                        stop[c] = first[q] + count[q]
                        level[c] = level[k] + 1
                        depth = max(depth, level[c])
                        child[k, q] = c
                        _fit_node(x, y, r, perm, start[c], stop[c], box, rmax, c)
        k += 1
    return perm, start[:nodes], stop[:nodes], child[:nodes], box[:nodes], rmax[:nodes], depth


@njit(cache=True, inline="always")
def _boxes_apart(box, a: int, b: int, reach: float, square: bool) -> bool:
    """True when no point of box a is within ``reach`` of a point of box b."""
    gx = max(box[b, 0] - box[a, 1], box[a, 0] - box[b, 1], 0.0)
    gy = max(box[b, 2] - box[a, 3], box[a, 2] - box[b, 3], 0.0)
    if square:
        return gx >= reach or gy >= reach
    return gx * gx + gy * gy >= reach * reach


@njit(cache=True)
def tree_pass(
    x, y, r, order, start, stop, child, box, rmax, leaves, depth, square,
    out_i, out_j,
):  # fmt: skip
    """Walk the tree from every leaf; write pairs while they fit.

    Arrays x, y, r, order are in tree order; pairs are written as original
    indices. Returns the number of pairs found (see ``run_search_pass``).
    """
    cap = out_i.shape[0]
    k = 0
    stack = np.empty(3 * depth + 4, dtype=np.int64)
    for t in range(leaves.shape[0]):
        leaf = leaves[t]
        stack[0] = 0
        top = 1
        while top > 0:
            top -= 1
            node = stack[top]
            if stop[node] <= start[leaf] + 1:
                continue  # every partner would come before the leaf's parcels
            reach = max(rmax[leaf], rmax[node])
            if _boxes_apart(box, leaf, node, reach, square):
                continue
            if (
                child[node, 0] == -1
                and child[node, 1] == -1
                and (child[node, 2] == -1 and child[node, 3] == -1)
            ):
                for a in range(start[leaf], stop[leaf]):
                    for b in range(max(start[node], a + 1), stop[node]):
                        if in_window(x[b] - x[a], y[b] - y[a], r[a], r[b], square):
                            if k < cap:
                                emit(out_i, out_j, k, order[a], order[b])
                            k += 1
            else:
                for q in range(4):
                    c = child[node, q]
                    if c != -1:
                        stack[top] = c
                        top += 1
    return k


@njit(cache=True)
def leaf_nodes(child: np.ndarray) -> np.ndarray:
    """Indices of the nodes without children."""
    n = child.shape[0]
    is_leaf = np.empty(n, dtype=np.bool_)
    for k in range(n):
        is_leaf[k] = (child[k, 0] == -1) and (child[k, 1] == -1)
        is_leaf[k] = is_leaf[k] and (child[k, 2] == -1) and (child[k, 3] == -1)
    return np.nonzero(is_leaf)[0]


@NEIGHBOUR_SEARCHES.register("quadtree")
class QuadtreeSearch(NeighbourSearch):
    """Quadtree search (our own tree; see the module docstring).

    Parameters
    ----------
    leaf_size : int
        Largest number of parcels in a leaf that can still be split.

    Notes
    -----
    The search object remembers how many pairs per parcel its last call found
    and sizes the next call's output buffers from it (one compiled pass when
    the guess is large enough, two when not). This changes the speed only,
    never the pairs.
    """

    #: Pairs per parcel found by the last search: sizes the next output buffers.
    _pairs_per_parcel: float = DEFAULT_PAIRS_PER_PARCEL

    def __init__(self, leaf_size: int = 12) -> None:
        if isinstance(leaf_size, bool) or int(leaf_size) != leaf_size or leaf_size < 1:
            raise ValueError(f"leaf_size = {leaf_size!r}; must be an integer >= 1")
        self.leaf_size = int(leaf_size)

    def __repr__(self) -> str:
        return f"QuadtreeSearch(leaf_size={self.leaf_size})"

    def pairs(
        self, positions: np.ndarray, radius: float | np.ndarray, window: str = "circle"
    ) -> Pairs:
        """Every unordered pair once (see :class:`NeighbourSearch`); positions, radius in m."""
        s = validate_search_input(positions, radius, window)
        if s.n < 2:
            return empty_pairs()
        x = np.ascontiguousarray(s.positions[:, 0])
        y = np.ascontiguousarray(s.positions[:, 1])
        perm, start, stop, child, box, rmax, depth = build_quadtree(x, y, s.radius, self.leaf_size)
        leaves = leaf_nodes(child)
        i, j = run_search_pass(
            tree_pass, s.n, self._pairs_per_parcel,
            x[perm], y[perm], s.radius[perm], perm,
            start, stop, child, box, rmax, leaves, depth, s.square,
        )  # fmt: skip
        self._pairs_per_parcel = i.size / s.n
        return Pairs(i, j)
