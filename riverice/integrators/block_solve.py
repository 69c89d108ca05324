"""A direct solver for the implicit step's system along a channel: block-banded dense LU.

The system ``I/dt - A - Z - J`` of :class:`~riverice.integrators.LeapfrogImplicit`
couples two parcels when they are within two kernel windows of each other
(the velocity gradient of eqs. 25-28, then the divergence of eqs. 20-21). In
a compacted jam every row holds hundreds to a thousand parcels' entries, and
the LU factors of a general sparse solver are nearly dense where the jam is:
measured on the Fig. 3 jam at 4x the paper's parcels (3600 parcels, 7200
unknowns), SuperLU's factors held 4.8 to 28 million entries and took 0.7 to
10 s per step, at 1-3 GFLOP/s (its kernels are level-2 BLAS).

A river jam is long and narrow, so with the parcels numbered along the
channel the matrix is banded, with a band that varies along it. This module
cuts that numbering into consecutive blocks such that each block couples only
with its neighbours (block-tridiagonal form, found from the sparsity pattern,
so it holds for any geometry and any interaction range), and solves by block
Gaussian elimination with dense LAPACK LU (partial pivoting) inside the
blocks and level-3 BLAS for the Schur complements:

    D'_0 = D_0,   D'_(k+1) = D_(k+1) - L_k D'_k^-1 U_k,

``U_k``, ``L_k`` the couplings of blocks k and k + 1. The answer is the exact
solution of the same system (a direct solve; it differs from SuperLU's by
round-off only). Elimination without pivoting between blocks needs the
Schur complements ``D'_k`` to be regular; they are when the symmetric part of
the matrix is positive definite (then every Schur complement's is), which is
the case of the implicit step's system (``1/dt`` plus a viscous operator
whose symmetric part is positive semi-definite, plus a drag Jacobian that is
negative semi-definite, entering with a minus sign); a singular block raises
``numpy.linalg.LinAlgError`` (scipy's ``LinAlgError``), as a singular system
does for SuperLU.

Tiles narrower than the coupling range (:func:`band_partition`, ``depth`` p):
each tile then couples with up to p tiles on either side, and
:class:`BlockBandedLU` eliminates tile by tile the same way, updating the p
tiles ahead (p = 1 is the block-tridiagonal elimination above); about
``(2/3 + 2p + 2p^2) / p^2`` instead of 14/3 times the cube of the range per
range of unknowns (1.57x fewer operations on the 4x Fig. 3
jam at p = 4), in more and smaller BLAS calls (benchmarks/README.md).

Numbering: the parcels are sorted along the principal axis of their positions
(a straight channel: along it) or by reverse Cuthill-McKee on the system's
pattern (a winding reach); of the two, the one with the smaller estimated
work ``sum 14/3 s_k^3`` over the block sizes ``s_k`` is used.

The compiled kernels (:mod:`riverice.integrators._compiled_blocks`) find
the blocks and copy them out of the CSR arrays; :func:`block_partition`,
:func:`coupling_reach` and :func:`dense_band` with
``backend="numpy"`` are their plain references (same numbers, tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

BACKENDS = ("numba", "numpy")


def principal_axis_order(position: np.ndarray) -> np.ndarray:
    """Parcels sorted by their coordinate along the principal axis of the cloud.

    Parameters
    ----------
    position : ndarray, shape (n, 2)
        Parcel positions, m.

    Returns
    -------
    ndarray of int, shape (n,)
        The parcels in order (a stable sort; ties keep their index order).
    """
    pos = np.asarray(position, dtype=np.float64)
    if pos.shape[0] < 2:
        return np.arange(pos.shape[0])
    centred = pos - pos.mean(axis=0)
    cov = centred.T @ centred
    _, vec = np.linalg.eigh(cov)
    return np.argsort(centred @ vec[:, -1], kind="stable")


def unknown_permutation(parcel_order: np.ndarray, parcel: np.ndarray,
                        component: np.ndarray, n: int) -> np.ndarray:
    """Order of the unknowns: parcel by parcel in ``parcel_order``, u before v.

    Parameters
    ----------
    parcel_order : ndarray of int, shape (n,)
        Parcels in their new order.
    parcel, component : ndarray of int, shape (m,)
        Parcel (0..n-1) and component (0: u, 1: v) of each unknown.
    n : int
        Number of parcels.

    Returns
    -------
    ndarray of int, shape (m,)
        ``perm[i]``: the old index of the unknown put at position i.
    """
    rank = np.empty(n, dtype=np.int64)
    rank[np.asarray(parcel_order, dtype=np.int64)] = np.arange(n)
    return np.argsort(2 * rank[parcel] + component, kind="stable")


def block_partition(matrix: sp.csr_matrix, perm: np.ndarray, backend: str = "numba"
                    ) -> np.ndarray:
    """Block boundaries that make ``matrix[perm][:, perm]`` block tridiagonal.

    With ``reach(i)`` the largest new index coupled (as row or column: the
    pattern is symmetrised) to any unknown ``<= i``, the first block is
    ``[0, f]`` for some ``f`` and each next block ends at the reach of the block
    before it, so a block couples only with its two neighbours; of the chains
    with ``f`` = 1, 3/4, 1/2 and 1/4 of ``reach(0) + 1`` the one with the
    smallest :func:`block_work` is returned.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix, (m, m)
        The system; every row and column must hold its diagonal entry (true of
        the implicit step's system, whose diagonal holds ``1/dt``).
    perm : ndarray of int, (m,)
        New order of the unknowns (``perm[i]`` = old index at position i).
    backend : {"numba", "numpy"}
        Compiled kernel or the plain reference.

    Returns
    -------
    ndarray of int, shape (K + 1,)
        ``starts``: block k holds new indices ``starts[k] .. starts[k+1] - 1``.
    """
    from riverice.validation import check_choice

    check_choice("backend", backend, BACKENDS)
    m = matrix.shape[0]
    perm = np.asarray(perm, dtype=np.int64)
    inverse = np.empty(m, dtype=np.int64)
    inverse[perm] = np.arange(m)
    if backend == "numba":
        from riverice.integrators import _compiled_blocks as kernel

        reach = kernel.reach(matrix.indptr, matrix.indices, inverse)
    else:
        coo = matrix.tocoo()
        rows, cols = inverse[coo.row], inverse[coo.col]
        far = np.arange(m)
        np.maximum.at(far, rows, cols)
        np.maximum.at(far, cols, rows)
        reach = np.maximum.accumulate(far)
    # every first block is valid; a few are tried and the cheapest chain is kept
    best = None
    for frac in (1.0, 0.75, 0.5, 0.25):
        starts = _starts_from_reach(reach, max(1, int(frac * (int(reach[0]) + 1))) if m else 0)
        if best is None or block_work(starts) < block_work(best):
            best = starts
    return best


def _starts_from_reach(reach: np.ndarray, first: int | None = None) -> np.ndarray:
    """Block boundaries from the reach (see :func:`block_partition`), first block ``first``."""
    m = reach.size
    if m == 0:
        return np.zeros(1, dtype=np.int64)
    first = int(reach[0]) + 1 if first is None else int(first)
    starts = [0, min(max(first, 1), m)]
    while starts[-1] < m:
        starts.append(max(starts[-1] + 1, int(reach[starts[-1] - 1]) + 1))
    return np.asarray(starts, dtype=np.int64)


def block_work(starts: np.ndarray) -> float:
    """Floating-point operations of the block elimination, ``sum 14/3 s_k^3`` (an estimate)."""
    s = np.diff(np.asarray(starts, dtype=np.float64))
    return float(np.sum(14.0 / 3.0 * s**3))


class BlockWorkspace:
    """Buffers for the dense blocks, kept from one solve to the next.

    Fresh memory costs a page fault per page on its first touch (measured:
    20-100 ms for the 50 MB of blocks of a 7200-unknown jam system on the
    shared machine, against 8 ms to rewrite it), so an integrator keeps one
    workspace; it grows when a system needs more.
    """

    def __init__(self) -> None:
        self._d = np.zeros(0)
        self._u = np.zeros(0)
        self._l = np.zeros(0)

    def buffers(self, diagonal: int, coupling: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Flat buffers of at least ``diagonal`` and ``coupling`` (twice) entries."""
        if self._d.size < diagonal:
            self._d = np.empty(int(1.25 * diagonal))
        if self._u.size < coupling:
            self._u = np.empty(int(1.25 * coupling))
            self._l = np.empty(int(1.25 * coupling))
        return self._d, self._u, self._l


def strip_order(matrix: sp.csr_matrix, position: np.ndarray, parcel: np.ndarray,
                component: np.ndarray, pairs: tuple[np.ndarray, np.ndarray] | None = None,
                backend: str = "numba", depth: int = 1
                ) -> tuple[np.ndarray, np.ndarray, float, str]:
    """The unknowns' order and tiles for :class:`BlockBandedLU` (module docstring).

    Tries the principal-axis order of the parcels and reverse Cuthill-McKee on
    the parcels' neighbour graph (``pairs``, or the pattern of the system),
    and keeps the one with the smaller :func:`block_work`.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix, (m, m)
        The system.
    position : ndarray, (n, 2)
        Parcel positions, m.
    parcel, component : ndarray of int, (m,)
        Parcel and component (0: u, 1: v) of each unknown.
    pairs : (i, j), optional
        Pairs of neighbouring parcels (indices < n), for the reverse
        Cuthill-McKee order; default: the system's own pattern (slower).
    backend : {"numba", "numpy"}
        For :func:`block_partition`.
    depth : int
        Tiles per coupling range (:func:`band_partition`): 1 (default), the
        block-tridiagonal blocks; more, the tiles of :class:`BlockBandedLU`
        for the order chosen (by the block-tridiagonal work).

    Returns
    -------
    (perm, starts, work, name)
        The order, the blocks, their :func:`block_work` (``depth`` 1) or
        :func:`band_work`, and ``"principal-axis"`` or ``"rcm"``.
    """
    n = np.asarray(position).shape[0]
    best = None
    for name in ("principal-axis", "rcm"):
        if name == "principal-axis":
            order = principal_axis_order(position)
        elif pairs is not None:
            order = parcel_rcm(pairs[0], pairs[1], n)
        else:
            coo = matrix.tocoo()
            order = parcel_rcm(parcel[coo.row], parcel[coo.col], n)
        perm = unknown_permutation(order, parcel, component, n)
        starts = block_partition(matrix, perm, backend)
        work = block_work(starts)
        if best is None or work < best[2]:
            best = (perm, starts, work, name)
    if depth != 1 and best[0].size:
        perm = best[0]
        reach = coupling_reach(matrix, perm, backend)
        starts = band_partition(matrix, perm, depth, backend, reach=reach)
        best = (perm, starts, band_work(starts, band_extent(reach, starts)), best[3])
    return best


def parcel_rcm(i: np.ndarray, j: np.ndarray, n: int) -> np.ndarray:
    """Reverse Cuthill-McKee order of ``n`` parcels on the graph of the pairs (i, j).

    Parameters
    ----------
    i, j : ndarray of int
        Coupled parcels (indices < n).
    n : int
        Number of parcels.

    Returns
    -------
    ndarray of int, shape (n,)
    """
    i = np.asarray(i, dtype=np.int64)
    j = np.asarray(j, dtype=np.int64)
    graph = sp.csr_matrix((np.ones(2 * i.size, dtype=np.int8),
                           (np.concatenate([i, j]), np.concatenate([j, i]))), shape=(n, n))
    return np.asarray(reverse_cuthill_mckee(graph, symmetric_mode=True), dtype=np.int64)


def coupling_reach(matrix: sp.csr_matrix, perm: np.ndarray, backend: str = "numba"
                   ) -> np.ndarray:
    """``reach[i]``: the largest new index coupled to any new index ``<= i``.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix, (m, m)
        The system (its pattern is symmetrised: row or column).
    perm : ndarray of int, (m,)
        New order of the unknowns.
    backend : {"numba", "numpy"}
        Compiled kernel or the plain reference.

    Returns
    -------
    ndarray of int, (m,)
        Non-decreasing.
    """
    m = matrix.shape[0]
    inverse = np.empty(m, dtype=np.int64)
    inverse[np.asarray(perm, dtype=np.int64)] = np.arange(m)
    if backend == "numba":
        from riverice.integrators import _compiled_blocks as kernel

        return kernel.reach(matrix.indptr, matrix.indices, inverse)
    coo = matrix.tocoo()
    rows, cols = inverse[coo.row], inverse[coo.col]
    far = np.arange(m)
    np.maximum.at(far, rows, cols)
    np.maximum.at(far, cols, rows)
    return np.maximum.accumulate(far)


def band_extent(reach: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """``last[k]``: the last tile that tile k couples with (k itself if none after it).

    Parameters
    ----------
    reach : ndarray of int, (m,)
        As in :func:`block_partition`.
    starts : ndarray of int, (K + 1,)
        Tile boundaries.

    Returns
    -------
    ndarray of int, (K,)
        Non-decreasing, ``last[k] >= k``.
    """
    starts = np.asarray(starts, dtype=np.int64)
    if starts.size < 2:
        return np.zeros(0, dtype=np.int64)
    far = np.asarray(reach)[starts[1:] - 1]
    last = np.searchsorted(starts, far, side="right") - 1
    return np.maximum(last, np.arange(starts.size - 1)).astype(np.int64)


def band_work(starts: np.ndarray, last: np.ndarray) -> float:
    """Floating-point operations of the block-banded elimination (an estimate).

    Per tile k of size s with W unknowns in the tiles it couples with:
    ``2/3 s^3`` (LU) + ``2 s^2 W`` (``D^-1 U``) + ``2 s W^2`` (Schur update);
    for a block-tridiagonal partition (W = s_(k+1)) this is close to
    :func:`block_work`.
    """
    starts = np.asarray(starts, dtype=np.float64)
    s = np.diff(starts)
    w = starts[np.asarray(last) + 1] - starts[1:]
    return float(np.sum(2.0 / 3.0 * s**3 + 2.0 * s**2 * w + 2.0 * s * w**2))


def band_partition(matrix: sp.csr_matrix, perm: np.ndarray, depth: int = 1,
                   backend: str = "numba", reach: np.ndarray | None = None) -> np.ndarray:
    """Tile boundaries that make ``matrix[perm][:, perm]`` block banded, ``depth`` tiles wide.

    ``depth = 1`` is :func:`block_partition` (block tridiagonal). For
    ``depth = p`` the first block of :func:`block_partition`'s chain is cut
    into p equal tiles and each next tile ends at the reach of the tile p
    before it, so a tile couples only with the p tiles on either side; tiles
    are about 1/p of the coupling range. The elimination then costs about
    ``(2/3 + 2p + 2p^2) / p^2`` times the cube of the range per tile instead of
    14/3 (:func:`band_work`): fewer operations, in more and smaller BLAS calls.
    Of the chains with the first block at 1, 3/4, 1/2 and 1/4 of
    ``reach(0) + 1``, the one with the smallest :func:`band_work` is returned.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix, (m, m)
        The system (each row and column holding its diagonal entry).
    perm : ndarray of int, (m,)
        New order of the unknowns.
    depth : int
        Tiles per coupling range, >= 1.
    backend : {"numba", "numpy"}
        For the reach.
    reach : ndarray of int, (m,), optional
        The reach of the matrix in this order, if already known (``depth`` > 1).

    Returns
    -------
    ndarray of int, shape (K + 1,)
        ``starts``.
    """
    from riverice.validation import check_choice

    check_choice("backend", backend, BACKENDS)
    if isinstance(depth, bool) or not isinstance(depth, int | np.integer) or depth < 1:
        raise ValueError(f"depth = {depth!r}; must be a positive integer")
    if depth == 1:
        return block_partition(matrix, perm, backend)
    m = matrix.shape[0]
    if m == 0:
        return np.zeros(1, dtype=np.int64)
    if reach is None:
        reach = coupling_reach(matrix, perm, backend)
    best, best_work = None, np.inf
    for frac in (1.0, 0.75, 0.5, 0.25):
        first = min(m, max(1, int(frac * (int(reach[0]) + 1))))
        starts = [0]
        for t in range(1, depth + 1):
            nxt = max(starts[-1] + 1, (first * t) // depth)
            if nxt >= m:
                break
            starts.append(nxt)
        while starts[-1] < m:
            back = starts[max(1, len(starts) - depth)]
            starts.append(min(m, max(starts[-1] + 1, int(reach[back - 1]) + 1)))
        starts = np.asarray(starts, dtype=np.int64)
        work = band_work(starts, band_extent(reach, starts))
        if work < best_work:
            best, best_work = starts, work
    return best


def dense_band(matrix: sp.csr_matrix, perm: np.ndarray, starts: np.ndarray,
               last: np.ndarray, backend: str = "numba",
               workspace: BlockWorkspace | None = None) -> tuple[list, list, list]:
    """The tiles of ``matrix[perm][:, perm]`` for :class:`BlockBandedLU`, as dense arrays.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix, (m, m)
        The system.
    perm : ndarray of int, (m,)
        New order of the unknowns.
    starts : ndarray of int, (K + 1,)
        Tile boundaries (:func:`band_partition`).
    last : ndarray of int, (K,)
        :func:`band_extent` of the matrix in this order.
    backend : {"numba", "numpy"}
        Compiled copy into views of ``workspace``, or ``scipy.sparse`` slicing.
    workspace : BlockWorkspace, optional
        Buffers to reuse (compiled copy).

    Returns
    -------
    (diagonal, upper, lower) : tuple of lists of ndarray
        ``diagonal[k]`` (s_k, s_k) C-ordered; ``upper[k]`` the columns
        ``starts[k+1] .. starts[last[k]+1] - 1`` of tile k's rows, (s_k, W_k),
        Fortran-ordered; ``lower[k]`` those rows of tile k's columns,
        (W_k, s_k), C-ordered.

    Raises
    ------
    ValueError
        If an entry lies outside the tiles (``starts`` not from this matrix
        and order).
    """
    from riverice.validation import check_choice

    check_choice("backend", backend, BACKENDS)
    perm = np.asarray(perm, dtype=np.int64)
    starts = np.asarray(starts, dtype=np.int64)
    last = np.asarray(last, dtype=np.int64)
    k_blocks = starts.size - 1
    sizes = np.diff(starts)
    widths = starts[last + 1] - starts[1:]
    if backend == "numba":
        from riverice.integrators import _compiled_blocks as kernel

        m = matrix.shape[0]
        inverse = np.empty(m, dtype=np.int64)
        inverse[perm] = np.arange(m)
        d_off = np.concatenate([[0], np.cumsum(sizes * sizes)])
        c_off = np.concatenate([[0], np.cumsum(sizes * widths)])
        work = workspace if workspace is not None else BlockWorkspace()
        d_buf, u_buf, l_buf = work.buffers(int(d_off[-1]), int(c_off[-1]))
        bad = kernel.scatter_band(matrix.indptr, matrix.indices, matrix.data, inverse, starts,
                                  last, d_off, c_off, d_buf, u_buf, l_buf)
        if bad:
            raise ValueError(f"{bad} entries of the matrix lie outside the block-banded "
                             "pattern of starts; starts must come from band_partition of the "
                             "same matrix and order")
        diag = [d_buf[d_off[k]:d_off[k + 1]].reshape(sizes[k], sizes[k])
                for k in range(k_blocks)]
        upper = [u_buf[c_off[k]:c_off[k + 1]].reshape((sizes[k], widths[k]), order="F")
                 for k in range(k_blocks)]
        lower = [l_buf[c_off[k]:c_off[k + 1]].reshape(widths[k], sizes[k])
                 for k in range(k_blocks)]
        return diag, upper, lower
    pm = matrix.tocsr()[perm][:, perm].tocsr()
    sl = [slice(starts[k], starts[k + 1]) for k in range(k_blocks)]
    far = [slice(starts[k + 1], starts[last[k] + 1]) for k in range(k_blocks)]
    kept = sum(pm[sl[k], sl[k]].nnz + pm[sl[k], far[k]].nnz + pm[far[k], sl[k]].nnz
               for k in range(k_blocks))
    if kept != pm.nnz:
        raise ValueError(f"{pm.nnz - kept} entries of the matrix lie outside the "
                         "block-banded pattern of starts; starts must come from "
                         "band_partition of the same matrix and order")
    diag = [pm[sl[k], sl[k]].toarray() for k in range(k_blocks)]
    upper = [np.asfortranarray(pm[sl[k], far[k]].toarray()) for k in range(k_blocks)]
    lower = [pm[far[k], sl[k]].toarray() for k in range(k_blocks)]
    return diag, upper, lower


def _gemm_update(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> None:
    """``c -= a^T b`` in place (level-3 BLAS; all three Fortran-ordered)."""
    out = sla.blas.dgemm(-1.0, a, b, beta=1.0, c=c, trans_a=1, overwrite_c=True)
    if not np.shares_memory(out, c):  # BLAS wrapper made a copy: write it back
        c[...] = out


@dataclass
class BlockBandedLU:
    """Block LU factors of a block-banded matrix (tiles coupled up to ``last[k]``).

    The generalisation of the block-tridiagonal elimination (module
    docstring) to tiles that couple with several tiles on either side
    (:func:`band_partition`): for each tile k in turn, ``D'_k`` (the tile's
    Schur complement) is factored by dense LU with partial pivoting,
    ``X_k = D'_k^-1 [U_k,k+1 .. U_k,last]``, and the tiles ``k+1 .. last[k]``
    are updated by ``- L_ik X_kj`` (level-3 BLAS).
    With a block-tridiagonal partition (depth 1) it is that elimination.

    Attributes
    ----------
    perm, starts : ndarray of int
        New order of the unknowns and tile boundaries.
    last : ndarray of int
        :func:`band_extent`.
    factors : list
        ``scipy.linalg.lu_factor`` of the transpose of each ``D'_k``.
    couplings : list of ndarray
        ``X_k`` (s_k, W_k).
    lower : list of ndarray
        ``[L_k+1,k; ..; L_last,k]`` (W_k, s_k), as updated by the elimination.
    """

    perm: np.ndarray
    starts: np.ndarray
    last: np.ndarray
    factors: list
    couplings: list
    lower: list

    @classmethod
    def factor(cls, matrix: sp.csr_matrix, perm: np.ndarray, starts: np.ndarray,
               backend: str = "numba", workspace: BlockWorkspace | None = None,
               last: np.ndarray | None = None) -> BlockBandedLU:
        """Factor ``matrix`` in the order ``perm`` with the tiles ``starts``.

        Parameters
        ----------
        matrix : scipy.sparse.csr_matrix, (m, m)
            The system.
        perm, starts : ndarray of int
            From :func:`strip_order` or :func:`band_partition`.
        backend : {"numba", "numpy"}
            For the reach and :func:`dense_band`.
        workspace : BlockWorkspace, optional
            Buffers to reuse; the factors live in them until the next use.
        last : ndarray of int, optional
            :func:`band_extent` (default: computed from the matrix).

        Returns
        -------
        BlockBandedLU

        Raises
        ------
        numpy.linalg.LinAlgError
            If a Schur complement is singular.
        """
        starts = np.asarray(starts, dtype=np.int64)
        if last is None:
            last = band_extent(coupling_reach(matrix, perm, backend), starts)
        last = np.asarray(last, dtype=np.int64)
        diag, upper, lower = dense_band(matrix, perm, starts, last, backend, workspace)
        st = starts
        factors, couplings = [], []
        for k in range(len(diag)):
            # a C-ordered tile is the Fortran (LAPACK) array of its transpose: D'^T is
            # factored in place and the solves with D' use trans=1
            lu = sla.lu_factor(diag[k].T, overwrite_a=True, check_finite=False)
            pivots = lu[0].diagonal()
            if not np.all(np.isfinite(pivots)) or np.any(pivots == 0):
                raise np.linalg.LinAlgError(f"singular diagonal block {k} of the "
                                            "block-banded system")
            factors.append(lu)
            q = int(last[k])
            if q == k:
                couplings.append(upper[k])
                continue
            x = sla.lu_solve(lu, upper[k], trans=1, overwrite_b=True, check_finite=False)
            couplings.append(x)
            low = lower[k]
            base = st[k + 1]
            for j in range(k + 1, q + 1):
                cj = slice(st[j] - base, st[j + 1] - base)
                x_j = x[:, cj]
                l_j = low[cj]  # L_jk, C-ordered (s_j, s_k)
                # D'_j^T -= X_kj^T L_jk^T
                _gemm_update(x_j, l_j.T, diag[j].T)
                if j < q:
                    rest = slice(st[j + 1] - base, st[q + 1] - base)
                    width = st[q + 1] - st[j + 1]
                    # lower tiles (i, j), i = j+1 .. q, transposed: -= X_kj^T L_ik^T
                    _gemm_update(x_j, low[rest].T, lower[j][:width].T)
                    # upper tiles (j, i), i = j+1 .. q: -= L_jk X_ki
                    _gemm_update(l_j.T, x[:, rest], upper[j][:, :width])
        return cls(np.asarray(perm, dtype=np.int64), starts, last, factors, couplings, lower)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve for one right-hand side (old order in, old order out)."""
        y = np.array(rhs, dtype=np.float64)[self.perm]
        st = self.starts
        k_blocks = len(self.factors)
        for k in range(k_blocks):
            z = sla.lu_solve(self.factors[k], y[st[k]:st[k + 1]], trans=1, check_finite=False)
            y[st[k]:st[k + 1]] = z
            q = int(self.last[k])
            if q > k:
                y[st[k + 1]:st[q + 1]] -= self.lower[k] @ z
        for k in range(k_blocks - 2, -1, -1):
            q = int(self.last[k])
            if q > k:
                y[st[k]:st[k + 1]] -= self.couplings[k] @ y[st[k + 1]:st[q + 1]]
        sol = np.empty_like(y)
        sol[self.perm] = y
        return sol
