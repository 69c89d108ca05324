"""Velocity gradients of each parcel (eqs. 25-28, eq. 27 corrected: see errata)."""

from __future__ import annotations

import numpy as np

from riverice.laws.base import StrainRates
from riverice.sph import _compiled
from riverice.sph.pair_geometry import PairGeometry


def velocity_gradient(
    velocity: np.ndarray, mass: np.ndarray, density: np.ndarray, geometry: PairGeometry
) -> StrainRates:
    """SPH velocity gradient of each real parcel (eqs. 25-28; eq. 27 corrected: see errata).

    ``(du/dx)_k = 1/(M_i)_k sum_j m_j (u_j - u_k) dW_kj/dx_k`` (eq. 25), and
    likewise du/dy (eq. 26), dv/dx (eq. 27, printed with ``1/(M_i)`` and
    ``sum_i``; meant ``1/(M_i)_k`` and ``sum_j``) and dv/dy (eq. 28). The
    gradient is that of the symmetrised kernel ``W_kj`` of eq. 18 with respect
    to ``r_k``. The difference form ``u_j - u_k`` makes a uniform velocity give
    exactly zero; ghosts (indices ``>= n_real``) enter as neighbours ``j``.

    Parameters
    ----------
    velocity : ndarray, shape (n_total, 2)
        Velocities (u, v), m/s (real then ghost).
    mass : ndarray, shape (n_total,)
        Masses m_j, kg.
    density : ndarray, shape (n_total,) or (n_real,)
        Mass densities; only those of the real parcels, ``(M_i)_k``, are used, kg/m^2.
    geometry : PairGeometry
        From :func:`riverice.sph.pair_geometry`.

    Returns
    -------
    StrainRates
        ``dudx, dudy, dvdx, dvdy`` of the real parcels, 1/s.
    """
    g = geometry
    vel = np.asarray(velocity, dtype=np.float64)
    if vel.shape != (g.n_total, 2):
        raise ValueError(f"velocity must have shape ({g.n_total}, 2), got {vel.shape}")
    m = np.asarray(mass, dtype=np.float64)
    if m.shape != (g.n_total,):
        raise ValueError(f"mass must have shape ({g.n_total},), got {m.shape}")
    rho = np.asarray(density, dtype=np.float64)[: g.n_real]
    if rho.shape != (g.n_real,):
        raise ValueError(f"density must have at least {g.n_real} entries, got {rho.shape}")
    if g.backend == "numba":
        u = np.ascontiguousarray(vel[:, 0])
        v = np.ascontiguousarray(vel[:, 1])
        sums = _compiled.scatter_velocity_gradient(g.i, g.j, g.gx, g.gy, u, v, m, g.n_total)
        dudx, dudy, dvdx, dvdy = (s[: g.n_real] / rho for s in sums)
        return StrainRates(dudx=dudx, dudy=dudy, dvdx=dvdx, dvdy=dvdy)
    mi = m[g.i]
    mj = m[g.j]
    # For pair (i, j): i receives m_j (u_j - u_i) dW/dx_i, and j receives
    # m_i (u_i - u_j) dW/dx_j = m_i (u_j - u_i) dW/dx_i, since dW/dx_j = -dW/dx_i.
    du = vel[g.j, 0] - vel[g.i, 0]
    dv = vel[g.j, 1] - vel[g.i, 1]
    out = []
    for d, grad in ((du, g.gx), (du, g.gy), (dv, g.gx), (dv, g.gy)):
        t = d * grad
        out.append(g.scatter(mj * t, mi * t) / rho)
    return StrainRates(dudx=out[0], dudy=out[1], dvdx=out[2], dvdy=out[3])
