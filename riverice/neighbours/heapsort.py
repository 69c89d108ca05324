"""The sorted list of §3.5: a heap sort keyed on x, an x window per parcel, the y test.

Shen, Su & Liu (2000, §3.5) sort the parcels with HeapSort using x as the
key, which "permits a variable search area": each parcel looks along the
sorted list only as far in x as its own window reaches.

Two layouts are offered (``strips``):

``strips=False`` — the paper's list as written. After the x sort, parcel k
    scans forward while ``x_b - x_k < W_k`` with the per-parcel window
    ``W_k = max(radius_k, max radius of the parcels after k)`` (which covers
    every partner b with ``max(radius_k, radius_b)`` above the x gap), and
    applies the y test to each candidate. Cost O(n log n) for the sort plus
    O(n × parcels in an x window): ideal for the paper's long narrow
    channels, but O(n^1.5) for a square domain.

``strips=True`` (default) — the same x-sorted list is cut where
    ``floor(x / w)`` changes (strips of width w ≥ the largest radius), and
    each strip is heap sorted on y. A parcel then finds its partners in its
    own strip and the next one by a y window ``max(radius_k, largest radius
    in that strip)``; the lower end of the window in the next strip is a
    pointer that only moves forward, since a strip's parcels come in
    ascending y. The x and y tests follow. This keeps the sorted list and its
    variable window but costs O(n log n) in any domain shape.
"""

from __future__ import annotations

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
    SearchInput,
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
def sift_down(keys: np.ndarray, items: np.ndarray, lo: int, root: int, size: int) -> None:
    """Restore the max-heap below ``root`` of the heap ``keys[lo:lo+size]``.

    ``items`` is permuted along with ``keys``.
    """
    while True:
        child = 2 * root + 1
        if child >= size:
            return
        if child + 1 < size and keys[lo + child + 1] > keys[lo + child]:
            child += 1
        if keys[lo + child] > keys[lo + root]:
            a, b = lo + root, lo + child
            keys[a], keys[b] = keys[b], keys[a]
            items[a], items[b] = items[b], items[a]
            root = child
        else:
            return


@njit(cache=True)
def heapsort_segment(keys: np.ndarray, items: np.ndarray, lo: int, hi: int) -> None:
    """Heap sort ``keys[lo:hi]`` ascending in place, permuting ``items`` alike.

    Builds a max-heap bottom-up, then repeatedly moves the root (largest key)
    to the end of the shrinking heap: O(m log m) for m = hi - lo, in place,
    not stable (equal keys may come out in any order).
    """
    size = hi - lo
    for root in range(size // 2 - 1, -1, -1):
        sift_down(keys, items, lo, root, size)
    for end in range(size - 1, 0, -1):
        keys[lo], keys[lo + end] = keys[lo + end], keys[lo]
        items[lo], items[lo + end] = items[lo + end], items[lo]
        sift_down(keys, items, lo, 0, end)


@njit(cache=True)
def heapsort_order(keys: np.ndarray) -> np.ndarray:
    """The permutation that sorts ``keys`` ascending, found by heap sort."""
    k = keys.copy()
    order = np.arange(keys.shape[0], dtype=np.int64)
    heapsort_segment(k, order, 0, keys.shape[0])
    return order


@njit(cache=True)
def suffix_max(values: np.ndarray) -> np.ndarray:
    """``out[k] = max(values[k:])``, with ``out[n] = 0`` (length n + 1)."""
    n = values.shape[0]
    out = np.zeros(n + 1)
    for k in range(n - 1, -1, -1):
        out[k] = max(values[k], out[k + 1])
    return out


@njit(cache=True)
def x_window_pass(x, y, r, order, r_after, square, out_i, out_j):
    """The paper's list: scan forward in x within each parcel's window, test y.

    Writes pairs (original indices) into ``out_i/out_j`` while they fit and
    returns the number found (see ``run_search_pass``).
    """
    n = x.shape[0]
    cap = out_i.shape[0]
    k = 0
    for a in range(n):
        reach = max(r[a], r_after[a + 1])
        b = a + 1
        while b < n and x[b] - x[a] < reach:
            if in_window(x[b] - x[a], y[b] - y[a], r[a], r[b], square):
                if k < cap:
                    emit(out_i, out_j, k, order[a], order[b])
                k += 1
            b += 1
    return k


@njit(cache=True)
def strip_runs(x_sorted: np.ndarray, width: float):
    """Cut the x-sorted list where ``floor(x / width)`` changes.

    Returns (run_start, run_strip): run u holds sorted positions
    ``run_start[u] .. run_start[u + 1] - 1`` and lies in strip ``run_strip[u]``.
    """
    n = x_sorted.shape[0]
    strip = np.empty(n, dtype=np.int64)
    for k in range(n):
        strip[k] = int(x_sorted[k] / width)
    nruns = 1
    for k in range(1, n):
        if strip[k] != strip[k - 1]:
            nruns += 1
    run_start = np.empty(nruns + 1, dtype=np.int64)
    run_strip = np.empty(nruns, dtype=np.int64)
    run_start[0] = 0
    run_strip[0] = strip[0]
    u = 0
    for k in range(1, n):
        if strip[k] != strip[k - 1]:
            u += 1
            run_start[u] = k
            run_strip[u] = strip[k]
    run_start[nruns] = n
    return run_start, run_strip


@njit(cache=True)
def sort_strips_on_y(y_keys: np.ndarray, order: np.ndarray, run_start: np.ndarray) -> None:
    """Heap sort every strip of the x-sorted list on y, in place."""
    for u in range(run_start.shape[0] - 1):
        heapsort_segment(y_keys, order, run_start[u], run_start[u + 1])


@njit(cache=True)
def strip_pass(
    x, y, r, order, run_start, run_strip, run_rmax, square,
    out_i, out_j,
):  # fmt: skip
    """Strip layout: own strip forward in y, then the next strip's y window.

    Within a strip the parcels come in ascending y, so the lower end of the
    window in the next strip only moves forward: one pointer per strip
    replaces a bisection per parcel. Its reach is the largest radius of the
    two strips; each parcel's own reach, ``max(radius_a, largest radius in
    the strip searched)``, ends its scan. Writes pairs (original indices)
    while they fit and returns the number found (see ``run_search_pass``).
    """
    nruns = run_start.shape[0] - 1
    cap = out_i.shape[0]
    k = 0
    for u in range(nruns):
        v = u + 1
        has_next = v < nruns and run_strip[v] == run_strip[u] + 1
        lo = run_start[v] if has_next else 0
        end_v = run_start[v + 1] if has_next else 0
        reach_uv = max(run_rmax[u], run_rmax[v]) if has_next else 0.0
        end_u = run_start[u + 1]
        for a in range(run_start[u], end_u):
            reach = max(r[a], run_rmax[u])
            b = a + 1
            while b < end_u and y[b] - y[a] < reach:
                if in_window(x[b] - x[a], y[b] - y[a], r[a], r[b], square):
                    if k < cap:
                        emit(out_i, out_j, k, order[a], order[b])
                    k += 1
                b += 1
            if has_next:
                while lo < end_v and y[lo] - y[a] <= -reach_uv:
                    lo += 1
                reach = max(r[a], run_rmax[v])
                b = lo
                while b < end_v and y[b] - y[a] < reach:
                    if in_window(x[b] - x[a], y[b] - y[a], r[a], r[b], square):
                        if k < cap:
                            emit(out_i, out_j, k, order[a], order[b])
                        k += 1
                    b += 1
    return k


@njit(cache=True)
def gather_x_and_radius(order: np.ndarray, pos: np.ndarray, r: np.ndarray):
    """``pos[order, 0]`` and ``r[order]`` in one loop."""
    n = order.shape[0]
    xs = np.empty(n)
    rs = np.empty(n)
    for k in range(n):
        xs[k] = pos[order[k], 0]
        rs[k] = r[order[k]]
    return xs, rs


@njit(cache=True)
def run_max_radius(r_sorted: np.ndarray, run_start: np.ndarray) -> np.ndarray:
    """The largest radius, m, of each run (strip) of the sorted list."""
    nruns = run_start.shape[0] - 1
    run_rmax = np.zeros(nruns)
    for u in range(nruns):
        for k in range(run_start[u], run_start[u + 1]):
            run_rmax[u] = max(run_rmax[u], r_sorted[k])
    return run_rmax


@NEIGHBOUR_SEARCHES.register("heapsort")
class HeapsortSearch(NeighbourSearch):
    """Sorted-list search of §3.5: heap sort on x, variable x window, y test.

    Parameters
    ----------
    strips : bool
        False: the paper's single x-sorted list (best for long narrow domains,
        O(n^1.5) in a square one). True (default): the x-sorted list cut into
        strips at least one largest radius wide, each heap sorted on y (see the
        module docstring).

    Notes
    -----
    The search object remembers how many pairs per parcel its last call found
    and sizes the next call's output buffers from it (one compiled pass when
    the guess is large enough, two when not). This changes the speed only,
    never the pairs.
    """

    #: Pairs per parcel found by the last search: sizes the next output buffers.
    _pairs_per_parcel: float = DEFAULT_PAIRS_PER_PARCEL

    def __init__(self, strips: bool = True) -> None:
        self.strips = bool(strips)

    def __repr__(self) -> str:
        return f"HeapsortSearch(strips={self.strips})"

    def pairs(
        self, positions: np.ndarray, radius: float | np.ndarray, window: str = "circle"
    ) -> Pairs:
        """Every unordered pair once (see :class:`NeighbourSearch`); positions, radius in m."""
        s = validate_search_input(positions, radius, window)
        if s.n < 2:
            return empty_pairs()
        return self._search(s)

    def _search(self, s: SearchInput) -> Pairs:
        x_keys = np.ascontiguousarray(s.positions[:, 0])
        order = np.arange(s.n, dtype=np.int64)
        heapsort_segment(x_keys, order, 0, s.n)  # the paper's heap, keyed on x
        if not self.strips:
            r = s.radius[order]
            i, j = run_search_pass(
                x_window_pass, s.n, self._pairs_per_parcel,
                x_keys, s.positions[order, 1], r, order, suffix_max(r), s.square,
            )  # fmt: skip
            self._pairs_per_parcel = i.size / s.n
            return Pairs(i, j)
        width = safe_cell_size(s.max_radius, float(s.positions.max()))
        run_start, run_strip = strip_runs(x_keys, width)
        y_keys = s.positions[order, 1]
        sort_strips_on_y(y_keys, order, run_start)
        xs, r = gather_x_and_radius(order, s.positions, s.radius)
        run_rmax = run_max_radius(r, run_start)
        i, j = run_search_pass(
            strip_pass, s.n, self._pairs_per_parcel,
            xs, y_keys, r, order, run_start, run_strip, run_rmax, s.square,
        )  # fmt: skip
        self._pairs_per_parcel = i.size / s.n
        return Pairs(i, j)
