"""Pair geometry: separations, the symmetrised kernel W_kj and its gradient (eq. 18).

Computed once per step from the pairs of any neighbour search and reused by
every SPH sum (density, interpolation, velocity gradient, internal force).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from riverice.kernels.base import Kernel
from riverice.neighbours.base import Pairs
from riverice.validation import check_choice

BACKENDS = ("auto", "numpy", "numba")


@dataclass(frozen=True)
class PairGeometry:
    """Per-pair geometry for ``n_total`` particles of which the first ``n_real`` are real.

    Attributes
    ----------
    i, j : ndarray of intp, shape (p,)
        Particle indices of each unordered pair (each pair once). Pairs between two
        ghosts (both indices ``>= n_real``) have been dropped.
    dx, dy : ndarray, shape (p,)
        Separation ``r_i - r_j``, m.
    r : ndarray, shape (p,)
        Distance ``|r_i - r_j|``, m.
    w : ndarray, shape (p,)
        Symmetrised kernel ``W_ij = [W(r_ij, l_i) + W(r_ij, l_j)] / 2`` (eq. 18), 1/m^2.
    gx, gy : ndarray, shape (p,)
        Its gradient with respect to ``r_i``, ``[grad W(r_ij, l_i) + grad W(r_ij, l_j)] / 2``,
        1/m^3. The gradient with respect to ``r_j`` is ``-(gx, gy)``.
    w_self : ndarray, shape (n_real,)
        Self term ``W(0, l_k)`` of each real particle, 1/m^2.
    n_real : int
        Number of real particles (rows ``0 .. n_real-1``); results of the sums are
        returned for these only.
    n_total : int
        Number of real plus ghost particles.
    backend : {"numpy", "numba"}
        Which implementation the operators use for their pair sums.
    """

    i: np.ndarray
    j: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    r: np.ndarray
    w: np.ndarray
    gx: np.ndarray
    gy: np.ndarray
    w_self: np.ndarray
    n_real: int
    n_total: int
    backend: str = "numpy"

    def __len__(self) -> int:
        return int(self.i.shape[0])

    def scatter(self, to_i: np.ndarray, to_j: np.ndarray) -> np.ndarray:
        """Sum pair values onto particles: ``out[i] += to_i``, ``out[j] += to_j``.

        Returns the sums of the real particles, shape ``(n_real,)``.
        """
        n = self.n_total
        # astype: np.bincount returns integers when there are no pairs at all.
        out = np.bincount(self.i, weights=to_i, minlength=n).astype(np.float64, copy=False)
        out += np.bincount(self.j, weights=to_j, minlength=n)
        return out[: self.n_real]


def _as_index_arrays(pairs: Pairs | tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(pairs, Pairs):
        i, j = pairs.i, pairs.j
    else:
        i, j = pairs
    i = np.asarray(i, dtype=np.intp)
    j = np.asarray(j, dtype=np.intp)
    if i.shape != j.shape or i.ndim != 1:
        raise ValueError(
            f"pairs.i and pairs.j must be 1-D of equal length, got {i.shape} and {j.shape}"
        )
    return i, j


def drop_ghost_pairs(i: np.ndarray, j: np.ndarray, n_real: int) -> tuple[np.ndarray, np.ndarray]:
    """The pairs with at least one real particle (index ``< n_real``).

    Pairs between two ghosts add to no real particle's sums.

    Parameters
    ----------
    i, j : ndarray of int, (pairs,)
        The pair list over real particles followed by ghosts.
    n_real : int
        Number of real particles (ghosts are numbered from ``n_real``).

    Returns
    -------
    (i, j) : tuple of ndarray
        ``i`` and ``j`` themselves when there is nothing to drop (no copy), new
        arrays otherwise.
    """
    keep = (i < n_real) | (j < n_real)
    if keep.all():
        return i, j
    return i[keep], j[keep]


def pair_geometry(
    positions: np.ndarray,
    smoothing_length: np.ndarray | float,
    pairs: Pairs | tuple[np.ndarray, np.ndarray],
    kernel: Kernel,
    n_real: int | None = None,
    backend: str = "auto",
    validate: bool = True,
) -> PairGeometry:
    """Separations and the symmetrised kernel of eq. 18 for every pair.

    ``W_kj = [W(r_kj, l_k) + W(r_kj, l_j)] / 2`` and
    ``grad_k W_kj = [grad W(r_kj, l_k) + grad W(r_kj, l_j)] / 2`` (eq. 18 text,
    after Hernquist & Katz), evaluated through :meth:`Kernel.value_and_gradient`
    so that a square window (the paper's 4l x 4l) is applied per smoothing
    length. When every smoothing length is equal the kernel is evaluated once.

    Parameters
    ----------
    positions : ndarray, shape (n_total, 2)
        Positions of the real particles followed by any ghosts, m.
    smoothing_length : float or ndarray, shape (n_total,)
        Smoothing length l of each particle, m.
    pairs : Pairs or (i, j)
        Each unordered pair once, over the ``n_total`` particles (e.g. from
        ``NeighbourSearch.pairs(positions, kernel.search_radius(l), kernel.window)``).
    kernel : Kernel
        The smoothing kernel.
    n_real : int, optional
        Number of real particles; the rest are ghosts, which contribute to the
        sums of real particles but get no sums themselves. Default: all real.
    backend : {"auto", "numpy", "numba"}, default "auto"
        How the operators do their pair sums: ``"numba"`` with fused compiled
        loops, ``"numpy"`` with gathers and ``np.bincount`` (the readable
        reference); ``"auto"`` is ``"numba"``. Both give the same numbers to
        round-off. With ``"numba"`` the geometry of the built-in kernels is
        computed by compiled loops too (other kernels use the numpy path).
    validate : bool, default True
        Check every pair index (inside ``[0, n_total)``, no pair ``(k, k)``), that the
        positions are finite and that every smoothing length is finite and > 0.
        These checks cost O(n_pairs) numpy passes per call; a caller whose
        pairs come straight from a :class:`~riverice.neighbours.base.NeighbourSearch`
        (whose contract gives ``0 <= i < j < n_total``), such as
        :class:`~riverice.simulation.Simulation`, may pass ``False``. The
        result is the same either way for valid pairs; with ``False`` invalid
        pairs give undefined results instead of a ValueError.

    Returns
    -------
    PairGeometry

    Raises
    ------
    ValueError
        For a wrong shape of ``positions`` or ``smoothing_length``, an ``n_real``
        outside ``[0, n_total]``, a pair index outside ``[0, n_total)``, a pair
        ``(k, k)`` (the last two only with ``validate``) or an unknown
        ``backend``. (A pair listed twice is not
        detected; the neighbour-search contract lists each pair once.)
    """
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"positions must have shape (n, 2), got {pos.shape}")
    n_total = pos.shape[0]
    l = np.asarray(smoothing_length, dtype=np.float64)
    if l.ndim == 0:
        l = np.full(n_total, float(l))
    if l.shape != (n_total,):
        raise ValueError(f"smoothing_length must have shape ({n_total},), got {l.shape}")
    check_choice("backend", backend, BACKENDS)
    if backend == "auto":
        backend = "numba"
    n_real = n_total if n_real is None else int(n_real)
    if not 0 <= n_real <= n_total:
        raise ValueError(f"n_real = {n_real} is outside the allowed range [0, {n_total}]")
    i, j = _as_index_arrays(pairs)
    if validate:
        from riverice.validation import check_finite_array, check_positive_array

        check_finite_array("positions", pos)
        check_positive_array("smoothing_length", l)
    if validate and i.size:
        lo = min(int(i.min()), int(j.min()))
        hi = max(int(i.max()), int(j.max()))
        if lo < 0 or hi >= n_total:
            bad = lo if lo < 0 else hi
            raise ValueError(f"pair index {bad} is outside the allowed range [0, {n_total})")
        same = np.flatnonzero(i == j)
        if same.size:
            k = int(same[0])
            raise ValueError(
                f"pairs[{k}] = ({int(i[k])}, {int(j[k])}) pairs a particle with itself; "
                "self terms are added by the operators, pairs must have i != j"
            )
    if n_real < n_total:
        i, j = drop_ghost_pairs(i, j, n_real)

    uniform = n_total == 0 or bool(l.min() == l.max())
    zero = np.zeros(n_real)
    w_self = np.asarray(kernel.value(zero, zero, zero, l[:n_real]), dtype=np.float64)
    if backend == "numba":
        # Lazy import: the compiled module imports the kernel classes.
        from riverice.sph._compiled_geometry import compiled_geometry

        parts = compiled_geometry(kernel, pos, l, i, j, uniform)
        if parts is not None:
            dx, dy, r, w, gx, gy = parts
            return PairGeometry(i, j, dx, dy, r, w, gx, gy, w_self, n_real, n_total, backend)
    x = pos[:, 0]
    y = pos[:, 1]
    dx = x[i] - x[j]
    dy = y[i] - y[j]
    r = np.sqrt(dx * dx + dy * dy)
    if uniform:
        lu = l[0] if n_total else 1.0
        w, gx, gy = kernel.value_and_gradient(dx, dy, r, lu)
    else:
        wi, gxi, gyi = kernel.value_and_gradient(dx, dy, r, l[i])
        wj, gxj, gyj = kernel.value_and_gradient(dx, dy, r, l[j])
        w = 0.5 * (wi + wj)
        gx = 0.5 * (gxi + gxj)
        gy = 0.5 * (gyi + gyj)
    return PairGeometry(
        i=i,
        j=j,
        dx=dx,
        dy=dy,
        r=r,
        w=np.asarray(w, dtype=np.float64),
        gx=np.asarray(gx, dtype=np.float64),
        gy=np.asarray(gy, dtype=np.float64),
        w_self=w_self,
        n_real=n_real,
        n_total=n_total,
        backend=backend,
    )
