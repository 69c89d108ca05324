"""Helpers shared by the compiled neighbour searches.

Every method decides "is (a, b) a pair?" with the same arithmetic on the same
shifted float64 positions (see ``validate_search_input``), so that all methods
agree to the last bit at the window edge. The compiled pair test itself
(``in_window``) and the pair writer (``emit``) are repeated in each compiled
method module on purpose: numba's on-disk cache only notices changes to the
file a function lives in, so a helper imported from here would leave stale
cached kernels behind when edited. A test checks that the copies agree.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: Relative widening of cells/strips beyond the largest radius, so that the
#: floating-point rounding of ``x / cell_size`` can never hide a pair from the
#: one-cell stencil (see :func:`safe_cell_size`).
CELL_MARGIN = 1e-9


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


__all__ = ["CELL_MARGIN", "run_two_pass", "safe_cell_size"]
