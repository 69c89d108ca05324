"""Small tensor helpers shared by the constitutive laws and their tests (2-D, SI)."""

from __future__ import annotations

import numpy as np


def principal_values(
    axx: np.ndarray, ayy: np.ndarray, axy: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Principal values ``(a1, a2)``, a1 >= a2, of the symmetric tensor [[axx, axy], [axy, ayy]].

    Used for principal stresses (Pa) and principal strain rates (1/s); the
    stoppage condition (3) of section 4 uses ``delta = |eps1 - eps2|``.
    """
    mean = 0.5 * (np.asarray(axx) + np.asarray(ayy))
    radius = np.hypot(0.5 * (np.asarray(axx) - np.asarray(ayy)), np.asarray(axy))
    return mean + radius, mean - radius


def yield_ellipse_residual(
    sxx: np.ndarray, syy: np.ndarray, sxy: np.ndarray, pressure: np.ndarray, e: float = 2.0
) -> np.ndarray:
    """Residual of Hibler's elliptical yield curve for this sign convention.

    With eq. 5 (``sigma = 2 eta eps + (zeta - eta) D_I I - P/2 I``) and eq. 6
    (``zeta = P / (2 Delta)``, ``eta = zeta / e^2``) a plastic state satisfies,
    in principal stresses,

        ((s1 + s2 + P) / P)^2 + ((s1 - s2) / (P / e))^2 = 1,

    because ``s1 + s2 + P = 2 zeta D_I = P D_I / Delta`` and
    ``s1 - s2 = 2 eta D_II = P D_II / (e^2 Delta)`` with
    ``Delta^2 = D_I^2 + (D_II / e)^2``. The ellipse is centred at
    ``s1 = s2 = -P/2`` and runs from 0 (isotropic tension corner) to -P
    (isotropic compression corner).

    Returns
    -------
    ndarray
        Left side minus 1: zero on the curve, negative inside (viscous), positive
        outside (inadmissible).
    """
    s1, s2 = principal_values(sxx, syy, sxy)
    p = np.asarray(pressure, dtype=np.float64)
    return ((s1 + s2 + p) / p) ** 2 + ((s1 - s2) * e / p) ** 2 - 1.0
