"""Compiled kernels of :mod:`riverice.integrators.block_solve` (plain references there).

:func:`reach` finds, for a new numbering of the unknowns, the largest index
coupled to any unknown up to each position; :func:`scatter_band` copies the
CSR entries into the tiles of the block-banded form (block tridiagonal at
depth 1). Both are single passes over the CSR arrays.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def reach(indptr, indices, inverse):
    """``reach[i]`` = largest new index coupled (as row or column) to any new index <= i."""
    m = indptr.shape[0] - 1
    far = np.arange(m)
    for r in range(m):
        i = inverse[r]
        for e in range(indptr[r], indptr[r + 1]):
            j = inverse[indices[e]]
            if j > far[i]:
                far[i] = j
            if i > far[j]:
                far[j] = i
    for i in range(1, m):
        if far[i - 1] > far[i]:
            far[i] = far[i - 1]
    return far


@njit(cache=True)
def scatter_band(indptr, indices, data, inverse, starts, last, d_off, c_off, d, u, lo):
    """Dense tiles of the permuted matrix for the block-banded LU (``BlockBandedLU``).

    Tile k (new indices ``starts[k] .. starts[k+1] - 1``, size s_k) couples
    with tiles k + 1 .. ``last[k]`` (together W_k unknowns, from
    ``starts[k+1]``): its diagonal tile ``d[d_off[k]:]`` (s_k, s_k) row-major,
    its upper panel ``u[c_off[k]:]`` (s_k, W_k) column-major, its lower panel
    ``lo[c_off[k]:]`` (W_k, s_k) row-major. The used parts are zeroed first.
    Returns the number of entries outside those tiles (0 for a valid
    partition; such entries are dropped).
    """
    m = indptr.shape[0] - 1
    k_blocks = starts.shape[0] - 1
    block = np.empty(m, dtype=np.int64)
    for k in range(k_blocks):
        for i in range(starts[k], starts[k + 1]):
            block[i] = k
    d[:d_off[k_blocks]] = 0.0
    u[:c_off[k_blocks]] = 0.0
    lo[:c_off[k_blocks]] = 0.0
    bad = 0
    for r in range(m):
        i = inverse[r]
        bi = block[i]
        ri = i - starts[bi]
        si = starts[bi + 1] - starts[bi]
        for e in range(indptr[r], indptr[r + 1]):
            j = inverse[indices[e]]
            bj = block[j]
            if bj == bi:
                d[d_off[bi] + ri * si + (j - starts[bj])] += data[e]
            elif bj > bi:
                if bj <= last[bi]:
                    u[c_off[bi] + (j - starts[bi + 1]) * si + ri] += data[e]
                else:
                    bad += 1
            else:
                if bi <= last[bj]:
                    sj = starts[bj + 1] - starts[bj]
                    lo[c_off[bj] + (i - starts[bj + 1]) * sj + (j - starts[bj])] += data[e]
                else:
                    bad += 1
    return bad
