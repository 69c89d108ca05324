"""SPH operators over pair arrays: eqs. 16, 18, 20-21 and 25-28 of Shen, Su & Liu (2000).

Workflow for one step::

    radius = kernel.search_radius(l)                      # m, per particle
    pairs = search.pairs(positions, radius, window=kernel.window)
    geom = pair_geometry(positions, l, pairs, kernel, n_real=n_real)   # once per step
    M = mass_density(mass, geom)                          # eq. 18, kg/m^2
    rates = velocity_gradient(velocity, mass, M_all, geom)  # eqs. 25-28 -> StrainRates
    acc = internal_acceleration(sxx, syy, sxy, N, t, mass, M_all, geom)  # eqs. 20-21, m/s^2
    force = internal_force(...)                           # same, times m_k: N

Every sum runs over the unordered pairs ``(i, j)`` of any neighbour search
(each pair once, ``i != j``) and is scattered onto both members; self terms
are added where the equation has them (eqs. 16 and 18). Two implementations
give the same numbers to round-off (tested): ``backend="numpy"`` (gathers and
``np.bincount``, the readable reference) and ``backend="numba"`` (fused
compiled loops, the default), chosen once in :func:`pair_geometry` and
followed by every operator. ``NUMBA_DISABLE_JIT=1`` runs the numba path as
plain Python.

Ghost particles (method of images, section 3.3)
-----------------------------------------------
Ghosts are extra particles that contribute to the sums of the real parcels
but are not updated themselves. Pass the real parcels first and the ghosts
after them, in every per-particle array (positions, smoothing lengths,
masses, densities, velocities, stresses, N, t), and give the number of real
parcels as ``n_real`` to :func:`pair_geometry`. The neighbour search runs over
the concatenated positions; pairs between two ghosts are dropped. Every
operator returns rows for the ``n_real`` real parcels only. The ghosts'
values (velocity with the normal component reversed, sxy reversed, same mass,
density, N, t) are the boundary treatment's business.

Units: SI throughout (m, s, kg, Pa); the stress is per unit thickness
(Pa), so that ``sigma N t`` is a force per unit length (N/m).
"""

from riverice.sph.density import mass_density
from riverice.sph.internal_force import (
    internal_acceleration,
    internal_force,
    internal_resistance,
)
from riverice.sph.interpolation import interpolate, interpolate_at_points
from riverice.sph.pair_geometry import PairGeometry, drop_ghost_pairs, pair_geometry
from riverice.sph.velocity_gradient import velocity_gradient

__all__ = [
    "PairGeometry",
    "drop_ghost_pairs",
    "internal_acceleration",
    "internal_force",
    "internal_resistance",
    "interpolate",
    "interpolate_at_points",
    "mass_density",
    "pair_geometry",
    "velocity_gradient",
]
