"""The integrator contract: from the forces of one step to new velocities and positions.

The :class:`~riverice.simulation.Simulation` evaluates everything that does
not depend on the new velocity (pairs, density, strain rates, stress, forces)
and hands it to the integrator as a :class:`StepProblem`. The integrator picks
the time step (eq. 36) and advances the parcels: velocity from V^(n-1/2) to
V^(n+1/2), then positions with eq. 35. All quantities SI.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from riverice.laws.base import ConstitutiveLaw, StrainRates
from riverice.parcels import Parcels
from riverice.registry import Registry
from riverice.sph.pair_geometry import PairGeometry
from riverice.validation import check_positive


@dataclass
class StepProblem:
    """Everything an integrator needs for one step, at time t^n.

    Per-parcel arrays have ``n`` rows (real parcels); arrays named ``*_all``
    have ``n_total`` rows (real parcels, then ghosts).

    Attributes
    ----------
    parcels : Parcels
        The state at t^n (positions) and t^(n-1/2) (velocities); updated in place.
    geometry : PairGeometry
        Pairs with the symmetrised kernel (real + ghosts).
    mass_all, density_all, concentration_all, thickness_all : ndarray, (n_total,)
        m (kg), M (kg/m^2), N, t (m) of real parcels and ghosts.
    ghost_source : ndarray of int, (n_ghost,)
        Real parcel mirrored by each ghost.
    ghost_reflection : ndarray, (n_ghost, 2, 2)
        Reflection R = I - 2 n n^T of each ghost (velocity v* = R v, stress S* = R S R);
        zero for fixed particles (velocity zero).
    rates : StrainRates
        Velocity gradient at t^n from V^(n-1/2) (eqs. 25-28), 1/s.
    pressure : ndarray, (n,)
        Ice strength P (eq. 7), Pa.
    stress : tuple of ndarray
        (sxx, syy, sxy) from the law, Pa.
    internal_acceleration : ndarray, (n, 2)
        R/M of eqs. 20-21, m/s^2.
    other_acceleration : ndarray, (n, 2)
        Wind drag, gravity, boundary forces and the zig-zag damping divided by
        M, frozen over the step, m/s^2.
    water_velocity : ndarray, (n, 2)
        Current V_w at the parcels, m/s.
    drag_factor : ndarray, (n,)
        ``N rho C_w / M`` (1/m): water-drag acceleration = factor |V_w - V| (V_w - V).
    bed_friction : ndarray, (n,)
        Largest bed-friction deceleration |F_G|/M of grounded parcels (eq. 37), m/s^2.
    sound_speed : ndarray, (n,)
        Ice sound speed c_k of eq. 36, m/s.
    law : ConstitutiveLaw
        The law (the implicit integrator asks it for viscosities).
    damping_rate : float
        1/tau of the zig-zag damping (0 = off), 1/s.
    held : ndarray of bool, (n,)
        Parcels held at rest (stopped by the critical stoppage).
    dt_previous : float
        The previous step, s (``nan`` at the first step).
    wall_contacts : tuple or None
        Coulomb wall contacts for an integrator that solves the stick-slip
        itself (``solves_wall_friction``): ``(parcel, tangent, capacity)``,
        parcel index (k,), unit wall tangent (k, 2), ``F_N tan(phi_B)`` (k,), N
        (eq. 40). None: the boundary friction is in ``other_acceleration``.
    wall_friction : ndarray or None
        The friction force the integrator applied at those contacts, (n, 2), N.
    ghost_stress_source, ghost_stress_reflection : ndarray or None
        Parcel s and map R of each ghost's stress ``S* = R S_s R^T`` where it
        differs from the velocity map (a fixed particle that carries its
        parcel's stress: R = I with zero velocity; see
        :meth:`riverice.boundaries.base.Ghosts.stress_maps`). None (default):
        ``ghost_source`` and ``ghost_reflection``. Read them through
        :meth:`ghost_stress_map`.
    """

    parcels: Parcels
    geometry: PairGeometry
    mass_all: np.ndarray
    density_all: np.ndarray
    concentration_all: np.ndarray
    thickness_all: np.ndarray
    ghost_source: np.ndarray
    ghost_reflection: np.ndarray
    rates: StrainRates
    pressure: np.ndarray
    stress: tuple
    internal_acceleration: np.ndarray
    other_acceleration: np.ndarray
    water_velocity: np.ndarray
    drag_factor: np.ndarray
    bed_friction: np.ndarray
    sound_speed: np.ndarray
    law: ConstitutiveLaw
    damping_rate: float = 0.0
    held: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    dt_previous: float = float("nan")
    wall_contacts: tuple | None = None
    wall_friction: np.ndarray | None = None
    ghost_stress_source: np.ndarray | None = None
    ghost_stress_reflection: np.ndarray | None = None

    def ghost_stress_map(self) -> tuple[np.ndarray, np.ndarray]:
        """``(s, R)`` of each ghost's stress ``S* = R S_s R^T``, shapes (n_ghost,), (n_ghost, 2, 2).

        Returns
        -------
        tuple of ndarray
            The stress source and map; ``ghost_source`` and ``ghost_reflection``
            when no separate stress map was given.
        """
        if self.ghost_stress_source is None or self.ghost_stress_reflection is None:
            return self.ghost_source, self.ghost_reflection
        return self.ghost_stress_source, self.ghost_stress_reflection

    def drag_acceleration(self, velocity: np.ndarray) -> np.ndarray:
        """Water-drag acceleration of eqs. 31-32 divided by M for ``velocity``, m/s^2."""
        rel = self.water_velocity - velocity
        mag = np.hypot(rel[:, 0], rel[:, 1])
        return (self.drag_factor * mag)[:, None] * rel

    def frozen_acceleration(self) -> np.ndarray:
        """Internal plus other accelerations, frozen over the step, m/s^2."""
        return self.internal_acceleration + self.other_acceleration


def sound_speed(pressure: np.ndarray, concentration: np.ndarray, thickness: np.ndarray,
                density: np.ndarray, max_concentration: float, exponent: float) -> np.ndarray:
    """Ice sound speed c_k used in eq. 36, m/s.

    The paper does not define c_k. The internal force is the gradient of
    ``Pi = P N t`` (eqs. 20-21 with sigma ~ -P), so small disturbances of the
    mass density M travel at ``c^2 = dPi/dM``. With eq. 7 (P proportional to
    t (N/N_max)^j) and M = rho_i N t this gives

    - below N_max (t = t_io fixed, N = M/(rho_i t_io)): ``Pi ~ N^(j+1)``, so
      ``c^2 = (j + 1) P N t / M``;
    - at N_max (mechanical thickening, t = M/(rho_i N_max)): ``Pi ~ t^2``, so
      ``c^2 = 2 P N t / M``.

    In the Fig. 3 jam (t ~ 1.6 m) c ~ 2.8 m/s.
    """
    gamma = np.where(concentration < max_concentration * (1 - 1e-12), exponent + 1.0, 2.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        c2 = gamma * pressure * concentration * thickness / density
    return np.sqrt(np.maximum(np.nan_to_num(c2), 0.0))


def courant_time_step(smoothing_length: np.ndarray, speed: np.ndarray,
                      acceleration: np.ndarray, sound: np.ndarray, beta: float) -> float:
    """Eq. 36: ``min_k beta min(sqrt(l_k/|a_k|), l_k/(|v_k| + c_k))``, s (beta > 0)."""
    beta = check_positive("beta", beta)
    a = np.hypot(acceleration[:, 0], acceleration[:, 1])
    with np.errstate(divide="ignore"):
        t1 = np.sqrt(smoothing_length / a)
        t2 = smoothing_length / (speed + sound)
    if smoothing_length.size == 0:
        return float("inf")
    return float(beta * min(np.min(t1), np.min(t2)))


def leapfrog_positions(position: np.ndarray, v_old: np.ndarray, v_new: np.ndarray,
                       dt: float) -> np.ndarray:
    """Eq. 35: ``r^(n+1) = r^n + dt (V^(n-1/2) + V^(n+1/2)) / 2``, m."""
    return position + dt * 0.5 * (v_old + v_new)


class Integrator(ABC):
    """Advance the parcels one step: time step (eq. 36), velocity, positions (eq. 35).

    Parameters
    ----------
    courant : float
        beta of eq. 36 (paper: 1.0).
    max_time_step : float
        Upper bound on dt, s.
    max_growth : float
        dt may grow at most by this factor from one step to the next.

    Attributes
    ----------
    solves_wall_friction : bool
        True for an integrator that solves the Coulomb stick-slip of the wall
        contacts itself (``StepProblem.wall_contacts``); False (default): the
        boundary treatment's explicit friction force is used.

    Notes
    -----
    These parameters are common to all integrators.
    """

    solves_wall_friction: bool = False

    def __init__(self, courant: float = 1.0, max_time_step: float = 60.0,
                 max_growth: float = 1.5) -> None:
        from riverice.validation import check_positive

        self.courant = check_positive("courant", courant)
        self.max_time_step = check_positive("max_time_step", max_time_step)
        self.max_growth = check_positive("max_growth", max_growth)
        if self.max_growth < 1.0:
            raise ValueError(f"max_growth = {max_growth!r}; must be >= 1")

    @abstractmethod
    def time_step(self, problem: StepProblem) -> float:
        """Stable time step for this integrator, s."""

    @abstractmethod
    def new_velocity(self, problem: StepProblem, dt: float) -> np.ndarray:
        """V^(n+1/2) of every parcel, shape (n, 2), m/s (held parcels: 0)."""

    def limit(self, dt: float, problem: StepProblem) -> float:
        """Apply ``max_time_step`` and ``max_growth`` to a proposed dt."""
        dt = min(dt, self.max_time_step)
        if np.isfinite(problem.dt_previous):
            dt = min(dt, self.max_growth * problem.dt_previous)
        return float(dt)

    def advance(self, problem: StepProblem, dt: float) -> np.ndarray:
        """Update velocities and positions of ``problem.parcels`` in place (eq. 35).

        Returns the old positions (for the boundary constraint).
        """
        p = problem.parcels
        v_old = p.velocity.copy()
        v_new = self.new_velocity(problem, dt)
        if problem.held.size:
            v_new[problem.held] = 0.0
        old = p.position.copy()
        p.position = leapfrog_positions(p.position, v_old, v_new, dt)
        p.velocity = v_new
        return old

    def memory(self) -> object:
        """What the integrator carries from step to step besides the parcels (None: nothing).

        The simulator saves it before a step and gives it back to
        :meth:`restore_memory` when it takes the step again with a smaller time step.
        """
        return None

    def restore_memory(self, memory: object) -> None:
        """Put back what :meth:`memory` returned before a rejected step (base: nothing)."""
        del memory  # the base integrator remembers nothing between steps

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in vars(self).items() if not k.startswith("_"))
        return f"{type(self).__name__}({params})"


INTEGRATORS: Registry[Integrator] = Registry("integrator")
