"""Point sets used to time and compare the neighbour searches."""

from __future__ import annotations

import numpy as np


def jittered_lattice(
    n: int, spacing: float = 1.0, jitter: float = 0.25, seed: int = 0
) -> np.ndarray:
    """``n`` points of a square lattice, each moved by a uniform random jitter.

    The benchmark workload of issue 2, part 5: spacing 1 m, jitter ±0.25 m
    (each coordinate uniform in [-jitter, jitter]), filled row by row on a
    ceil(sqrt(n)) wide square.

    Parameters
    ----------
    n : int
        Number of points (>= 0).
    spacing : float
        Lattice spacing, m.
    jitter : float
        Largest displacement along each axis, m.
    seed : int
        Seed of the numpy random generator.

    Returns
    -------
    ndarray, shape (n, 2)
        Positions, m.
    """
    if int(n) != n or n < 0:
        raise ValueError(f"n = {n!r}; must be an integer >= 0")
    n = int(n)
    side = int(np.ceil(np.sqrt(n)))
    k = np.arange(n)
    grid = np.stack([k % max(side, 1), k // max(side, 1)], axis=1).astype(np.float64)
    rng = np.random.default_rng(seed)
    return grid * spacing + rng.uniform(-jitter, jitter, (n, 2))
