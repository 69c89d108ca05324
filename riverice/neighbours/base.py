"""The neighbour-search contract: every method returns the same set of pairs."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from riverice.registry import Registry
from riverice.validation import check_choice

WINDOWS: tuple[str, ...] = ("circle", "square")
"""The search-window shapes every method supports."""


@dataclass(frozen=True)
class Pairs:
    """Unordered pairs of parcels, each once, with ``i < j``.

    The order of the pairs is method-dependent; :meth:`canonical` sorts them so
    that two searches can be compared.
    """

    i: np.ndarray
    j: np.ndarray

    def __len__(self) -> int:
        return int(self.i.shape[0])

    def canonical(self) -> Pairs:
        """The same pairs sorted by (i, j)."""
        order = np.lexsort((self.j, self.i))
        return Pairs(self.i[order], self.j[order])

    def as_set(self) -> set[tuple[int, int]]:
        """The pairs as a Python set of ``(i, j)`` tuples (for tests on small inputs)."""
        return set(zip(self.i.tolist(), self.j.tolist(), strict=True))


class NeighbourSearch(ABC):
    """Find all pairs (i, j) with r_ij < max(radius_i, radius_j).

    With ``window="square"`` the paper's square window is used instead:
    |dx| < R and |dy| < R with R = max(radius_i, radius_j) (section 3.4).
    """

    @abstractmethod
    def pairs(
        self, positions: np.ndarray, radius: float | np.ndarray, window: str = "circle"
    ) -> Pairs:
        """Return every unordered pair once.

        Parameters
        ----------
        positions : ndarray, shape (n, 2)
            Parcel positions, m.
        radius : float or ndarray, shape (n,)
            Search radius of each parcel, m (> 0).
        window : {"circle", "square"}
            Shape of the search window.

        Raises
        ------
        ValueError
            For NaN/infinite positions, non-positive radius or wrong shapes;
            the message names the first bad index and value.
        """


NEIGHBOUR_SEARCHES: Registry[NeighbourSearch] = Registry("neighbour search")


def check_search_output(search: NeighbourSearch, i: np.ndarray, j: np.ndarray,
                        positions: np.ndarray, radius: np.ndarray) -> None:
    """Raise ValueError, naming the search, unless its pairs keep the search contract.

    The contract (:class:`~riverice.neighbours.base.NeighbourSearch`): indices in
    ``[0, n)``, ``i < j``, each pair once, and every pair within the larger of the
    two particles' radii (m; the square window's corners reach ``sqrt 2`` times it).

    Parameters
    ----------
    search : NeighbourSearch
        The search that returned the pairs (for the message).
    i, j : ndarray of int, (pairs,)
        Its pair list.
    positions : ndarray, (n, 2)
        The positions it searched, m.
    radius : ndarray, (n,)
        Their search radii, m.
    """
    name = type(search).__name__
    i, j = np.asarray(i, dtype=np.intp), np.asarray(j, dtype=np.intp)
    n = positions.shape[0]
    radius = np.broadcast_to(np.asarray(radius, dtype=np.float64), (n,))
    what = None
    if i.shape != j.shape or i.ndim != 1:
        what = f"pair arrays of shapes {i.shape} and {j.shape}"
    elif i.size and (min(i.min(), j.min()) < 0 or max(i.max(), j.max()) >= n):
        what = f"an index outside [0, {n})"
    elif np.any(i >= j):
        k = int(np.flatnonzero(i >= j)[0])
        what = f"pair {k} = ({int(i[k])}, {int(j[k])}) with i >= j (a self-pair or reversed)"
    elif np.unique(i * np.int64(n) + j).size != i.size:
        what = "a pair more than once"
    else:
        d = np.hypot(*(positions[i] - positions[j]).T)
        reach = np.sqrt(2.0) * np.maximum(radius[i], radius[j]) * (1 + 1e-9)
        if np.any(d > reach):
            k = int(np.flatnonzero(d > reach)[0])
            what = f"pair ({int(i[k])}, {int(j[k])}) {d[k]:.6g} m apart, beyond its radius"
    if what is not None:
        raise ValueError(f"neighbour search {name} returned {what}; allowed: the contract of "
                         "NeighbourSearch.pairs (0 <= i < j < n, each pair once, within the "
                         "search radius)")


def empty_pairs() -> Pairs:
    """A :class:`Pairs` holding no pair (int64 arrays of length 0)."""
    return Pairs(np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64))


@dataclass(frozen=True)
class SearchInput:
    """Validated input of a neighbour search.

    Attributes
    ----------
    positions : ndarray, shape (n, 2), float64, C-contiguous
        Positions shifted by ``origin`` (the minimum coordinate of each axis), m.
        Every method computes ``dx = x_j - x_i`` from this same array, so that
        all methods take the same floating-point decision at the window edge,
        and grids stay small for coordinates near 1e6 m.
    radius : ndarray, shape (n,), float64
        Search radius of each parcel, m (finite, > 0).
    origin : ndarray, shape (2,)
        The subtracted minimum coordinate, m.
    max_radius : float
        The largest radius, m (0.0 when n == 0).
    square : bool
        True for the square window |dx|, |dy| < R, False for the circle r < R.
    """

    positions: np.ndarray
    radius: np.ndarray
    origin: np.ndarray
    max_radius: float
    square: bool

    @property
    def n(self) -> int:
        """Number of parcels."""
        return int(self.positions.shape[0])


def validate_search_input(
    positions: np.ndarray, radius: float | np.ndarray, window: str = "circle"
) -> SearchInput:
    """Check and normalise the arguments of :meth:`NeighbourSearch.pairs`.

    Parameters
    ----------
    positions : array_like, shape (n, 2)
        Parcel positions, m; every entry finite.
    radius : float or array_like, shape (n,)
        Search radius, m; finite and > 0 (a scalar applies to every parcel).
    window : {"circle", "square"}
        Shape of the search window.

    Returns
    -------
    SearchInput
        Shifted float64 positions, per-parcel radius and the window flag.

    Raises
    ------
    ValueError
        For a wrong shape (naming the shape received), the first non-finite
        position (naming its index and value), the first radius that is not
        finite and > 0 (naming its index and value), or an unknown window.
    """
    check_choice("window", window, WINDOWS)
    try:
        pos = np.asarray(positions, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"positions must be a numeric array of shape (n, 2), got {positions!r:.80}"
        ) from None
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"positions must have shape (n, 2), got shape {pos.shape}")
    n = pos.shape[0]
    if not np.isfinite(pos).all():
        k, axis = (int(v) for v in np.argwhere(~np.isfinite(pos))[0])
        raise ValueError(
            f"positions[{k}] = {pos[k].tolist()!r} is not finite (axis {axis}); "
            "positions must be finite, m"
        )
    try:
        rad = np.asarray(radius, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"radius must be a number or an array of shape ({n},), got {radius!r:.80}"
        ) from None
    if rad.ndim == 0:
        if not (np.isfinite(rad) and rad > 0.0):
            raise ValueError(f"radius = {rad.item()!r}; must be finite and > 0, m")
        rad = np.full(n, float(rad))
    elif rad.shape != (n,):
        raise ValueError(
            f"radius must be a scalar or have shape ({n},) to match positions, "
            f"got shape {rad.shape}"
        )
    else:
        if not (rad > 0.0).all() or not np.isfinite(rad).all():
            k = int(np.argmax(~(np.isfinite(rad) & (rad > 0.0))))
            raise ValueError(f"radius[{k}] = {rad[k].item()!r}; must be finite and > 0, m")
        rad = np.ascontiguousarray(rad)
    if n == 0:
        origin = np.zeros(2)
        shifted = np.empty((0, 2))
        max_radius = 0.0
    else:
        origin = pos.min(axis=0)
        shifted = np.ascontiguousarray(pos - origin)
        max_radius = float(rad.max())
    return SearchInput(shifted, rad, origin, max_radius, window == "square")
