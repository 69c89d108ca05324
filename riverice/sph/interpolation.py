"""Kernel interpolation of a particle field (eq. 16, corrected: see errata)."""

from __future__ import annotations

import numpy as np

from riverice.kernels.base import Kernel
from riverice.sph import _compiled
from riverice.sph.pair_geometry import PairGeometry


def interpolate(
    field: np.ndarray, mass: np.ndarray, density: np.ndarray, geometry: PairGeometry
) -> np.ndarray:
    """Kernel estimate of ``field`` at each real parcel (eq. 16, corrected: see errata).

    ``f~_k = f_k m_k / M_k W(0, l_k) + sum_j f_j m_j / M_j W_kj``: eq. 16 with the
    sum over ``j`` (the paper prints ``sum_i``), evaluated at ``r_k`` with the
    symmetrised kernel of eq. 18, self term included. With ``field = density`` it
    reproduces :func:`riverice.sph.mass_density` exactly.

    Parameters
    ----------
    field : ndarray, shape (n_total,) or (n_total, c)
        Values f_j at the particles (real then ghost), any unit.
    mass : ndarray, shape (n_total,)
        Masses m_j, kg.
    density : ndarray, shape (n_total,)
        Mass densities M_j, kg/m^2 (ghosts: those of their real images).
    geometry : PairGeometry
        From :func:`riverice.sph.pair_geometry`.

    Returns
    -------
    ndarray, shape (n_real,) or (n_real, c)
        The interpolated field, in the unit of ``field``.
    """
    g = geometry
    f = np.asarray(field, dtype=np.float64)
    if f.shape[:1] != (g.n_total,):
        raise ValueError(f"field must have {g.n_total} rows, got shape {f.shape}")
    vol = _volume(mass, density, g.n_total)
    if f.ndim == 1:
        return _interpolate_1d(f, vol, g)
    flat = f.reshape(g.n_total, -1)
    cols = [_interpolate_1d(flat[:, c], vol, g) for c in range(flat.shape[1])]
    return np.stack(cols, axis=1).reshape((g.n_real,) + f.shape[1:])


def _volume(mass: np.ndarray, density: np.ndarray, n_total: int) -> np.ndarray:
    m = np.asarray(mass, dtype=np.float64)
    rho = np.asarray(density, dtype=np.float64)
    if m.shape != (n_total,) or rho.shape != (n_total,):
        raise ValueError(
            f"mass and density must have shape ({n_total},), got {m.shape} and {rho.shape}"
        )
    return m / rho


def _interpolate_1d(f: np.ndarray, vol: np.ndarray, g: PairGeometry) -> np.ndarray:
    a = f * vol
    if g.backend == "numba":
        out = _compiled.scatter_weighted(g.i, g.j, g.w, a, g.n_total)[: g.n_real]
    else:
        out = g.scatter(a[g.j] * g.w, a[g.i] * g.w)
    out += a[: g.n_real] * g.w_self
    return out


def interpolate_at_points(
    points: np.ndarray,
    positions: np.ndarray,
    field: np.ndarray,
    mass: np.ndarray,
    density: np.ndarray,
    smoothing_length: np.ndarray | float,
    kernel: Kernel,
    point_index: np.ndarray,
    parcel_index: np.ndarray,
) -> np.ndarray:
    """Kernel estimate of ``field`` at arbitrary points (eq. 16, corrected: see errata).

    ``f~(x_p) = sum_j f_j m_j / M_j W(x_p - r_j, l_j)``, with each parcel's own
    smoothing length (a point has none, so the kernel is not symmetrised). With
    ``field = density`` this is the continuous density field
    ``M(x) = sum_j m_j W(x - r_j, l_j)``, whose integral over the plane is
    ``sum_j m_j`` times the kernel's normalisation.

    Parameters
    ----------
    points : ndarray, shape (q, 2)
        Where to evaluate, m.
    positions : ndarray, shape (n, 2)
        Parcel positions r_j, m.
    field, mass, density : ndarray, shape (n,)
        f_j (any unit), m_j (kg), M_j (kg/m^2).
    smoothing_length : float or ndarray, shape (n,)
        l_j, m.
    kernel : Kernel
        The smoothing kernel.
    point_index, parcel_index : ndarray of int, shape (p,)
        Candidate (point, parcel) pairs, e.g. every parcel within
        ``kernel.support * l_j`` of the point; pairs outside the kernel's support
        contribute zero.

    Returns
    -------
    ndarray, shape (q,)
        The interpolated field at the points.
    """
    pts = np.asarray(points, dtype=np.float64)
    pos = np.asarray(positions, dtype=np.float64)
    n = pos.shape[0]
    vol = _volume(mass, density, n)
    f = np.asarray(field, dtype=np.float64)
    if f.shape != (n,):
        raise ValueError(f"field must have shape ({n},), got {f.shape}")
    l = np.broadcast_to(np.asarray(smoothing_length, dtype=np.float64), (n,))
    p = np.asarray(point_index, dtype=np.intp)
    s = np.asarray(parcel_index, dtype=np.intp)
    dx = pts[p, 0] - pos[s, 0]
    dy = pts[p, 1] - pos[s, 1]
    r = np.hypot(dx, dy)
    w = kernel.value(dx, dy, r, l[s])
    return np.bincount(p, weights=(f * vol)[s] * w, minlength=pts.shape[0])
