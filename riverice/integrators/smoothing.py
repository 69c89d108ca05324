"""Smoothing-length update, eqs. 41-42, with a floor (reading notes, pitfall 3)."""

from __future__ import annotations

import numpy as np

from riverice.validation import check_positive, check_positive_array


def update_smoothing_length(initial_length: np.ndarray, initial_density: np.ndarray,
                            density: np.ndarray, divergence: np.ndarray, dt: float,
                            floor_fraction: float = 1.0, ceiling_fraction: float = 2.0
                            ) -> np.ndarray:
    """New smoothing lengths, m: eqs. 41-42 within ``[floor_fraction, ceiling_fraction] * l_0``.

    Eq. 42: ``l_* = l_0 (M_0 / M^n)^(1/2)``; eq. 41:
    ``l^(n+1) = l_* + (dt/2) l_* (div V)^n``; then ``l >= floor_fraction l_0``.

    Why a floor: eq. 42 assumes isotropic compaction (l proportional to the
    parcel spacing in both directions). A river jam compacts along the flow
    only: the spacing across the channel stays l_0 while l_* falls with
    sqrt(M_0/M). Once l < l_0 the rows across the channel stop seeing each
    other and the density of a row comes out as that of a 1-D chain,
    ``m / (sqrt(pi) l dx)``: at l = l_0/2 that is 13 % too high, and in the
    Fig. 3 jam (M/M_0 ~ 8) 40-60 % too high. The default floor 1.0 keeps l at
    least the initial parcel size, i.e. the largest spacing a compacting cover
    keeps; l may still grow where the ice spreads (M < M_0). A smaller floor
    suits ice that compacts in both directions.

    Parameters
    ----------
    initial_length, initial_density : ndarray, shape (n,)
        l_0 (m) and M_0 (kg/m^2).
    density : ndarray, shape (n,)
        M^n, kg/m^2.
    divergence : ndarray, shape (n,)
        (du/dx + dv/dy)^n, 1/s.
    dt : float
        Step, s.
    floor_fraction : float
        Floor in units of l_0 (0 = no floor: the paper's rule as printed).
    ceiling_fraction : float
        Ceiling in units of l_0 (``inf`` = none). Needed for isolated parcels:
        alone, a parcel's density is ``m W(0, l) = m / (pi l^2)``, so eq. 42
        multiplies its l by sqrt(pi) every step without bound. The default
        2 l_0 lets a spreading cover double its smoothing length.
    """
    check_positive("dt", dt, allow_zero=True)
    check_positive("floor_fraction", floor_fraction, allow_zero=True)
    if not ceiling_fraction >= floor_fraction:  # NaN too
        raise ValueError(f"ceiling_fraction = {ceiling_fraction!r} is below floor_fraction = "
                         f"{floor_fraction!r}; allowed: ceiling >= floor (inf: no ceiling)")
    check_positive_array("density", density)
    l_star = initial_length * np.sqrt(initial_density / density)
    l_new = l_star + 0.5 * dt * l_star * divergence
    # a strongly diverging step must not make l negative
    l_new = np.maximum(l_new, 0.5 * l_star)
    return np.clip(l_new, floor_fraction * initial_length, ceiling_fraction * initial_length)
