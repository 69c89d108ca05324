"""Compiled helpers shared by the neighbour searches.

Every method decides "is (a, b) a pair?" with :func:`in_window`, computed from the
same shifted float64 positions, so that all methods agree to the last bit at the
window edge. Every function here is a numba ``@njit`` kernel whose plain-Python
form runs unchanged under ``NUMBA_DISABLE_JIT=1`` (and is reachable as ``.py_func``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numba
import numpy as np
from numba import njit

#: Relative widening of cells/strips beyond the largest radius, so that the
#: floating-point rounding of ``x / cell_size`` can never hide a pair from the
#: one-cell stencil (see :func:`safe_cell_size`).
CELL_MARGIN = 1e-9


#: Below this many parcels the compiled passes run on one thread: waking the
#: worker threads costs more than it saves, and much more on a busy machine.
PARALLEL_MIN_PARCELS = 100_000


def check_threads(threads: int | None) -> int | None:
    """Validate a ``threads`` option: None (automatic) or an integer >= 1."""
    if threads is None:
        return None
    if isinstance(threads, bool) or int(threads) != threads or threads < 1:
        raise ValueError(f"threads = {threads!r}; must be None (automatic) or an integer >= 1")
    return int(threads)


@contextmanager
def thread_limit(n: int, threads: int | None) -> Iterator[int]:
    """Run the enclosed numba parallel loops on a chosen number of threads.

    ``threads=None`` picks one thread below :data:`PARALLEL_MIN_PARCELS`
    parcels and numba's default above; an integer is capped at the number of
    threads numba started. The previous setting is restored on exit.
    """
    available = numba.config.NUMBA_NUM_THREADS
    if threads is None:
        use = 1 if n < PARALLEL_MIN_PARCELS else numba.get_num_threads()
    else:
        use = min(threads, available)
    before = numba.get_num_threads()
    numba.set_num_threads(use)
    try:
        yield use
    finally:
        numba.set_num_threads(before)


@njit(cache=True, inline="always")
def in_window(dx: float, dy: float, r_a: float, r_b: float, square: bool) -> bool:
    """True when parcels a, b at offset (dx, dy), m, are neighbours.

    The pair rule of the contract: with R = max(r_a, r_b), a circle pair has
    dx² + dy² < R², a square pair (the paper's window, §3.4) has |dx| < R and
    |dy| < R.
    """
    r = r_a if r_a > r_b else r_b
    if square:
        return abs(dx) < r and abs(dy) < r
    return dx * dx + dy * dy < r * r


def safe_cell_size(max_radius: float, extent: float) -> float:
    """A cell or strip width, m, that is ≥ ``max_radius`` with a rounding margin.

    Two parcels closer than ``max_radius`` (in x or y) then lie in the same or
    adjacent cells even after ``floor(x / h)`` rounds; the margin grows with the
    extent of the point set because the rounding error of ``x / h`` does.
    """
    return max_radius * (1.0 + CELL_MARGIN) + 1e-14 * extent


def run_two_pass(search_pass: Callable[..., None], n: int, *args) -> tuple[np.ndarray, np.ndarray]:
    """Run a compiled ``search_pass`` twice: count pairs per emitter, then fill.

    ``search_pass(*args, counts, offsets, out_i, out_j, write)`` must, for
    ``write=False``, store in ``counts[a]`` the number of pairs parcel ``a``
    emits; for ``write=True`` it writes them to ``out_i/out_j`` from
    ``offsets[a]`` on. Returns (i, j) as int64 arrays.
    """
    counts = np.zeros(n, dtype=np.int64)
    offsets = np.zeros(n + 1, dtype=np.int64)
    dummy = np.empty(0, dtype=np.int64)
    search_pass(*args, counts, offsets, dummy, dummy, False)
    np.cumsum(counts, out=offsets[1:])
    total = int(offsets[-1])
    out_i = np.empty(total, dtype=np.int64)
    out_j = np.empty(total, dtype=np.int64)
    search_pass(*args, counts, offsets, out_i, out_j, True)
    return out_i, out_j


@njit(cache=True, inline="always")
def emit(out_i: np.ndarray, out_j: np.ndarray, k: int, i: int, j: int) -> None:
    """Write pair (i, j) at slot ``k`` with the smaller index first."""
    if i < j:
        out_i[k] = i
        out_j[k] = j
    else:
        out_i[k] = j
        out_j[k] = i


__all__ = [
    "CELL_MARGIN",
    "PARALLEL_MIN_PARCELS",
    "check_threads",
    "thread_limit",
    "in_window",
    "emit",
    "run_two_pass",
    "safe_cell_size",
]
