"""Internal ice resistance: the divergence of N t sigma in symmetric form (eqs. 20-21)."""

from __future__ import annotations

import numpy as np

from riverice.sph import _compiled
from riverice.sph.pair_geometry import PairGeometry


def internal_acceleration(
    sxx: np.ndarray,
    syy: np.ndarray,
    sxy: np.ndarray,
    concentration: np.ndarray,
    thickness: np.ndarray,
    mass: np.ndarray,
    density: np.ndarray,
    geometry: PairGeometry,
) -> np.ndarray:
    """Acceleration ``R_k / (M_i)_k`` from the internal ice stress (eqs. 20-21), m/s^2.

    Eq. 20::

        (R_x)_k / (M_i)_k = sum_j m_j { [A_xx,k + A_xx,j] dW_kj/dx
                                      + [A_xy,k + A_xy,j] dW_kj/dy }

    and eq. 21 likewise for y with ``A_yy`` (with dW/dy) and ``A_yx = A_xy``
    (with dW/dx), where ``A_ab = sigma_ab N t_i / M_i^2`` and ``W_kj`` is the
    symmetrised kernel of eq. 18, differentiated with respect to ``r_k``. Each
    pair's two contributions are equal and opposite once weighted by the masses,
    so ``sum_k m_k a_k = 0`` to round-off when there are no ghosts (Newton's
    third law). Ghosts (indices ``>= n_real``) act on real parcels only, so
    with ghosts the sum is the force of the wall.

    Parameters
    ----------
    sxx, syy, sxy : ndarray, shape (n_total,)
        Stress components sigma, Pa (tension positive; ghosts: their images'
        stresses with sxy reversed, section 3.3).
    concentration : ndarray, shape (n_total,)
        Ice concentration N, dimensionless.
    thickness : ndarray, shape (n_total,)
        Ice thickness t_i, m.
    mass : ndarray, shape (n_total,)
        Masses m, kg.
    density : ndarray, shape (n_total,)
        Mass densities M_i, kg/m^2.
    geometry : PairGeometry
        From :func:`riverice.sph.pair_geometry`.

    Returns
    -------
    ndarray, shape (n_real, 2)
        ``R_k / (M_i)_k``, the acceleration of eq. 19 due to internal resistance, m/s^2.
    """
    g = geometry
    n = g.n_total
    arrays = {}
    for name, a in (
        ("sxx", sxx),
        ("syy", syy),
        ("sxy", sxy),
        ("concentration", concentration),
        ("thickness", thickness),
        ("mass", mass),
        ("density", density),
    ):
        arr = np.asarray(a, dtype=np.float64)
        if arr.shape != (n,):
            raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
        arrays[name] = arr
    nt_over_m2 = arrays["concentration"] * arrays["thickness"] / arrays["density"] ** 2
    axx = arrays["sxx"] * nt_over_m2
    ayy = arrays["syy"] * nt_over_m2
    axy = arrays["sxy"] * nt_over_m2
    m = arrays["mass"]
    if g.backend == "numba":
        ax, ay = _compiled.scatter_internal_force(g.i, g.j, g.gx, g.gy, axx, ayy, axy, m, n)
        return np.stack([ax[: g.n_real], ay[: g.n_real]], axis=1)
    i, j = g.i, g.j
    sxx_p = axx[i] + axx[j]
    syy_p = ayy[i] + ayy[j]
    sxy_p = axy[i] + axy[j]
    fx = sxx_p * g.gx + sxy_p * g.gy
    fy = sxy_p * g.gx + syy_p * g.gy
    mi = m[i]
    mj = m[j]
    # dW_ji/dx_j = -dW_ij/dx_i, so parcel j receives the opposite pair term.
    ax = g.scatter(mj * fx, -mi * fx)
    ay = g.scatter(mj * fy, -mi * fy)
    return np.stack([ax, ay], axis=1)


def internal_force(
    sxx: np.ndarray,
    syy: np.ndarray,
    sxy: np.ndarray,
    concentration: np.ndarray,
    thickness: np.ndarray,
    mass: np.ndarray,
    density: np.ndarray,
    geometry: PairGeometry,
) -> np.ndarray:
    """Internal force on each real parcel, ``m_k R_k / (M_i)_k`` (eqs. 20-21), N.

    The parcel's mass times :func:`internal_acceleration`; this is the
    ``internal_force`` that :meth:`BoundaryTreatment.forces` takes. Its sum over
    all parcels vanishes to round-off without ghosts. Parameters as for
    :func:`internal_acceleration`.

    Returns
    -------
    ndarray, shape (n_real, 2)
        Force, N.
    """
    acc = internal_acceleration(sxx, syy, sxy, concentration, thickness, mass, density, geometry)
    m = np.asarray(mass, dtype=np.float64)[: geometry.n_real]
    return acc * m[:, None]


def internal_resistance(
    sxx: np.ndarray,
    syy: np.ndarray,
    sxy: np.ndarray,
    concentration: np.ndarray,
    thickness: np.ndarray,
    mass: np.ndarray,
    density: np.ndarray,
    geometry: PairGeometry,
) -> np.ndarray:
    """``R_k`` of eq. 19 (force per unit area, ``(M_i)_k`` times the acceleration), N/m^2.

    Parameters as for :func:`internal_acceleration`.

    Returns
    -------
    ndarray, shape (n_real, 2)
        R_k, N/m^2.
    """
    acc = internal_acceleration(sxx, syy, sxy, concentration, thickness, mass, density, geometry)
    rho = np.asarray(density, dtype=np.float64)[: geometry.n_real]
    return acc * rho[:, None]
