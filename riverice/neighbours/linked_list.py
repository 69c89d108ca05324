"""Linked-list cells (Hockney & Eastwood): head/next chains over a uniform grid.

The grid's cells are at least as wide as the largest search radius, so every
pair lies in one cell or in two adjacent ones. The chains are built as in
Hockney & Eastwood (``head[cell]`` is the last parcel put in the cell,
``next[p]`` the parcel put before ``p``), then walked once, cell by cell, to lay
the parcels out contiguously (a counting sort by cell). The pair loops then
read contiguous memory: with cells numbered row by row, the "half stencil" of
a parcel — the rest of its own cell and the cell to the right, then the three
cells of the row above — is two contiguous ranges, and each pair is emitted
once, by the parcel that comes first.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from riverice.neighbours._pairtest import (
    DEFAULT_PAIRS_PER_PARCEL,
    run_search_pass,
    safe_cell_size,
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


def grid_shape(extent: np.ndarray, max_radius: float, n: int,
               max_cells_per_parcel: float = 4.0) -> tuple[float, int, int]:
    """Cell size, m, and cell counts (ncx, ncy) of the search grid.

    The cell size is the largest radius (plus a rounding margin); when that
    would give more than ``max_cells_per_parcel * n`` cells (a sparse set
    spread far apart), the cells are widened, which keeps the search correct
    and the memory O(n).
    """
    size = safe_cell_size(max_radius, float(extent.max()))
    limit = max(max_cells_per_parcel * n, 16.0)
    while True:
        ncx = int(extent[0] / size) + 1
        ncy = int(extent[1] / size) + 1
        if ncx * ncy <= limit:
            return size, ncx, ncy
        size *= max(math.sqrt(ncx * ncy / limit), 1.01)


@njit(cache=True)
def cell_index(x: float, y: float, size: float, ncx: int, ncy: int) -> int:
    """Row-major index of the cell holding (x, y) (shifted coordinates, m)."""
    cx = min(int(x / size), ncx - 1)
    cy = min(int(y / size), ncy - 1)
    return cy * ncx + cx


@njit(cache=True)
def build_chains(pos: np.ndarray, size: float, ncx: int, ncy: int):
    """Hockney & Eastwood chains over the positions ``pos`` (n, 2): returns (head, next, cell).

    ``head[c]`` is the first parcel of cell ``c``'s chain (-1 if empty),
    ``next[p]`` the parcel after ``p`` in its chain (-1 at the end), and
    ``cell[p]`` the cell of parcel ``p``.
    """
    n = pos.shape[0]
    head = np.full(ncx * ncy, -1, dtype=np.int64)
    nxt = np.empty(n, dtype=np.int64)
    cell = np.empty(n, dtype=np.int64)
    for p in range(n):
        c = cell_index(pos[p, 0], pos[p, 1], size, ncx, ncy)
        cell[p] = c
        nxt[p] = head[c]
        head[c] = p
    return head, nxt, cell


@njit(cache=True)
def walk_chains(head: np.ndarray, nxt: np.ndarray):
    """Walk every chain in cell order: returns (order, cell_start).

    ``order[k]`` is the parcel at sorted position ``k``; cell ``c`` holds the
    sorted positions ``cell_start[c] .. cell_start[c + 1] - 1``.
    """
    ncell = head.shape[0]
    order = np.empty(nxt.shape[0], dtype=np.int64)
    cell_start = np.empty(ncell + 1, dtype=np.int64)
    m = 0
    for c in range(ncell):
        cell_start[c] = m
        p = head[c]
        while p != -1:
            order[m] = p
            m += 1
            p = nxt[p]
    cell_start[ncell] = m
    return order, cell_start


@njit(cache=True)
def gather_in_cell_order(order, pos, r, cell):
    """``pos[order, 0], pos[order, 1], r[order], cell[order]`` in one loop."""
    n = order.shape[0]
    xs = np.empty(n)
    ys = np.empty(n)
    rs = np.empty(n)
    cs = np.empty(n, dtype=np.int64)
    for k in range(n):
        p = order[k]
        xs[k] = pos[p, 0]
        ys[k] = pos[p, 1]
        rs[k] = r[p]
        cs[k] = cell[p]
    return xs, ys, rs, cs


@njit(cache=True)
def cell_pass(x, y, r, order, cell, cell_start, ncx, ncy, square, out_i, out_j):
    """Visit the half stencil of every parcel; write pairs while they fit.

    Arrays are in sorted (cell) order; pairs are written as original indices
    into ``out_i/out_j`` as long as there is room. Returns the number of
    pairs found (possibly more than were written; see ``run_search_pass``).
    """
    n = x.shape[0]
    cap = out_i.shape[0]
    k = 0
    for a in range(n):
        c = cell[a]
        cy = c // ncx
        cx = c - cy * ncx
        # Own row: the rest of the own cell, then the cell to the right.
        hi = cell_start[cy * ncx + min(cx + 1, ncx - 1) + 1]
        for b in range(a + 1, hi):
            if in_window(x[b] - x[a], y[b] - y[a], r[a], r[b], square):
                if k < cap:
                    emit(out_i, out_j, k, order[a], order[b])
                k += 1
        # Row above: three adjacent cells, one contiguous range.
        if cy + 1 < ncy:
            row = (cy + 1) * ncx
            lo = cell_start[row + max(cx - 1, 0)]
            hi = cell_start[row + min(cx + 1, ncx - 1) + 1]
            for b in range(lo, hi):
                if in_window(x[b] - x[a], y[b] - y[a], r[a], r[b], square):
                    if k < cap:
                        emit(out_i, out_j, k, order[a], order[b])
                    k += 1
    return k


@NEIGHBOUR_SEARCHES.register("linked-list")
class LinkedListSearch(NeighbourSearch):
    """Linked-list cell search (Hockney & Eastwood), cells sized by the largest radius.

    Cost O(n) for a bounded density; memory O(n) (at most four cells per
    parcel, see :func:`grid_shape`). Runs on one thread (numba ``parallel``
    was measured not to pay on the shared two-core machine).

    Notes
    -----
    The search object remembers how many pairs per parcel its last call found
    and sizes the next call's output buffers from it (one compiled pass when
    the guess is large enough, two when not). This changes the speed only,
    never the pairs.
    """

    #: Pairs per parcel found by the last search: sizes the next output buffers.
    _pairs_per_parcel: float = DEFAULT_PAIRS_PER_PARCEL

    def __repr__(self) -> str:
        return "LinkedListSearch()"

    def pairs(
        self, positions: np.ndarray, radius: float | np.ndarray, window: str = "circle"
    ) -> Pairs:
        """Every unordered pair once (see :class:`NeighbourSearch`); positions, radius in m."""
        s = validate_search_input(positions, radius, window)
        if s.n < 2:
            return empty_pairs()
        size, ncx, ncy = grid_shape(s.positions.max(axis=0), s.max_radius, s.n)
        head, nxt, cell = build_chains(s.positions, size, ncx, ncy)
        order, cell_start = walk_chains(head, nxt)
        xs, ys, rs, cs = gather_in_cell_order(order, s.positions, s.radius, cell)
        i, j = run_search_pass(
            cell_pass,
            s.n,
            self._pairs_per_parcel,
            xs,
            ys,
            rs,
            order,
            cs,
            cell_start,
            ncx,
            ncy,
            s.square,
        )
        self._pairs_per_parcel = i.size / s.n
        return Pairs(i, j)
