"""The ice simulator: one SPH step of the paper's ice dynamics, composed from replaceable parts.

A :class:`Simulation` composes a kernel, a neighbour search, a constitutive
law, a boundary treatment, a hydrodynamic model and an integrator (each by
registry name or as an instance) with a :class:`~riverice.geometry.channel.Channel`
(banks, booms), an optional :class:`~riverice.inflow.IceInflow` and the outflow
section. Its whole evolving state is explicit: the parcels (all per-parcel
arrays, including the stoppage memory), the time, the step count, the boom
load records and the inflow/outflow accounting; nothing random.

Order of operations in :meth:`Simulation.step` (state at t^n, velocities at t^(n-1/2)):

1. ghosts: ``boundary.ghosts(parcels, walls)`` (images of parcels near banks and booms);
2. neighbour search over parcels + ghosts with the kernel's radius and window;
3. pair geometry with the symmetrised kernel W_kj (eq. 18);
4. mass density M (eq. 18); concentration N = M/(rho_i t_io) capped at N_max and
   mechanical thickening t = M/(rho_i N_max) above the cap (section 3.1);
   ghosts take their parcel's M, N, t;
5. strain rates (eqs. 25-28) from V^(n-1/2), ghost velocities mirrored;
6. ice strength P (eq. 7) and stress via the law (eqs. 5-6, 22-24, stoppage eq. 50);
   ghost stresses mirrored (S* = R S R);
7. internal force (eqs. 20-21);
8. external forces: water sampled from the hydrodynamics; drag (eqs. 31-32),
   wind (29-30), gravity (33-34), bed friction of grounded parcels (37);
   zig-zag damping (pitfall 2);
9. boundary forces (bank friction, eq. 40) from the boundary treatment;
10. time step (eq. 36, the integrator's own limits and the boundary treatment's
    ``max_time_step``) and integration: V^(n+1/2) (RK4 drag or implicit; an
    integrator with ``solves_wall_friction`` takes the Coulomb stick-slip of the
    wall contacts of a ``stick_slip`` boundary), bed friction rule (38-39),
    positions (eq. 35); stopped parcels are held at rest except those whose rest
    the wall friction governs (``BoundaryTreatment.friction_governed``) and,
    under a law that ``releases_on_load``, those it releases because the hold
    would carry more than their own drag (``ConstitutiveLaw.release_loaded``);
    the moved parcels are checked at once (NaN or faster than ``max_speed``), and
    an unbounded move is taken again from the step's start with half the time
    step, up to ``max_step_halvings`` times (``state.rejected_steps``), before the
    run stops with :class:`SimulationError`;
11. constraints: the boundary treatment's crossing guard, then the wall
    stand-off (pitfall 4: no parcel nearer a wall than half its nearest
    neighbour distance, so it cannot sit on its own image);
12. smoothing-length update (eqs. 41-42, with a floor: pitfall 3);
13. outflow (parcels crossing the outflow section are removed and accounted),
    then inflow (new rows at free-drift velocity);
14. boom loads recorded; the hydrodynamics advanced by the time gained since the
    last coupling, every step or once per ``coupling_interval``; time and step count;
15. stability check again (NaN or unbounded velocity, now of the inflow's parcels too:
    :class:`SimulationError` naming step, parcel and quantity, with the last good
    state kept; the inflow's pending volume and a water model already advanced are
    not rolled back, so a caller who steps again after this late failure continues
    from a slightly different state);
16. observers notified.
"""

from __future__ import annotations

import inspect
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace

import numpy as np

import riverice.methods  # noqa: F401  (fills the registries)
from riverice.boundaries.base import BOUNDARIES, BoundaryTreatment, Ghosts
from riverice.constants import RHO_ICE
from riverice.forces import ExternalForces, bed_friction_magnitude, zigzag_damping
from riverice.geometry.channel import Channel
from riverice.geometry.checks import check_parcels_inside
from riverice.geometry.polyline import Polyline
from riverice.hydro.base import HYDRODYNAMICS, Hydrodynamics
from riverice.inflow import IceInflow, IceOutflow, free_drift_velocity
from riverice.integrators.base import INTEGRATORS, Integrator, StepProblem, sound_speed
from riverice.integrators.smoothing import update_smoothing_length
from riverice.kernels.base import KERNELS, Kernel
from riverice.kernels.contract import check_kernel
from riverice.laws.base import LAWS, ConstitutiveLaw, StrainRates
from riverice.laws.contract import checked_output
from riverice.neighbours.base import NEIGHBOUR_SEARCHES, NeighbourSearch, check_search_output
from riverice.parcels import Parcels
from riverice.sph import (
    drop_ghost_pairs,
    internal_acceleration,
    mass_density,
    pair_geometry,
    velocity_gradient,
)
from riverice.validation import check_finite_array, check_positive, check_positive_array


class SimulationError(RuntimeError):
    """A run went unstable.

    Attributes
    ----------
    step : int
        Step at which the problem appeared.
    parcel : int
        Index (and ``parcel_id``: stable id) of the first offending parcel.
    quantity : str
        What went wrong, e.g. ``"velocity"`` (NaN) or ``"speed"`` (unbounded).
    last_good_state : SimulationState
        Copy of the state before the failed step.
    """

    def __init__(self, message: str, step: int, parcel: int, parcel_id: int, quantity: str,
                 last_good_state: SimulationState) -> None:
        super().__init__(message)
        self.step = step
        self.parcel = parcel
        self.parcel_id = parcel_id
        self.quantity = quantity
        self.last_good_state = last_good_state


@dataclass
class SimulationState:
    """The evolving state of a run (what a checkpoint must hold).

    Attributes
    ----------
    parcels : Parcels
        All per-parcel arrays.
    time : float
        Simulated time, s.
    step_count : int
        Steps taken.
    dt_previous : float
        Last time step, s (``nan`` before the first).
    mass_in, mass_out : float
        Ice mass that entered (inflow) and left (outflow), kg.
    inflow_pending_volume : float
        Ice volume accumulated at the inflow but not yet released, m^3.
    water_lag : float
        Ice time not yet handed to the hydrodynamics (coupling interval), s.
    boom_crossings : int
        Parcel moves that went through a boom line (a boom holds all ice, so this
        stays 0 unless the boundary treatment lets ice through: pitfall of the
        repulsive and fixed-particle walls, section 3.3).
    bank_escapes : int
        Parcels removed because they left the channel through a bank (not through
        the outflow section or back through the inflow line); their mass is in
        ``mass_out``, with that of all ice removed.
    mass_out_banks, mass_out_upstream : float
        The parts of ``mass_out`` that left through a bank and back through the
        inflow line, kg (the rest left at the outflow section, or was removed by a
        process such as entrainment, which keeps its own account).
    rejected_steps : int
        Steps taken again with half the time step because the new velocities were
        not finite or faster than ``max_speed`` (see :class:`Simulation`,
        ``max_step_halvings``).
    """

    parcels: Parcels
    time: float = 0.0
    step_count: int = 0
    dt_previous: float = float("nan")
    mass_in: float = 0.0
    mass_out: float = 0.0
    inflow_pending_volume: float = 0.0
    water_lag: float = 0.0
    boom_crossings: int = 0
    bank_escapes: int = 0
    mass_out_banks: float = 0.0
    mass_out_upstream: float = 0.0
    rejected_steps: int = 0
    extra: dict = field(default_factory=dict)

    def copy(self) -> SimulationState:
        """Deep copy."""
        return replace(self, parcels=self.parcels.copy(), extra=dict(self.extra))


def concentration_and_thickness(density: np.ndarray, single_layer_thickness: np.ndarray,
                                max_concentration: float, rho_ice: float = RHO_ICE
                                ) -> tuple[np.ndarray, np.ndarray]:
    """Concentration and thickness from the mass density (section 3.1).

    ``N = M / (rho_i t_io)`` capped at N_max; where the cap is reached the ice
    thickens mechanically, ``t = M / (rho_i N_max)``; elsewhere ``t = t_io``.

    Returns
    -------
    (N, t) : tuple of ndarray
        Dimensionless and m.
    """
    n_raw = density / (rho_ice * single_layer_thickness)
    capped = n_raw >= max_concentration
    conc = np.where(capped, max_concentration, n_raw)
    thick = np.where(capped, density / (rho_ice * max_concentration), single_layer_thickness)
    return conc, thick


def reflection_from_ghosts(ghosts: Ghosts, positions: np.ndarray) -> np.ndarray:
    """Reflection matrices R = I - 2 n n^T of each ghost, (n_ghost, 2, 2).

    The wall normal n is along the line from the ghost to its parcel (an image
    lies on the wall normal through its parcel).
    """
    if ghosts.n == 0:
        return np.zeros((0, 2, 2))
    d = positions[ghosts.source] - ghosts.position
    r = np.hypot(d[:, 0], d[:, 1])
    nrm = np.where(r[:, None] > 0, d / np.where(r > 0, r, 1.0)[:, None], [1.0, 0.0])
    eye = np.eye(2)[None, :, :]
    return eye - 2.0 * nrm[:, :, None] * nrm[:, None, :]


def _mirror_stress(r: np.ndarray, sxx, syy, sxy):
    a, b, c = r[:, 0, 0], r[:, 0, 1], r[:, 1, 1]
    gxx = a * a * sxx + 2 * a * b * sxy + b * b * syy
    gyy = b * b * sxx + 2 * b * c * sxy + c * c * syy
    gxy = a * b * sxx + (a * c + b * b) * sxy + b * c * syy
    return gxx, gyy, gxy


_CARRIED = ("concentration", "thickness", "pressure")
"""Scalar fields a fixed particle with a ``stress_source`` takes from its parcel."""


class _GhostState:
    """The fields of :meth:`Ghosts.refreshed` one at a time, for one evaluation.

    :meth:`Simulation.evaluate` needs the ghost state three times (after the
    density, after the stress), each time only a few fields. This computes
    the image mask, the sources and the maps R once and then each field on
    demand with the same expressions as :meth:`Ghosts.refreshed` (same
    numbers). A :class:`Ghosts` subclass that overrides ``refreshed`` is
    honoured: then every field comes from its ``refreshed``.
    """

    def __init__(self, ghosts: Ghosts, parcels: Parcels) -> None:
        self.ghosts = ghosts
        self.parcels = parcels
        self.custom = type(ghosts).refreshed is not Ghosts.refreshed
        src = np.asarray(ghosts.source, dtype=np.intp)
        self.image = src >= 0
        self.src = src[self.image]
        self.reflection_all = ghosts.reflections(parcels.position)
        self.r = self.reflection_all[self.image]
        # fixed particles that carry their parcel's state (Ghosts.stress_source)
        self.copy = ghosts.copies()
        self.copy_src = ghosts.stress_source[self.copy]
        self.stress_source_all, self.stress_map_all = ghosts.stress_maps(parcels.position)

    def _pick(self, own: np.ndarray, theirs: np.ndarray) -> np.ndarray:
        out = np.array(own, dtype=np.float64, copy=True)
        out[self.image] = theirs
        return out

    def scalar(self, name: str) -> np.ndarray:
        """Ghost values of the parcel field ``name`` (mass, density, ...)."""
        if self.custom:
            return getattr(self.ghosts.refreshed(self.parcels), name)
        out = self._pick(getattr(self.ghosts, name), getattr(self.parcels, name)[self.src])
        if name in _CARRIED and self.copy.any():
            out[self.copy] = getattr(self.parcels, name)[self.copy_src]
        return out

    def velocity(self) -> np.ndarray:
        """Ghost velocities ``R v``, m/s."""
        if self.custom:
            return self.ghosts.refreshed(self.parcels).velocity
        mirrored = np.einsum("gab,gb->ga", self.r, self.parcels.velocity[self.src])
        return self._pick(self.ghosts.velocity, mirrored)

    def stress(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ghost stresses ``R S R^T`` (sxx, syy, sxy), Pa."""
        if self.custom:
            g = self.ghosts.refreshed(self.parcels)
            return g.sxx, g.syy, g.sxy
        p, s = self.parcels, self.src
        stress = np.empty((s.size, 2, 2))
        stress[:, 0, 0] = p.sxx[s]
        stress[:, 1, 1] = p.syy[s]
        stress[:, 0, 1] = stress[:, 1, 0] = p.sxy[s]
        m = np.einsum("gab,gbc,gdc->gad", self.r, stress, self.r)
        g = self.ghosts
        out = (self._pick(g.sxx, m[:, 0, 0]), self._pick(g.syy, m[:, 1, 1]),
               self._pick(g.sxy, m[:, 0, 1]))
        if self.copy.any():
            for a, name in zip(out, ("sxx", "syy", "sxy"), strict=True):
                a[self.copy] = getattr(p, name)[self.copy_src]
        return out


def _extended(line: Polyline, relative: float = 1e-6) -> Polyline:
    """``line`` with its end segments lengthened by ``relative`` of its length (at least
    1e-6 m) at both ends, for crossing tests that must not tie at its end points."""
    v = np.array(line.vertices, dtype=np.float64, copy=True)
    eps = max(relative * float(line.length), 1e-6)
    for end, inner in ((0, 1), (-1, -2)):
        d = v[end] - v[inner]
        norm = float(np.hypot(*d))
        if norm > 0:
            v[end] = v[end] + eps * d / norm
    return Polyline(v)


def _one_material_constant(name: str, given: float | None, default: float,
                           parts: dict[str, object], unit: str) -> float:
    """The value of material constant ``name`` that every part holding one agrees on.

    ``given`` (the simulation's keyword) wins over the parts' values only if they are
    equal; with ``given`` None the first part's value is taken (``default`` if none has
    one). Raises ValueError naming every part and value when they differ.
    """
    values = {k: float(getattr(v, name)) for k, v in parts.items()
              if v is not None and getattr(v, name, None) is not None}
    if given is not None:
        values = {"Simulation": float(given), **values}
    if not values:
        return default
    first = next(iter(values.values()))
    if any(not np.isclose(v, first, rtol=1e-12, atol=0.0) for v in values.values()):
        listed = ", ".join(f"{k} {v!r}" for k, v in values.items())
        raise ValueError(
            f"{name} differs between the parts of the simulation: {listed}"
            f"{' ' + unit if unit else ''}; it is one material constant, allowed: the "
            "same value for every part (give it to each, or leave the Simulation's to "
            "the law's)")
    return first if given is None else float(given)


def _resolve(registry, value, family: str, base: type, **material: float | None):
    """The part ``value`` (a registered name or an instance of ``base``).

    A part made here from its name gets the Simulation's material constants
    (``material``: rho_ice, max_concentration; None: not given) that its
    constructor takes, so that ``Simulation(..., rho_ice=900)`` holds with the
    default parts; an instance the user built is taken as it is.
    """
    if isinstance(value, str):
        takes = inspect.signature(registry.get(value)).parameters
        return registry.create(value, **{k: v for k, v in material.items()
                                         if v is not None and k in takes})
    if isinstance(value, base):
        return value
    known = ", ".join(registry.available())
    raise ValueError(f"{family} = {value!r}; give a registered name ({known}) or a "
                     f"{base.__name__} instance")


class Simulation:
    """SPH river-ice simulation (Shen, Su & Liu 2000), ice side.

    Parameters
    ----------
    parcels : Parcels
        Initial ice parcels (inside the channel, N <= N_max, mass and thickness > 0).
    channel : Channel
        Banks, booms, inflow and outflow sections.
    kernel, neighbour_search, law, boundary, hydrodynamics, integrator : str or instance
        Methods by registry name or as configured instances (defaults:
        ``"gaussian"``, ``"linked-list"``, ``"viscous-plastic"``, ``"images"``,
        ``"uniform"``, ``"leapfrog-implicit"``).
    forces : ExternalForces, optional
        Drag, wind, gravity and bed-friction parameters (default: C_w = 0.02).
    inflow : IceInflow, optional
        Upstream ice supply; its section defaults to ``channel.inflow``.
    remove_outflow : bool
        Remove parcels crossing ``channel.outflow`` (and account for them).
    damping_time : float
        tau of the zig-zag damping, s (``inf`` = off; pitfall 2).
    smoothing_floor, smoothing_ceiling : float
        Bounds of the smoothing length in units of l_0 (pitfall 3; see
        :func:`~riverice.integrators.update_smoothing_length`).
    wall_standoff : float
        A parcel is kept at least ``wall_standoff * min(r_nn, l)`` from every
        wall, r_nn its nearest-neighbour distance, so that its image is never
        nearer than its nearest real neighbour (pitfall 4; 0 = off, the
        default: the image treatment's own remedy, images at least l/2 behind
        the wall, is used instead; 0.5 with exact images is the alternative).
    max_speed : float
        Speeds above this (m/s) count as unbounded: the step is taken again with
        half the time step (``max_step_halvings``), and the run stops with
        :class:`SimulationError` if that does not help. The check is made on the
        moved parcels, before any leaves at the outflow or through a bank.
    max_step_halvings : int
        How many times a step whose new velocities are not finite or exceed
        ``max_speed`` is taken again from the same state with half the time step
        (>= 0; 0: none, the run stops at once). The linearly implicit step is stable
        only below a step that the Courant and viscous limits do not always see: a
        16-parcel jam on fixed boundary particles with the Pariset-Hausser rest
        shear and stick-slip bank friction solved to 146 m/s at dt = 19.8 s and to
        0.05 m/s at 9.9 s (tests/test_bank_friction.py). Each retry is counted in
        ``state.rejected_steps``; the step after it grows back by at most the
        integrator's ``max_growth``.
    max_concentration : float, optional
        N_max; default: the law's ``max_concentration`` (0.6).
    rho_ice : float, optional
        Ice density, kg/m^3; default: the law's ``rho_ice`` (917).

        Both are material constants that several parts use (the law in eq. 7, the
        boundary in eq. 40's l_B, the forces, the inflow). The parts the
        simulation makes itself (given by name, or the default forces) are made
        with these values; a part passed as an instance must have the
        simulation's value, or a ValueError names the parts and their values.
    start_time : float
        Initial simulated time, s. The hydrodynamics' clock is set to it (a water
        model spun up to another time is warned about: its hydrograph or stage
        series would restart from ``start_time``).
    coupling_interval : float or None
        Ice-water coupling interval, s. ``None`` (default) advances the water after
        every ice step; otherwise the water is advanced once the ice has gained at
        least this much time since the last coupling, by the whole lag, under the
        ice cover of that moment (the paper: ice and water waves are independent,
        so they need not be solved simultaneously).

    Raises
    ------
    ValueError
        Parcels outside the banks, non-positive mass or thickness, initial N
        above N_max, unknown method names (listing the known ones).
    """

    #: the default of ``max_step_halvings``, also for simulations pickled in checkpoints
    #: written before it existed (2026-12-24), which have no instance attribute
    max_step_halvings: int = 3

    def __init__(
        self,
        parcels: Parcels,
        channel: Channel,
        *,
        kernel: str | Kernel = "gaussian",
        neighbour_search: str | NeighbourSearch = "linked-list",
        law: str | ConstitutiveLaw = "viscous-plastic",
        boundary: str | BoundaryTreatment = "images",
        hydrodynamics: str | Hydrodynamics = "uniform",
        integrator: str | Integrator = "leapfrog-implicit",
        forces: ExternalForces | None = None,
        inflow: IceInflow | None = None,
        remove_outflow: bool = True,
        damping_time: float = 60.0,
        smoothing_floor: float = 1.0,
        smoothing_ceiling: float = 2.0,
        wall_standoff: float = 0.0,
        max_speed: float = 20.0,
        max_step_halvings: int = 3,
        max_concentration: float | None = None,
        rho_ice: float | None = None,
        start_time: float = 0.0,
        coupling_interval: float | None = None,
    ) -> None:
        if not isinstance(channel, Channel):
            raise ValueError(f"channel = {channel!r}; must be a riverice Channel")
        self.channel = channel
        if coupling_interval is not None:
            coupling_interval = check_positive("coupling_interval", coupling_interval)
        self.coupling_interval = coupling_interval
        self.kernel = _resolve(KERNELS, kernel, "kernel", Kernel)
        if not type(self.kernel).__module__.startswith("riverice."):
            check_kernel(self.kernel)  # a plug-in: the built-in kernels have their tests
        self.neighbour_search = _resolve(NEIGHBOUR_SEARCHES, neighbour_search,
                                         "neighbour_search", NeighbourSearch)
        from riverice.validation import check_range

        if rho_ice is not None:
            rho_ice = check_positive("rho_ice", rho_ice)
        if max_concentration is not None:
            max_concentration = check_range("max_concentration", max_concentration, 0.0, 1.0,
                                            low_open=True)
        material = dict(rho_ice=rho_ice, max_concentration=max_concentration)
        self.law = _resolve(LAWS, law, "law", ConstitutiveLaw, **material)
        # not given: the law's (as documented), for the parts made here as well
        for key in material:
            if material[key] is None and getattr(self.law, key, None) is not None:
                material[key] = float(getattr(self.law, key))
        rho_ice = material["rho_ice"]
        self.boundary = _resolve(BOUNDARIES, boundary, "boundary", BoundaryTreatment, **material)
        self.hydrodynamics = _resolve(HYDRODYNAMICS, hydrodynamics, "hydrodynamics",
                                      Hydrodynamics)
        self.integrator = _resolve(INTEGRATORS, integrator, "integrator", Integrator)
        if forces is not None and not isinstance(forces, ExternalForces):
            raise ValueError(f"forces = {forces!r}; allowed: an ExternalForces instance or None "
                             "(the default forces)")
        if inflow is not None and not isinstance(inflow, IceInflow):
            raise ValueError(f"inflow = {inflow!r}; allowed: an IceInflow instance or None "
                             "(no inflow)")
        if not isinstance(remove_outflow, (bool, np.bool_)):
            raise ValueError(f"remove_outflow = {remove_outflow!r}; allowed: True or False")
        if type(self.law).viscosities is ConstitutiveLaw.viscosities:
            warnings.warn(
                f"law {type(self.law).__name__} does not define viscosities(): the "
                "integrators use them (leapfrog-implicit for its implicit viscous step, "
                "leapfrog-rk4 for its viscous time-step limit), and without them the stress "
                "is stepped as if it had no viscosity, which is unstable unless the steps are "
                "small (define viscosities(): docs/design.rst, 'A new constitutive law')",
                stacklevel=2)
        self.forces = (forces if forces is not None
                       else ExternalForces(**({} if rho_ice is None else {"rho_ice": rho_ice})))
        self.inflow = inflow
        if inflow is not None and inflow.section is None:
            inflow.section = channel.inflow
        parts = {"law": self.law, "boundary": self.boundary, "forces": self.forces,
                 "inflow": inflow}
        rho_ice = _one_material_constant("rho_ice", rho_ice, RHO_ICE, parts, "kg/m^3")
        max_concentration = _one_material_constant("max_concentration", max_concentration, 0.6,
                                                   parts, "")
        self.outflow = IceOutflow(channel.outflow, rho_ice) if remove_outflow else None
        try:
            damping_time = float(damping_time)
        except (TypeError, ValueError):
            raise ValueError(f"damping_time = {damping_time!r}; allowed: a time in (0, inf] s "
                             "(inf: no damping)") from None
        if not damping_time > 0:  # inf is allowed: no damping
            raise ValueError(
                f"damping_time = {damping_time!r} is outside the allowed range (0, inf]"
            )
        self.damping_time = damping_time
        self.smoothing_floor = check_positive("smoothing_floor", smoothing_floor, allow_zero=True)
        self.smoothing_ceiling = check_positive("smoothing_ceiling", smoothing_ceiling)
        if self.smoothing_ceiling < self.smoothing_floor:
            raise ValueError(f"smoothing_ceiling = {smoothing_ceiling!r} is below "
                             f"smoothing_floor = {smoothing_floor!r}")
        self.wall_standoff = check_positive("wall_standoff", wall_standoff, allow_zero=True)
        self.max_speed = check_positive("max_speed", max_speed)
        if isinstance(max_step_halvings, bool) or not isinstance(
                max_step_halvings, (int, np.integer)) or max_step_halvings < 0:
            raise ValueError(f"max_step_halvings = {max_step_halvings!r}; allowed: an integer "
                             ">= 0 (0: a failed step stops the run at once)")
        self.max_step_halvings = int(max_step_halvings)
        self.rho_ice = check_positive("rho_ice", rho_ice)
        self.max_concentration = check_range("max_concentration", max_concentration, 0.0, 1.0,
                                             low_open=True)
        self._validate_parcels(parcels)
        if inflow is not None and inflow.concentration > self.max_concentration * (1 + 1e-9):
            raise ValueError(f"inflow.concentration = {inflow.concentration!r} is above N_max = "
                             f"{self.max_concentration!r}; allowed: (0, N_max]")
        # Stoppage condition (2) compares with the previous step's speed; at the
        # start there is none, so it cannot hold: start from the current speed.
        fresh = ~np.isfinite(parcels.prev_speed)
        parcels.prev_speed[fresh] = np.hypot(*parcels.velocity[fresh].T)
        start_time = float(start_time)
        if not np.isfinite(start_time):
            raise ValueError(f"start_time = {start_time!r} s; allowed: a finite time")
        self.state = SimulationState(parcels=parcels, time=start_time)
        water_time = getattr(self.hydrodynamics, "time", 0.0)
        if water_time not in (0.0, start_time):
            warnings.warn(
                f"hydrodynamics.time = {water_time:g} s is set to start_time = {start_time:g} s "
                "(the ice and the water share one clock, and time-dependent boundary "
                "conditions follow it); pass start_time to keep the water's clock",
                stacklevel=2)
        self.hydrodynamics.time = float(start_time)
        self.last_problem: StepProblem | None = None
        self.diagnostics: dict = {}

    # ------------------------------------------------------------------ input
    def _validate_parcels(self, p: Parcels) -> None:
        if not isinstance(p, Parcels):
            raise ValueError(f"parcels = {p!r}; must be a riverice Parcels (see "
                             "Parcels.from_arrays or lattice_parcels)")
        n = p.n
        for name in p.array_fields():
            a = np.asarray(getattr(p, name))
            want = (n, 2) if name in ("position", "velocity") else (n,)
            if a.shape != want:
                raise ValueError(f"parcels.{name} has shape {a.shape}, expected {want} "
                                 f"(one row per parcel, {n} parcels)")
        check_finite_array("parcels.position", p.position)
        check_finite_array("parcels.velocity", p.velocity)
        check_positive_array("mass", p.mass)
        check_positive_array("thickness", p.thickness)
        check_positive_array("single_layer_thickness", p.single_layer_thickness)
        check_positive_array("smoothing_length", p.smoothing_length)
        check_positive_array("initial_density", p.initial_density)
        check_positive_array("initial_smoothing_length", p.initial_smoothing_length)
        if n:  # a parcel exactly on a wall has no side: the wall cannot hold it
            scale = max(1.0, float(np.ptp(self.channel.polygon, axis=0).max()))
            walls = [("left bank", self.channel.left_bank), ("right bank", self.channel.right_bank)]
            walls += [(f"boom {b.name!r}", b.line) for b in self.channel.booms]
            for label, line in walls:
                on = np.flatnonzero(line.project(p.position).distance <= 1e-9 * scale)
                if on.size:
                    k = int(on[0])
                    raise ValueError(
                        f"parcels.position[{k}] = {p.position[k].tolist()} lies on the {label}; "
                        "a parcel must start off every bank and boom (on one side of it)")
        inside = self.channel.contains(p.position)
        if not inside.all():
            k = int(np.flatnonzero(~inside)[0])
            where = ""
            try:  # which bank, how far, within one smoothing length or not (section 5)
                check_parcels_inside(p.position, p.smoothing_length, self.channel.banks)
            except ValueError as err:
                where = f" ({err})"
            raise ValueError(
                f"parcels.position[{k}] = {p.position[k].tolist()} is outside the banks; every "
                f"parcel must start inside the channel{where}"
            )
        over = p.concentration > self.max_concentration * (1 + 1e-9)
        if over.any():
            k = int(np.flatnonzero(over)[0])
            raise ValueError(
                f"parcels.concentration[{k}] = {float(p.concentration[k])!r} is above N_max = "
                f"{self.max_concentration!r}; the initial concentration must be in (0, N_max]"
            )

    # ------------------------------------------------------------- properties
    @property
    def parcels(self) -> Parcels:
        """The current parcels."""
        return self.state.parcels

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self.state.time

    @property
    def step_count(self) -> int:
        """Steps taken."""
        return self.state.step_count

    def total_mass(self) -> float:
        """Ice mass in the channel, kg."""
        return self.parcels.total_mass()

    def mass_balance_error(self, initial_mass: float) -> float:
        """``(M_now + M_out - M_in - M_initial) / M_initial``: zero to round-off."""
        s = self.state
        return (self.total_mass() + s.mass_out - s.mass_in - initial_mass) / initial_mass

    # ------------------------------------------------------------------- step
    def evaluate(self) -> StepProblem:
        """Steps 1-9 of the module docstring: everything at t^n, nothing moved."""
        # the previous step's problem holds its pair arrays (64 bytes a pair, 2.6 GB
        # at 1e6 parcels in a jam): let them go before this step's are built
        self.last_problem = None
        p = self.parcels
        n = p.n
        walls = self.channel.walls
        ghosts = self.boundary.ghosts(p, walls)
        src = ghosts.source.astype(np.intp)
        pos_all = np.vstack([p.position, ghosts.position])
        # ghost state from the boundary treatment's contract (Ghosts.refreshed): images
        # follow their parcel (R v, R S R^T), fixed particles (source == -1) keep their own;
        # only the fields each stage needs are refreshed
        gs = _GhostState(ghosts, p)
        l_all = np.concatenate([p.smoothing_length, gs.scalar("smoothing_length")])
        radius = self.kernel.search_radius(l_all)
        pairs = self.neighbour_search.pairs(pos_all, radius, window=self.kernel.window)
        if not getattr(self, "_search_checked", False):
            # a search from outside riverice: its contract checked once, on its first list
            # (a plug-in returning duplicates or self-pairs gave wrong ice, silently)
            if not type(self.neighbour_search).__module__.startswith("riverice."):
                check_search_output(self.neighbour_search, pairs.i, pairs.j, pos_all, radius)
            self._search_checked = True
        # ghost-ghost pairs dropped here, and the search's list let go, before the
        # geometry's arrays are allocated: one pair list less at the memory peak
        pair_i, pair_j = drop_ghost_pairs(np.asarray(pairs.i, dtype=np.intp),
                                          np.asarray(pairs.j, dtype=np.intp), n)
        del pairs
        # the registered search's contract gives 0 <= i < j < n_total: skip the O(n_pairs)
        # index checks meant for user calls
        geom = pair_geometry(pos_all, l_all, (pair_i, pair_j), self.kernel, n_real=n,
                             validate=False)
        del pair_i, pair_j  # the geometry holds them
        m_all = np.concatenate([p.mass, gs.scalar("mass")])
        dens = mass_density(m_all, geom)
        conc, thick = concentration_and_thickness(dens, p.single_layer_thickness,
                                                  self.max_concentration, self.rho_ice)
        p.density, p.concentration, p.thickness = dens, conc, thick
        dens_all = np.concatenate([dens, gs.scalar("density")])
        conc_all = np.concatenate([conc, gs.scalar("concentration")])
        thick_all = np.concatenate([thick, gs.scalar("thickness")])
        refl = gs.reflection_all  # zero for fixed particles
        src = np.where(src >= 0, src, 0)  # with R = 0 a fixed particle's v is 0 in any map
        vel_all = np.vstack([p.velocity, gs.velocity()])
        rates: StrainRates = velocity_gradient(vel_all, m_all, dens_all, geom)
        (p.pressure,) = checked_output(self.law, "ice_strength",
                                       self.law.ice_strength(thick, conc), n, 1)
        water = self.hydrodynamics.sample(p.position, self.time)
        vw = np.column_stack([water.u, water.v])
        extra = {}
        if self.law.uses_load_direction:
            extra["load_direction"] = vw - p.velocity  # the water drag orients a rest state
        dt_hint = self._dt_hint()
        if dt_hint is None and self.law.prognostic:
            # First step of a law with a prognostic stress (EVP): no step has been
            # taken yet, so the stress is its initial condition, held in the parcels.
            sxx, syy, sxy = p.sxx.copy(), p.syy.copy(), p.sxy.copy()
        else:
            sxx, syy, sxy = checked_output(
                self.law, "stress", self.law.stress(rates, p.pressure, p, dt=dt_hint, **extra),
                n, 3)
        p.sxx, p.syy, p.sxy = (np.asarray(a, dtype=np.float64) for a in (sxx, syy, sxy))
        gxx, gyy, gxy = gs.stress()
        ghost_stress = (gxx, gyy, gxy)
        a_int = internal_acceleration(
            np.concatenate([p.sxx, gxx]), np.concatenate([p.syy, gyy]),
            np.concatenate([p.sxy, gxy]), conc_all, thick_all, m_all, dens_all, geom)
        cw = self.forces.drag_coefficient(water.depth)
        drag_factor = conc * self.forces.rho_water * cw / dens
        f_other = self.forces.non_drag(dens, conc, water.deta_dx, water.deta_dy)
        area = p.mass / dens
        rel = vw - p.velocity
        drag = (drag_factor * np.hypot(rel[:, 0], rel[:, 1]))[:, None] * rel * dens[:, None]
        f_bnd = self.boundary.forces(p, walls, a_int * p.mass[:, None],
                                     (f_other + drag) * area[:, None], dt=self._dt_hint())
        contacts = None
        if self.integrator.solves_wall_friction:
            contacts = self.boundary.wall_contacts(p)
            if contacts is not None:  # the integrator solves the stick-slip itself
                f_bnd = np.array(f_bnd, dtype=np.float64, copy=True)
                np.add.at(f_bnd, contacts[0], -contacts[3])
        rate = 0.0 if not np.isfinite(self.damping_time) else 1.0 / self.damping_time
        a_damp = zigzag_damping(vel_all, m_all, dens_all, geom, rate)
        other = f_other / dens[:, None] + np.asarray(f_bnd) / p.mass[:, None] + a_damp
        bed = np.zeros(n)
        if self.forces.bed_friction_coefficient > 0:
            bed = bed_friction_magnitude(conc, thick, water.depth,
                                         self.forces.bed_friction_coefficient,
                                         self.rho_ice, self.forces.rho_water, self.forces.g) / dens
        # grounded: held by the bed's friction (eq. 37 > 0); the water model's grounded
        # flow (eqs. 12-13) reads the flag. Set whatever the friction, the flag reached
        # the water model in runs that had none, and the built-in missouri run then lost
        # its depth below the boom at 4.6 h (found by a review): the water model's
        # grounded path is exercised only with bed friction, as the boom study runs it
        p.grounded = bed > 0
        held = p.stopped.copy()
        governed = self.boundary.friction_governed(p)
        if governed is not None:  # stick-slip at the walls: friction, not the hold
            held &= ~np.asarray(governed, dtype=bool)
        if self.law.releases_on_load and held.any():
            # the force the hold would carry (the parcel at rest: V = 0, its drag is that
            # at rest) against the parcel's own drag at rest
            a_rest_drag = drag_factor[:, None] * np.hypot(vw[:, 0], vw[:, 1])[:, None] * vw
            a_drag = np.where(held[:, None], a_rest_drag, drag / dens[:, None])
            net = a_int + other + a_drag
            held &= ~self.law.release_loaded(p, held, net, np.hypot(*a_rest_drag.T))
        c = sound_speed(p.pressure, conc, thick, dens, self.max_concentration,
                        float(getattr(self.law, "exponent", 15.0)))
        problem = StepProblem(
            parcels=p, geometry=geom, mass_all=m_all, density_all=dens_all,
            concentration_all=conc_all, thickness_all=thick_all, ghost_source=src,
            ghost_reflection=refl, rates=rates, pressure=p.pressure, stress=(p.sxx, p.syy, p.sxy),
            internal_acceleration=a_int, other_acceleration=other, water_velocity=vw,
            drag_factor=drag_factor, bed_friction=bed, sound_speed=c, law=self.law,
            damping_rate=rate, held=held, dt_previous=self.state.dt_previous,
        )
        problem.ghosts = ghosts
        problem.ghost_stress = ghost_stress  # as the step used them (the boom loads read them)
        if gs.copy.any():  # fixed particles carrying their parcel's stress: its own map
            problem.ghost_stress_source = gs.stress_source_all
            problem.ghost_stress_reflection = gs.stress_map_all
        if contacts is not None:
            problem.wall_contacts = contacts[:3]
            problem.wall_friction = np.zeros((n, 2))
        self.last_problem = problem
        return problem

    def _dt_hint(self) -> float | None:
        dt = self.state.dt_previous
        return float(dt) if np.isfinite(dt) else None

    def step(self, max_dt: float | None = None) -> float:
        """Advance one step (module docstring); returns dt, s.

        ``max_dt`` (s, > 0) caps the step; None: the integrator's own step.

        Raises
        ------
        ValueError
            For a ``max_dt`` that is not > 0 (NaN included).
        SimulationError
            If the new state has a NaN or an unbounded speed also after
            ``max_step_halvings`` retries at half the time step (the returned dt
            is the one taken); :attr:`state` is left at the last good state, which
            the error also carries.
        """
        if max_dt is not None:
            max_dt = float(max_dt)
            if not max_dt > 0:  # NaN too
                raise ValueError(f"max_dt = {max_dt!r} s; allowed: a time step > 0 (inf: no "
                                 "cap) or None")
        good = self.state.copy()
        memory = self.integrator.memory()
        try:
            try:
                dt = self._step(max_dt, good, memory)
            except (FloatingPointError, np.linalg.LinAlgError) as exc:
                self.state = good
                raise SimulationError(f"step {good.step_count + 1}: numerical failure: {exc}",
                                      good.step_count + 1, -1, -1, "solver", good.copy()
                                      ) from exc
            self._check(good)
        except SimulationError:
            # the last good state and what the integrator remembered of it (the inflow's
            # pending volume and an advanced water model are not rolled back: step 15 of
            # the module docstring)
            self.integrator.restore_memory(memory)
            raise
        return dt

    def _step(self, max_dt: float | None, good: SimulationState, memory: object) -> float:
        s = self.state
        if self.parcels.n == 0:  # empty channel: only the inflow and the clock move
            dt = self.integrator.max_time_step if max_dt is None else min(
                float(max_dt), self.integrator.max_time_step)
            old = np.zeros((0, 2))
        else:
            problem = self.evaluate()
            p = problem.parcels
            dt = self.integrator.time_step(problem)
            # a stiff boundary treatment (the repulsive wall) limits the step too
            dt = min(dt, float(self.boundary.max_time_step(p, self.channel.walls)))
            if max_dt is not None:
                dt = min(dt, float(max_dt))
            if not np.isfinite(dt) or dt <= 0:
                raise FloatingPointError(f"time step {dt!r} is not finite and > 0")
            self._record_boom_loads(problem)
            old, problem, dt = self._move(problem, dt, good, memory)
            p = problem.parcels
            if problem.wall_contacts is not None and hasattr(self.boundary, "last_friction"):
                # the friction the integrator's stick-slip applied, for diagnostics
                self.boundary.last_friction = problem.wall_friction.copy()
            walls = self.channel.walls
            self.boundary.constrain(p, old, walls)
            self._stand_off(problem, old)
            for boom in self.channel.booms:  # a boom holds all ice: count what went through
                crossed = int(np.count_nonzero(boom.line.crosses(old, p.position)))
                if crossed:
                    self.state.boom_crossings = self.state.boom_crossings + crossed
            div = problem.rates.divergence
            p.smoothing_length = update_smoothing_length(
                p.initial_smoothing_length, p.initial_density, p.density, div, dt,
                self.smoothing_floor, self.smoothing_ceiling)
        p = s.parcels
        if self.outflow is not None and p.n:
            inside = self.channel.contains(p.position)
            leaving = self.outflow.leaving(old, p.position, inside)
            if leaving.any():
                # outside the channel without crossing the outflow section or the inflow
                # line (ice pushed back upstream leaves there): through a bank
                upstream = ~inside & self.channel.inflow.crosses(old, p.position)
                escaped = ~inside & ~self.outflow.section.crosses(old, p.position) & ~upstream
                s.bank_escapes = s.bank_escapes + int(np.count_nonzero(escaped))
                s.mass_out_banks = s.mass_out_banks + float(p.mass[leaving & escaped].sum())
                s.mass_out_upstream = s.mass_out_upstream + float(
                    p.mass[leaving & upstream].sum())
                s.mass_out += float(p.mass[leaving].sum())
                p = self.outflow.remove(p, leaving)
                s.parcels = p
        if self.inflow is not None:
            new = self.inflow.release(dt, self._free_drift, self._next_id())
            if new is not None:
                s.mass_in += float(new.mass.sum())
                s.parcels = Parcels.concatenate(s.parcels, new)
            s.inflow_pending_volume = self.inflow.pending_volume
        s.water_lag += dt
        if self.coupling_interval is None or s.water_lag >= self.coupling_interval * (1 - 1e-12):
            self.hydrodynamics.advance(s.water_lag, s.parcels)
            s.water_lag = 0.0
        s.time += dt
        s.step_count += 1
        s.dt_previous = dt
        return dt

    def _next_id(self) -> int:
        ids = self.parcels.ids
        return int(ids.max()) + 1 if ids.size else 0

    def _free_drift(self, points: np.ndarray) -> np.ndarray:
        inflow = self.inflow
        water = self.hydrodynamics.sample(points, self.time)
        n = points.shape[0]
        dens = np.full(n, self.rho_ice * inflow.concentration * inflow.thickness)
        f = self.forces.non_drag(dens, np.full(n, inflow.concentration), water.deta_dx,
                                 water.deta_dy)
        cw = self.forces.drag_coefficient(water.depth)
        return free_drift_velocity(np.column_stack([water.u, water.v]), f, inflow.concentration,
                                   cw, self.forces.rho_water)

    def _stand_off(self, problem: StepProblem, old: np.ndarray) -> None:
        """Pitfall 4: keep each parcel >= wall_standoff * min(r_nn, l) from every wall."""
        if self.wall_standoff <= 0:
            return
        p = problem.parcels
        g = problem.geometry
        n = p.n
        # candidates: parcels with an image (within the image range of a wall) or whose
        # move crossed a wall; everything else is far from every wall
        cand = np.zeros(n, dtype=bool)
        cand[problem.ghost_source] = True
        walls = self.channel.walls
        for wall in walls:
            cand |= wall.crosses(old, p.position)
        k_all = np.flatnonzero(cand)
        if k_all.size == 0:
            return
        sel = cand[g.i] & (g.j < n) | cand[np.minimum(g.j, n - 1)] & (g.j < n)
        rnn = np.full(n, np.inf)
        np.minimum.at(rnn, g.i[sel], g.r[sel])
        np.minimum.at(rnn, g.j[sel], g.r[sel])
        dmin_all = self.wall_standoff * np.minimum(rnn, p.smoothing_length)
        for wall in walls:
            before = wall.project(old[k_all])
            side = np.sign(before.signed_distance)
            side = np.where(side == 0, 1.0, side)
            now = wall.project(p.position[k_all])
            dmin = dmin_all[k_all]
            signed = now.signed_distance * side
            near = ((signed < dmin) & (now.distance < 2.0 * dmin + 1e-9)) | (signed < 0)
            if not near.any():
                continue
            k = k_all[near]
            nrm = now.normal[near] * side[near, None]
            p.position[k] = now.foot[near] + dmin[near, None] * nrm
            vn = np.sum(p.velocity[k] * nrm, axis=1)
            p.velocity[k] -= np.minimum(vn, 0.0)[:, None] * nrm

    def _record_boom_loads(self, problem: StepProblem) -> None:
        """Force of the ice on each boom from the pair forces with the boom's images, N/m."""
        if not self.channel.booms:
            return
        p = problem.parcels
        g = problem.geometry
        n = p.n
        ghosts: Ghosts = problem.ghosts
        src = problem.ghost_source
        used = getattr(problem, "ghost_stress", None)  # the ghosts' stress the step used
        if used is None:  # (a problem of an older version)
            used = _mirror_stress(problem.ghost_reflection, p.sxx[src], p.syy[src], p.sxy[src])
        stress_all = [np.concatenate([s, gs]) for s, gs in zip((p.sxx, p.syy, p.sxy), used,
                                                               strict=True)]
        fixed = np.asarray(ghosts.source) < 0
        walls = [*self.channel.banks, *(b.line for b in self.channel.booms)]
        nearest = (np.argmin(np.stack([w.project(ghosts.position[fixed]).distance
                                       for w in walls]), axis=0)
                   if fixed.any() else np.zeros(0, dtype=np.intp))
        for k_boom, boom in enumerate(self.channel.booms):
            if ghosts.n == 0:
                boom.record(self.time, np.zeros(0), np.zeros((0, 2)))
                continue
            # images across the boom, corner images included: the segment from a parcel
            # to its corner image passes through the boom's end on the bank, where the
            # crossing test was decided by round-off (bin loads near the banks differed by
            # 8 % between neighbour searches whose states agreed to 1e-11 m); the boom is
            # extended a hair past its ends for the test. Fixed particles (source -1) are
            # the boom's when it is the wall nearest to them (they are nobody's image).
            across = _extended(boom.line).crosses(p.position[np.maximum(src, 0)],
                                                  ghosts.position)
            across[fixed] = nearest == len(self.channel.banks) + k_boom
            gmask = np.zeros(g.n_total, dtype=bool)
            gmask[n:][across] = True
            sel = gmask[g.i] | gmask[g.j]
            sub = replace(g, i=g.i[sel], j=g.j[sel], dx=g.dx[sel], dy=g.dy[sel], r=g.r[sel],
                          w=g.w[sel], gx=g.gx[sel], gy=g.gy[sel])
            acc = internal_acceleration(*stress_all, problem.concentration_all,
                                        problem.thickness_all, problem.mass_all,
                                        problem.density_all, sub)
            force_on_ice = acc * p.mass[:, None]
            touched = np.flatnonzero(np.any(force_on_ice != 0, axis=1))
            arc = boom.line.project(p.position[touched]).arclength
            boom.record(self.time, arc, -force_on_ice[touched])

    def _move(self, problem: StepProblem, dt: float, good: SimulationState, memory: object
              ) -> tuple[np.ndarray, StepProblem, float]:
        """The integrator's move (eq. 35), taken again with dt/2 while it is unbounded.

        Returns the old positions, the step's problem (re-evaluated after a retry)
        and the time step taken, s. ``memory`` is the integrator's memory before the
        step (:meth:`Integrator.memory`), given back before each retry. Raises
        :class:`SimulationError` (via :meth:`_fail`) if the last allowed retry is still
        unbounded.
        """
        s = self.state
        for halving in range(self.max_step_halvings + 1):
            old = self.integrator.advance(problem, dt)
            bad = self._unbounded(problem.parcels)
            if bad is None:
                return old, problem, dt
            if halving == self.max_step_halvings:
                break
            s.rejected_steps = s.rejected_steps + 1
            dt *= 0.5
            # from the state before evaluate(), which advances a prognostic stress
            # (the elastic-viscous-plastic law) in the parcels
            s.parcels = good.parcels.copy()
            self.integrator.restore_memory(memory)
            problem = self.evaluate()
        k, quantity, what = bad
        if self.max_step_halvings:
            what += f" (also after {self.max_step_halvings} halvings of the step, dt = {dt:.3g} s)"
        self._fail(good, good.step_count + 1, k, quantity, what)
        raise AssertionError("unreachable")  # _fail raises

    def _unbounded(self, p: Parcels) -> tuple[int, str, str] | None:
        """(parcel, quantity, what) of the first non-finite or too fast parcel, or None."""
        for name, arr in (("velocity", p.velocity), ("position", p.position)):
            bad = ~np.isfinite(arr).all(axis=1)
            if bad.any():
                return int(np.flatnonzero(bad)[0]), name, "is not finite"
        speed = np.hypot(p.velocity[:, 0], p.velocity[:, 1])
        if np.any(speed > self.max_speed):
            k = int(np.argmax(speed))
            return k, "speed", f"= {speed[k]:.3g} m/s exceeds max_speed = {self.max_speed} m/s"
        return None

    def _check(self, good: SimulationState) -> None:
        bad = self._unbounded(self.parcels)
        if bad is not None:
            self._fail(good, self.state.step_count, *bad)

    def _fail(self, good: SimulationState, step: int, k: int, quantity: str, what: str) -> None:
        pid = int(self.parcels.ids[k])
        self.state = good
        raise SimulationError(
            f"unstable run at step {step}: {quantity} of parcel {k} (id {pid}) {what}; the last "
            f"good state (step {good.step_count}, t = {good.time:.6g} s) is kept",
            step, k, pid, quantity, good.copy())

    # -------------------------------------------------------------------- run
    def run(self, until: float, observers: Iterable[Callable] = (), max_steps: int | None = None,
            stop_when: Callable[[Simulation], bool] | None = None) -> Simulation:
        """Step until simulated time ``until`` (s), notifying ``observers`` after each step.

        Parameters
        ----------
        until : float
            End time, s; the last step is shortened to land on it.
        observers : iterable
            Callables ``obs(sim)`` or objects with ``notify(sim)``, called after every step.
        max_steps : int, optional
            Stop after this many steps of this call (0: take no step; None, the default:
            no limit). Unlike ``time.max_steps`` of a scenario, a total in which 0 means no
            limit.
        stop_when : callable, optional
            ``stop_when(sim) -> bool`` checked after each step (e.g. a rest criterion).

        Raises
        ------
        ValueError
            For an ``until`` that is NaN or before the current time, an infinite
            ``until`` with neither ``max_steps`` nor ``stop_when``, a bad
            ``max_steps``, or observers that are not callables.
        """
        if max_steps is not None and (isinstance(max_steps, bool) or int(max_steps) != max_steps
                                      or max_steps < 0):
            raise ValueError(f"max_steps = {max_steps!r}; allowed: an integer >= 0 or None")
        until = float(until)
        if np.isnan(until) or until == -np.inf:
            raise ValueError(f"until = {until!r} s; allowed: an end time >= the current "
                             f"time {self.time!r} s (inf: no end, with max_steps or stop_when)")
        if until < self.time - 1e-9:
            raise ValueError(f"until = {until!r} s is before the current time {self.time!r} s; "
                             "allowed: an end time >= the current time")
        if until == np.inf and max_steps is None and stop_when is None:
            raise ValueError("until = inf without max_steps or stop_when would never end; "
                             "give a finite end time, max_steps or stop_when")
        if isinstance(observers, (str, bytes)) or not isinstance(observers, Iterable):
            raise ValueError(f"observers = {observers!r}; allowed: an iterable of callables")
        obs = list(observers)
        for k, o in enumerate(obs):
            if not (callable(o) or callable(getattr(o, "notify", None))):
                raise ValueError(f"observers[{k}] = {o!r} is neither callable nor has "
                                 "notify(sim)")
        taken = 0
        while self.time < until - 1e-9:
            if max_steps is not None and taken >= max_steps:
                break
            self.step(max_dt=until - self.time)
            taken += 1
            for o in obs:
                (o.notify if hasattr(o, "notify") else o)(self)
            if stop_when is not None and stop_when(self):
                break
        return self

    def __repr__(self) -> str:
        return (f"Simulation(n={self.parcels.n}, t={self.time:.6g} s, kernel={self.kernel!r}, "
                f"law={self.law!r}, integrator={self.integrator!r})")


def lattice_parcels(x0: float, x1: float, y0: float, y1: float, size: float, thickness: float,
                    concentration: float, rho_ice: float = RHO_ICE,
                    velocity: tuple[float, float] = (0.0, 0.0)) -> Parcels:
    """Square parcels of side ``size`` (m) filling [x0, x1] x [y0, y1] (eq. 43 mass, l_0 = size).

    Raises
    ------
    ValueError
        For a ``size``, ``thickness`` or ``rho_ice`` that is not > 0, a
        ``concentration`` outside (0, 1], a ``velocity`` that is not one (u, v) pair,
        or a box with ``x1 <= x0`` or ``y1 <= y0``.
    """
    from riverice.validation import check_range

    size = check_positive("size", size)
    thickness = check_positive("thickness", thickness)
    concentration = check_range("concentration", concentration, 0.0, 1.0, low_open=True)
    rho_ice = check_positive("rho_ice", rho_ice)
    velocity = np.asarray(velocity, dtype=np.float64)
    if velocity.shape != (2,) or not np.isfinite(velocity).all():
        raise ValueError(f"velocity = {velocity.tolist()!r}; allowed: one finite (u, v) pair, "
                         "m/s")
    for lo_name, lo, hi_name, hi in (("x0", x0, "x1", x1), ("y0", y0, "y1", y1)):
        lo = check_range(lo_name, lo, -np.inf, np.inf, low_open=True, high_open=True)
        if not check_range(hi_name, hi, -np.inf, np.inf, low_open=True, high_open=True) > lo:
            raise ValueError(f"{hi_name} = {hi!r} m is not above {lo_name} = {lo!r} m; the box "
                             f"needs {lo_name} < {hi_name}")
    nx = max(1, int(round((x1 - x0) / size)))
    ny = max(1, int(round((y1 - y0) / size)))
    dx = (x1 - x0) / nx
    dy = (y1 - y0) / ny
    xs = x0 + (np.arange(nx) + 0.5) * dx
    ys = y0 + (np.arange(ny) + 0.5) * dy
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pos = np.column_stack([gx.ravel(), gy.ravel()])
    area = dx * dy
    mass = rho_ice * concentration * thickness * area
    vel = np.tile(velocity, (pos.shape[0], 1))
    p = Parcels.from_arrays(pos, mass, np.sqrt(area), thickness, concentration, velocity=vel)
    p.density[:] = rho_ice * concentration * thickness
    p.initial_density[:] = p.density
    return p
