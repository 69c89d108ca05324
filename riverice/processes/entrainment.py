"""Entrainment: floes that under-turn at the boom or at the leading edge of the jam.

Criterion (Ashton 1974)
    A floe of thickness t arriving at an obstacle (a boom, or the upstream
    edge of an ice accumulation) in water of depth H turns under and is
    carried beneath it when the approach velocity V exceeds

        V_c = F_c sqrt(g t (1 - s)),   F_c = 2 (1 - t/H) / sqrt(5 - 3 (1 - t/H)^2),

    s = rho_i / rho. Source: G. D. Ashton, "Froude criterion for ice-block
    stability", J. Glaciology 13(68), 307-313 (1974) (the block-thickness
    Froude number; for t/H -> 0, F_c -> sqrt(2)). The formula is quoted as it is
    usually reproduced in river-ice texts; this code was not checked against the
    original paper's typesetting. For t = 0.3 m it gives V_c ~ 0.7 m/s, the
    velocity usually quoted as the practical limit for ice booms.

Where it is applied (the paper's "at floating ice booms or the leading edge")
    * at the boom: parcels within ``boom_distance`` (in smoothing lengths) of a
      boom line on its upstream side;
    * at the leading edge: arrested parcels (speed below ``arrest_fraction``
      times the water speed) that have a moving neighbour upstream (the
      interface between moving and arrested ice; pairs from the step's
      neighbour search).

    For them the approach velocity is the water velocity sampled at the parcel
    (the lower-layer current of the hydrodynamic model), t is the single-layer
    (floe) thickness t_io of the parcel and H the total water depth.

What happens to entrained ice (a choice, documented)
    The model has one surface layer; ice carried under the cover leaves it.
    An entrained parcel is removed (its mass is added to
    ``sim.state.mass_out`` and to :attr:`removed_mass`) and counted as ice that
    passed the boom: the conservative reading for a retention study (under-cover
    transport and deposition, a hanging dam, are not modelled).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.processes.base import (
    PROCESSES,
    Process,
    single_layer_thickness,
    upstream_direction,
)
from riverice.validation import check_floating_ice, check_positive, check_range


def critical_froude_ashton(thickness_ratio: ArrayLike) -> np.ndarray:
    """Ashton's (1974) critical block Froude number F_c(t/H) (module docstring).

    ``F_c = 2 (1 - t/H) / sqrt(5 - 3 (1 - t/H)^2)``; dimensionless; t/H in [0, 1).
    Ratios outside [0, 1] are clipped to it: t/H >= 1 is a floe as thick as the flow
    (F_c = 0: it cannot pass under anything), t/H <= 0 deep water (F_c = sqrt 2).
    NaN is refused.
    """
    raw = np.asarray(thickness_ratio, dtype=np.float64)
    if np.isnan(raw).any():
        raise ValueError("thickness_ratio has NaN; allowed: t/H >= 0 (clipped to [0, 1])")
    r = np.clip(raw, 0.0, 1.0)
    a = 1.0 - r
    return 2.0 * a / np.sqrt(5.0 - 3.0 * a * a)


def critical_entrainment_velocity(thickness: ArrayLike, depth: ArrayLike, rho_ice: float = RHO_ICE,
                                  rho_water: float = RHO_WATER,
                                  gravity: float = GRAVITY) -> np.ndarray:
    """Approach velocity above which a floe under-turns, m/s (Ashton 1974).

    ``V_c = F_c(t/H) sqrt(g t (1 - rho_i/rho))``; ``thickness`` t and ``depth``
    H in m (H = inf: deep water, F_c = sqrt 2).
    """
    t = np.asarray(thickness, dtype=np.float64)
    h = np.asarray(depth, dtype=np.float64)
    rho_water, rho_ice, gravity = check_floating_ice(rho_water, rho_ice, gravity)
    if np.any(~(t >= 0)):
        raise ValueError(f"thickness has {np.atleast_1d(t)[~(np.atleast_1d(t) >= 0)][0].item()!r}; "
                         "allowed: thicknesses >= 0, m")
    if np.any(~(h > 0)):
        raise ValueError(f"depth has {np.atleast_1d(h)[~(np.atleast_1d(h) > 0)][0].item()!r}; "
                         "allowed: depths > 0 (inf: deep water), m")
    ratio = np.where(np.isfinite(h) & (h > 0), t / np.where(h > 0, h, 1.0), 0.0)
    return critical_froude_ashton(ratio) * np.sqrt(gravity * t * (1.0 - rho_ice / rho_water))


@PROCESSES.register("entrainment")
class Entrainment(Process):
    """Floe under-turning at booms and at the jam's leading edge (module docstring).

    Parameters
    ----------
    enabled : bool
        Switch.
    boom_distance : float
        Reach of the boom test, in units of the parcel's smoothing length.
    arrest_fraction : float
        A parcel is arrested when its speed is below this fraction of the water speed.
    at_boom, at_leading_edge : bool
        Which of the two places are tested.
    """

    name = "entrainment"

    def __init__(self, enabled: bool = True, boom_distance: float = 1.5,
                 arrest_fraction: float = 0.2, at_boom: bool = True,
                 at_leading_edge: bool = True) -> None:
        super().__init__(enabled)
        self.boom_distance = check_positive("boom_distance", boom_distance)
        self.arrest_fraction = check_range("arrest_fraction", arrest_fraction, 0.0, 1.0)
        self.at_boom = bool(at_boom)
        self.at_leading_edge = bool(at_leading_edge)

    def parameters(self) -> dict[str, Any]:
        """Constructor parameters."""
        return {"enabled": self.enabled, "boom_distance": self.boom_distance,
                "arrest_fraction": self.arrest_fraction, "at_boom": self.at_boom,
                "at_leading_edge": self.at_leading_edge}

    def candidates(self, sim: Any, water_speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Masks of the parcels at a boom and at the leading edge (module docstring)."""
        p = sim.parcels
        n = p.n
        at_boom = np.zeros(n, dtype=bool)
        if self.at_boom:
            for boom in sim.channel.booms:
                proj = boom.line.project(p.position)
                up = upstream_direction(sim, proj.foot)
                side = np.sum((p.position - proj.foot) * up, axis=1) >= 0.0
                at_boom |= side & (proj.distance <= self.boom_distance * p.smoothing_length)
        edge = np.zeros(n, dtype=bool)
        problem = getattr(sim, "last_problem", None)
        if self.at_leading_edge and problem is not None and problem.geometry is not None:
            speed = np.hypot(p.velocity[:, 0], p.velocity[:, 1])
            arrested = speed < self.arrest_fraction * water_speed
            g = problem.geometry
            real = (g.i < n) & (g.j < n)
            i, j = g.i[real], g.j[real]
            if i.size and problem.parcels is p and p.n == n:
                up = upstream_direction(sim, p.position)
                # pair vector from i to j: j is upstream of i when (x_j - x_i).up_i > 0
                dij = p.position[j] - p.position[i]
                j_up_of_i = np.sum(dij * up[i], axis=1) > 0
                moving = ~arrested
                hit_i = arrested[i] & moving[j] & j_up_of_i
                hit_j = arrested[j] & moving[i] & ~j_up_of_i
                edge[i[hit_i]] = True
                edge[j[hit_j]] = True
        return at_boom, edge

    def apply(self, sim: Any, dt: float) -> None:
        """Remove the parcels at a boom or leading edge whose water speed exceeds V_c."""
        p = sim.parcels
        if p.n == 0:
            return
        water = sim.hydrodynamics.sample(p.position, sim.time)
        vw = np.hypot(np.asarray(water.u), np.asarray(water.v))
        at_boom, edge = self.candidates(sim, vw)
        # no water under the parcel (a dry bank of a FunctionCurrent, depth <= 0): there is
        # nothing to pass under, so it is never entrained (V_c = inf there)
        depth = np.broadcast_to(np.asarray(water.depth, dtype=np.float64), (p.n,))
        wet = depth > 0
        vc = np.full(p.n, np.inf)
        vc[wet] = critical_entrainment_velocity(single_layer_thickness(p)[wet], depth[wet],
                                                rho_ice=sim.rho_ice)
        fast = vw > vc
        boom_hit, edge_hit = at_boom & fast, edge & fast & ~at_boom
        if boom_hit.any():
            self.remove_parcels(sim, boom_hit | edge_hit, "entrained at boom and leading edge"
                                if edge_hit.any() else "entrained at boom")
        elif edge_hit.any():
            self.remove_parcels(sim, edge_hit, "entrained at leading edge")
