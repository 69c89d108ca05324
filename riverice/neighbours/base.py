"""The neighbour-search contract: every method returns the same set of pairs."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from riverice.registry import Registry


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
