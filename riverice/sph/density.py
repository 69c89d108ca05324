"""Mass density by summation (eq. 18)."""

from __future__ import annotations

import numpy as np

from riverice.sph import _compiled
from riverice.sph.pair_geometry import PairGeometry


def mass_density(mass: np.ndarray, geometry: PairGeometry) -> np.ndarray:
    """Two-dimensional mass density of each real parcel (eq. 18), kg/m^2.

    ``M_k = m_k W(0, l_k) + sum_j m_j W_kj`` with the symmetrised kernel
    ``W_kj = [W(r_kj, l_k) + W(r_kj, l_j)] / 2``; the self term ``j = k`` is
    included (for it ``W_kk = W(0, l_k)``). Ghost particles (indices
    ``>= geometry.n_real``) contribute their mass to their real neighbours.

    Parameters
    ----------
    mass : ndarray, shape (n_total,)
        Particle masses m, kg (real then ghost).
    geometry : PairGeometry
        From :func:`riverice.sph.pair_geometry`.

    Returns
    -------
    ndarray, shape (n_real,)
        M_k, kg/m^2.
    """
    m = np.asarray(mass, dtype=np.float64)
    if m.shape != (geometry.n_total,):
        raise ValueError(f"mass must have shape ({geometry.n_total},), got {m.shape}")
    g = geometry
    if g.backend == "numba":
        out = _compiled.scatter_weighted(g.i, g.j, g.w, m, g.n_total)[: g.n_real]
    else:
        out = g.scatter(m[g.j] * g.w, m[g.i] * g.w)
    out += m[: g.n_real] * g.w_self
    return out
