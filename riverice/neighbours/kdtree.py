"""Adapter over :class:`scipy.spatial.cKDTree` (a compiled k-d tree)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from riverice.neighbours._pairtest import CELL_MARGIN
from riverice.neighbours.base import (
    NEIGHBOUR_SEARCHES,
    NeighbourSearch,
    Pairs,
    empty_pairs,
    validate_search_input,
)


@NEIGHBOUR_SEARCHES.register("kdtree")
class KDTreeSearch(NeighbourSearch):
    """``cKDTree.query_pairs`` at the largest radius, then the exact pair rule.

    The tree is queried with the largest radius, slightly widened so that its
    own rounding cannot drop a pair at the edge (Chebyshev distance, p = inf,
    for the square window); the candidates are then filtered with
    r_ij < max(radius_i, radius_j) (or |dx|, |dy| < max radius) computed like
    every other method.

    Parameters
    ----------
    leafsize : int
        Leaf size of the tree (see ``scipy.spatial.cKDTree``).
    """

    def __init__(self, leafsize: int = 16) -> None:
        if int(leafsize) < 1:
            raise ValueError(f"leafsize = {leafsize!r}; must be an integer >= 1")
        self.leafsize = int(leafsize)

    def __repr__(self) -> str:
        return f"KDTreeSearch(leafsize={self.leafsize})"

    def pairs(
        self, positions: np.ndarray, radius: float | np.ndarray, window: str = "circle"
    ) -> Pairs:
        """Every unordered pair once (see :class:`NeighbourSearch`); positions, radius in m."""
        s = validate_search_input(positions, radius, window)
        if s.n < 2:
            return empty_pairs()
        p = s.positions
        extent = float(p.max())
        reach = s.max_radius * (1.0 + CELL_MARGIN) + 1e-14 * extent
        tree = cKDTree(p, leafsize=self.leafsize)
        cand = tree.query_pairs(reach, p=np.inf if s.square else 2.0, output_type="ndarray")
        i = cand[:, 0].astype(np.int64)
        j = cand[:, 1].astype(np.int64)
        dx = p[j, 0] - p[i, 0]
        dy = p[j, 1] - p[i, 1]
        big = np.maximum(s.radius[i], s.radius[j])
        if s.square:
            keep = (np.abs(dx) < big) & (np.abs(dy) < big)
        else:
            keep = dx * dx + dy * dy < big * big
        i, j = i[keep], j[keep]
        swap = i > j
        return Pairs(np.where(swap, j, i), np.where(swap, i, j))
