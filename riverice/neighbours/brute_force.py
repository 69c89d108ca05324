"""Brute force: test every pair (the reference every other method must match)."""

from __future__ import annotations

import numpy as np

from riverice.neighbours.base import (
    NEIGHBOUR_SEARCHES,
    NeighbourSearch,
    Pairs,
    empty_pairs,
    validate_search_input,
)


@NEIGHBOUR_SEARCHES.register("brute-force")
class BruteForceSearch(NeighbourSearch):
    """Test all n(n-1)/2 pairs with numpy, a block of rows at a time.

    Parameters
    ----------
    block_entries : int
        Largest number of (i, j) entries held at once (bounds the memory,
        about 40 bytes per entry).
    """

    def __init__(self, block_entries: int = 4_000_000) -> None:
        if int(block_entries) < 1:
            raise ValueError(f"block_entries = {block_entries!r}; must be an integer >= 1")
        self.block_entries = int(block_entries)

    def __repr__(self) -> str:
        return f"BruteForceSearch(block_entries={self.block_entries})"

    def pairs(
        self, positions: np.ndarray, radius: float | np.ndarray, window: str = "circle"
    ) -> Pairs:
        """Every unordered pair once (see :class:`NeighbourSearch`); positions, radius in m."""
        s = validate_search_input(positions, radius, window)
        n = s.n
        if n < 2:
            return empty_pairs()
        x, y, r = s.positions[:, 0], s.positions[:, 1], s.radius
        rows = max(1, self.block_entries // n)
        found_i, found_j = [], []
        for a0 in range(0, n, rows):
            a = np.arange(a0, min(a0 + rows, n))
            dx = x[None, a0:] - x[a, None]
            dy = y[None, a0:] - y[a, None]
            big = np.maximum(r[a, None], r[None, a0:])
            if s.square:
                hit = (np.abs(dx) < big) & (np.abs(dy) < big)
            else:
                hit = dx * dx + dy * dy < big * big
            hit &= np.arange(a0, n)[None, :] > a[:, None]
            ii, jj = np.nonzero(hit)
            found_i.append(a[ii])
            found_j.append(jj + a0)
        return Pairs(
            np.concatenate(found_i).astype(np.int64), np.concatenate(found_j).astype(np.int64)
        )
