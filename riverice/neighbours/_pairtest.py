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


#: First guess of pairs per parcel for the output buffers (an SPH set with a
#: search radius of 2l on a spacing-l lattice has about 2π ≈ 6.3).
DEFAULT_PAIRS_PER_PARCEL = 8.0


def run_search_pass(
    search_pass: Callable[..., int], n: int, pairs_per_parcel: float, *args
) -> tuple[np.ndarray, np.ndarray]:
    """Run a compiled pair search into buffers guessed large enough; rerun if not.

    ``search_pass(*args, out_i, out_j)`` writes the pairs it finds into
    ``out_i/out_j`` as long as they fit and returns how many it found. The
    buffers are sized ``pairs_per_parcel * n`` (plus 10 %); when the search
    finds more, it is run once more into buffers of the exact size. So a
    good guess costs one pass, a bad one two (count, then fill).

    Returns
    -------
    (i, j) : ndarray of int64
        The pairs (views of the buffers, trimmed to the number found).
    """
    capacity = int(1.1 * max(pairs_per_parcel, 0.0) * n) + 16
    out_i = np.empty(capacity, dtype=np.int64)
    out_j = np.empty(capacity, dtype=np.int64)
    total = int(search_pass(*args, out_i, out_j))
    if total > capacity:
        out_i = np.empty(total, dtype=np.int64)
        out_j = np.empty(total, dtype=np.int64)
        again = int(search_pass(*args, out_i, out_j))
        if again != total:  # pragma: no cover - a deterministic pass cannot differ
            raise RuntimeError(f"search pass found {total} then {again} pairs")
    return out_i[:total], out_j[:total]


__all__ = ["CELL_MARGIN", "DEFAULT_PAIRS_PER_PARCEL", "run_search_pass", "safe_cell_size"]
