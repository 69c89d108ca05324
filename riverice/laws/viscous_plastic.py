"""Hibler's viscous-plastic law (eqs. 5-7, corrected 22-24) with the stoppage of eq. 50.

Viscosity cap
-------------
Eq. 6 gives ``zeta = P / (2 Delta)``, which is infinite at rest. The cap used
here is Hibler's (1979) one written as a floor on Delta:
``zeta = P / (2 max(Delta, Delta_min))``, ``eta = zeta / e^2``. Hibler's
``zeta_max = 2.5e8 s * P`` is the same as ``Delta_min = 2e-9 1/s``. Below the
cap the law is linear viscous, and it relaxes to ``sigma = -(P/2) I`` as the
strain rates vanish (docs/theory.rst, "The factor of P"). The default ``Delta_min =
1e-4 1/s`` equals the paper's stoppage threshold delta_c, so the law is plastic
wherever the stoppage of eq. 50 does not take over; it keeps the explicit
viscous time step (``dt ~ l^2 M Delta_min / P``, pitfall 5) usable. Lower it
for a stiffer, more nearly plastic law at the cost of a smaller time step.

Critical stoppage (eq. 50 and section 4)
----------------------------------------
A parcel enters the *critical* state when (1) its speed is below
``critical_speed`` (0.001 m/s), (2) its speed is below its speed at the
previous step (``parcels.prev_speed``) and (3) ``delta = |eps1 - eps2|`` (the
difference of the principal strain rates, equal to D_II) is below
``critical_strain_rate`` (delta_c = 1e-4 1/s). Its stress sigma_ijc and P_c
are stored in ``parcels.sxx_c, syy_c, sxy_c, pressure_c``; thereafter
``sigma_ij = sigma_ijc P / P_c`` (eq. 50). A critical parcel slower than
``stop_speed`` (0.5 mm/s) is flagged ``parcels.stopped``; the integrator holds
stopped parcels at rest.

What is frozen is the design choice (``stoppage``):

``"paper"``
    The stress the (capped) law gives at that moment, as literally specified.
    With a cap, that stress lies inside the yield ellipse (near ``-P/2`` at
    small strain rates), so a jam held by it settles short of eq. 47
    (docs/theory.rst, "The factor of P").
``"plastic"``
    The plastic stress for the current strain-rate direction: eq. 5 with the
    uncapped ``zeta = P/(2 Delta)``, which lies on the yield ellipse. Where the
    strain rate is exactly zero the direction is undefined and ``-P I`` is used.
``"isotropic"``
    ``-P I``, the isotropic compressive corner of the ellipse: the rest stress
    from which eq. 47 follows exactly (``R_x = -d(P N t)/dx``).
``"pariset-hausser"``
    A granular rest state in the frame of the load when the parcel froze
    (unit vector d along the water drag ``V_w - V`` on the parcel, passed by
    the simulator as ``load_direction``; without it, along the parcel's
    velocity; the principal compressive strain-rate direction if both are
    zero): ``-P`` along d and
    ``-K P`` across it, ``sigma_c = -P (K I + (1 - K) d d^T)``, with the
    lateral stress ratio K (``lateral_stress_ratio``, default ``1 - sin phi``,
    the ratio behind Pariset & Hausser's ``mu_1 = tan(phi)(1 - sin(phi))`` of
    eq. 48, read as bank friction ``tan(phi)`` times lateral stress
    ``(1 - sin(phi)) sigma_xx``). On top of the frozen state the critical
    parcel keeps a shear resistance in that frame,
    ``sigma_dn = 2 eta_c eps_dn`` with the capped shear viscosity
    ``eta_c = P / (2 e^2 Delta_min)`` of eq. 6, so that a jam at rest can carry
    shear to its banks (the isotropic and plastic states, frozen, carry none
    while the ice creeps: the Fig. 4 jam then follows the frictionless
    eq. 47; see verification/fig4_bank_friction.py). The shear part is
    linear in the strain rate: :meth:`ViscousPlasticLaw.rest_shear` gives it
    to the implicit integrator. Along the frame the rest state is as
    ``"isotropic"``'s, so the longitudinal balance is eq. 47's
    ``R_x = -d(P N t)/dx``.
``"off"``
    No stoppage: the plain capped law.

Release (``release``): with ``"strain-rate"`` (default) a critical or stopped
parcel returns to the plain law as soon as ``delta`` exceeds
``release_strain_rate`` (default delta_c) or its speed exceeds
``critical_speed`` again, i.e. when its neighbours deform it or it is moving
again. With ``"never"`` the critical state is permanent (the paper says
nothing about release). With ``"load"`` it is permanent as long as the hold
carries no more than the parcel's own load: the simulator evaluates the net
force a stopped parcel would feel at rest (its internal force, eqs. 20-21, its
water drag at rest, eqs. 31-32, and the other forces of the step) and the law
releases the parcel (:meth:`ViscousPlasticLaw.release_loaded`) when that force
exceeds ``release_load_ratio`` (default 1) times its own drag at rest. The
stoppage stands in for the rest shear that carried the parcel's drag while it
crept (a held parcel carries up to its own drag unbalanced); a holding force
beyond that is the rest of the jam pushing on it, which a parcel at rest in a
growing jam must take by compacting, as eq. 50's ``P / P_c`` scaling of the
frozen stress presumes. A released parcel re-enters the critical state with
its new stress and strength when conditions (1)-(3) hold again. An integrator
may also release parcels itself by calling
:meth:`ViscousPlasticLaw.release_parcels`.

Bookkeeping: when ``parcels`` is given and the stoppage is on, :meth:`stress`
stores the current speed in ``parcels.prev_speed`` after using it, so it must be
called once per time step (condition (2) compares with the previous call).
"""

from __future__ import annotations

import math

import numpy as np

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.laws.base import LAWS, ConstitutiveLaw, StrainRates, check_law_inputs
from riverice.laws.strength import Eq7Strength
from riverice.parcels import Parcels
from riverice.validation import check_choice, check_positive, check_range

STOPPAGE_MODES: tuple[str, ...] = ("off", "paper", "plastic", "isotropic", "pariset-hausser")
"""Allowed values of ``ViscousPlasticLaw(stoppage=...)``."""

RELEASE_MODES: tuple[str, ...] = ("strain-rate", "never", "load")
"""Allowed values of ``ViscousPlasticLaw(release=...)``."""


def deformation_invariants(
    rates: StrainRates, e: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Strain-rate invariants of eq. 6: ``(D_I, D_II, Delta)``, all 1/s.

    ``D_I = eps_xx + eps_yy``, ``D_II = ((eps_xx - eps_yy)^2 + 4 eps_xy^2)^(1/2)``
    and ``Delta = (D_I^2 + (D_II/e)^2)^(1/2)``. D_II equals the difference of the
    principal strain rates, ``|eps1 - eps2|`` (stoppage condition (3)).
    """
    d1 = rates.divergence
    d2 = np.hypot(rates.exx - rates.eyy, 2.0 * rates.exy)
    return d1, d2, np.hypot(d1, d2 / e)


def hibler_viscosities(
    rates: StrainRates, pressure: np.ndarray, e: float, delta_min: float
) -> tuple[np.ndarray, np.ndarray]:
    """Bulk and shear viscosities ``(zeta, eta)`` of eq. 6 with a floor on Delta, Pa s.

    ``zeta = P / (2 max(Delta, Delta_min))`` and ``eta = zeta / e^2``. With
    ``delta_min = 0`` the uncapped (plastic) viscosities are returned; they are
    infinite where Delta = 0.
    """
    _, _, delta = deformation_invariants(rates, e)
    p = np.asarray(pressure, dtype=np.float64)
    with np.errstate(divide="ignore"):
        zeta = p / (2.0 * np.maximum(delta, delta_min))
    return zeta, zeta / e**2


def viscous_stress(
    rates: StrainRates, pressure: np.ndarray, zeta: np.ndarray, eta: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stress of eq. 5 written out as the corrected eqs. 22-24, Pa.

    ``sigma_xx = 2 eta du/dx + (zeta - eta)(du/dx + dv/dy) - P/2`` (eq. 22,
    corrected: derivative and sign, see errata),
    ``sigma_yy = 2 eta dv/dy + (zeta - eta)(du/dx + dv/dy) - P/2`` (eq. 23,
    corrected: sign), ``sigma_xy = eta (dv/dx + du/dy)`` (eq. 24, corrected:
    derivatives).
    """
    p = np.asarray(pressure, dtype=np.float64)
    bulk = (zeta - eta) * rates.divergence - 0.5 * p
    sxx = 2.0 * eta * rates.dudx + bulk
    syy = 2.0 * eta * rates.dvdy + bulk
    sxy = eta * (rates.dvdx + rates.dudy)
    return sxx, syy, sxy


def plastic_stress(
    rates: StrainRates, pressure: np.ndarray, e: float = 2.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Plastic (uncapped) stress of eqs. 5-6 for the given strain-rate direction, Pa.

    The result lies on the yield ellipse
    (:func:`riverice.laws.tensors.yield_ellipse_residual` = 0) and depends only
    on the direction of the strain rate. Where the strain rate is zero (at
    rest, or a rigid rotation) the direction is undefined and ``-P I`` (the
    isotropic compression corner) is returned.
    """
    # Work with the unit strain-rate direction eps/Delta, so that tiny (even
    # subnormal) rates give the same stress as large ones without overflow.
    scale = np.maximum.reduce([np.abs(rates.dudx), np.abs(rates.dudy), np.abs(rates.dvdx),
                               np.abs(rates.dvdy)])
    s = np.where(scale > 0.0, scale, 1.0)
    scaled = StrainRates(rates.dudx / s, rates.dudy / s, rates.dvdx / s, rates.dvdy / s)
    _, _, delta = deformation_invariants(scaled, e)
    # a rigid rotation (antisymmetric gradient) has no strain rate either
    moving = (scale > 0.0) & (delta > 1e-12)
    d = np.where(moving, delta, 1.0)
    unit = StrainRates(*(getattr(scaled, c) / d for c in ("dudx", "dudy", "dvdx", "dvdy")))
    p = np.asarray(pressure, dtype=np.float64) * np.ones_like(delta)
    zeta = 0.5 * p  # P / (2 Delta) with Delta = 1 for the unit direction
    sxx, syy, sxy = viscous_stress(unit, p, zeta, zeta / e**2)
    sxx = np.where(moving, sxx, -p)
    syy = np.where(moving, syy, -p)
    sxy = np.where(moving, sxy, 0.0)
    return sxx, syy, sxy


@LAWS.register("viscous-plastic")
class ViscousPlasticLaw(Eq7Strength, ConstitutiveLaw):
    """Hibler's viscous-plastic law (eqs. 5-7) with the critical stoppage of eq. 50.

    Parameters
    ----------
    e : float
        Axis ratio of the elliptical yield curve (eq. 6), default 2.
    friction_angle_deg : float
        Internal friction angle phi in eq. 7, degrees, default 46.
    max_concentration : float
        N_max of eq. 7, default 0.6.
    exponent : float
        j of eq. 7, default 15.
    delta_min : float
        Floor on Delta in eq. 6 (the viscosity cap), 1/s, default 1e-4;
        ``zeta_max = P / (2 delta_min)``. See the module docstring.
    stoppage : {"paper", "plastic", "isotropic", "pariset-hausser", "off"}
        What the critical stoppage freezes (module docstring), default "paper".
    lateral_stress_ratio : float or None
        K of the ``"pariset-hausser"`` rest state, in [0, 1); None (default)
        means ``1 - sin(phi)``. Ignored by the other modes.
    critical_speed : float
        Stoppage condition (1), m/s, default 0.001.
    critical_strain_rate : float
        delta_c of condition (3), 1/s, default 1e-4.
    stop_speed : float
        A critical parcel slower than this is stopped, m/s, default 5e-4.
    release : {"strain-rate", "never", "load"}
        How a critical/stopped parcel returns to the plain law, default
        "strain-rate" (module docstring).
    release_strain_rate : float or None
        delta above which a critical parcel is released, 1/s; None means
        ``critical_strain_rate``; must not be below it.
    release_load_ratio : float
        With ``release="load"``: a stopped parcel is released when the net force
        holding it exceeds this multiple of its own water drag at rest
        (dimensionless, > 0), default 1.
    rho_water, rho_ice, gravity : float
        rho, rho_i (kg/m^3) and g (m/s^2) of eq. 7.
    """

    def __init__(
        self,
        e: float = 2.0,
        friction_angle_deg: float = 46.0,
        max_concentration: float = 0.6,
        exponent: float = 15.0,
        delta_min: float = 1e-4,
        stoppage: str = "paper",
        critical_speed: float = 1e-3,
        critical_strain_rate: float = 1e-4,
        stop_speed: float = 5e-4,
        release: str = "strain-rate",
        release_strain_rate: float | None = None,
        release_load_ratio: float = 1.0,
        lateral_stress_ratio: float | None = None,
        rho_water: float = RHO_WATER,
        rho_ice: float = RHO_ICE,
        gravity: float = GRAVITY,
    ) -> None:
        self.e = check_positive("e", e)
        self._set_strength_parameters(
            friction_angle_deg, max_concentration, exponent, rho_water, rho_ice, gravity
        )
        self.delta_min = check_positive("delta_min", delta_min)
        self.stoppage = check_choice("stoppage", stoppage, STOPPAGE_MODES)
        self.critical_speed = check_positive("critical_speed", critical_speed)
        self.critical_strain_rate = check_positive("critical_strain_rate", critical_strain_rate)
        self.stop_speed = check_positive("stop_speed", stop_speed)
        self.release = check_choice("release", release, RELEASE_MODES)
        self.release_strain_rate = (
            self.critical_strain_rate
            if release_strain_rate is None
            else check_positive("release_strain_rate", release_strain_rate)
        )
        self.release_load_ratio = check_positive("release_load_ratio", release_load_ratio)
        if lateral_stress_ratio is None:
            lateral_stress_ratio = 1.0 - math.sin(math.radians(self.friction_angle_deg))
        self.lateral_stress_ratio = check_range(
            "lateral_stress_ratio", lateral_stress_ratio, 0.0, 1.0, high_open=True
        )
        if self.release_strain_rate < self.critical_strain_rate:
            raise ValueError(
                f"release_strain_rate = {release_strain_rate!r} must be >= "
                f"critical_strain_rate = {critical_strain_rate!r} (else a released parcel "
                "would re-enter the critical state at once)"
            )


    def plain_stress(
        self, rates: StrainRates, pressure: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Stress of the capped law without stoppage (eqs. 5-6, corrected 22-24), Pa."""
        zeta, eta = hibler_viscosities(rates, pressure, self.e, self.delta_min)
        return viscous_stress(rates, pressure, zeta, eta)

    def viscosities(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(zeta, eta)`` of eq. 6 with the floor Delta_min, Pa s.

        Parcels in the critical state of eq. 50 (when the stoppage is on) get
        zero: their stress does not depend on the strain rate. ``dt`` is ignored.
        """
        zeta, eta = hibler_viscosities(rates, pressure, self.e, self.delta_min)
        if parcels is not None and self.stoppage != "off":
            zeta = np.where(parcels.critical, 0.0, zeta)
            eta = np.where(parcels.critical, 0.0, eta)
        return zeta, eta

    def stress(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
        load_direction: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Stress of each parcel, Pa: eqs. 5-6 (capped), then eq. 50 for critical parcels.

        Parameters
        ----------
        rates : StrainRates
            Velocity gradient of each parcel (eqs. 25-28), 1/s.
        pressure : ndarray
            Ice strength P of eq. 7, Pa.
        parcels : Parcels, optional
            Needed for the critical stoppage: its velocity, ``prev_speed``,
            ``critical``/``stopped`` flags and memory arrays are read and
            updated in place (module docstring). Without it, or with
            ``stoppage="off"``, the plain capped law is returned.
        dt : float, optional
            Ignored (the stress is diagnostic).
        load_direction : ndarray, shape (n, 2), optional
            The load on each parcel (the simulator passes the water drag
            ``V_w - V``, m/s); it orients the ``"pariset-hausser"`` rest state.
        """
        check_law_inputs(rates, pressure, parcels)
        sxx, syy, sxy = self.plain_stress(rates, pressure)
        if parcels is None or self.stoppage == "off":
            return sxx, syy, sxy
        p = np.asarray(pressure, dtype=np.float64) * np.ones_like(sxx)
        speed = np.hypot(parcels.velocity[:, 0], parcels.velocity[:, 1])
        _, delta, _ = deformation_invariants(rates, self.e)

        if self.release == "strain-rate":
            held = parcels.critical | parcels.stopped
            leave = held & ((delta > self.release_strain_rate) | (speed > self.critical_speed))
            self.release_parcels(parcels, leave)

        enter = (
            ~parcels.critical
            & (speed < self.critical_speed)
            & (speed < parcels.prev_speed)
            & (delta < self.critical_strain_rate)
        )
        if enter.any():
            if self.stoppage == "paper":
                cxx, cyy, cxy = sxx, syy, sxy
            elif self.stoppage == "plastic":
                cxx, cyy, cxy = plastic_stress(rates, p, self.e)
            elif self.stoppage == "pariset-hausser":
                load = parcels.velocity if load_direction is None else load_direction
                cxx, cyy, cxy = self._granular_rest_state(rates, p, np.asarray(load, float))
            else:  # "isotropic"
                cxx, cyy, cxy = -p, -p, np.zeros_like(p)
            parcels.sxx_c[enter] = cxx[enter]
            parcels.syy_c[enter] = cyy[enter]
            parcels.sxy_c[enter] = cxy[enter]
            parcels.pressure_c[enter] = p[enter]
            parcels.critical[enter] = True

        crit = parcels.critical
        if crit.any():
            pc = parcels.pressure_c[crit]
            ratio = np.where(pc > 0.0, p[crit] / np.where(pc > 0.0, pc, 1.0), 0.0)
            sxx = sxx.copy()
            syy = syy.copy()
            sxy = sxy.copy()
            sxx[crit] = parcels.sxx_c[crit] * ratio  # eq. 50
            syy[crit] = parcels.syy_c[crit] * ratio
            sxy[crit] = parcels.sxy_c[crit] * ratio
            if self.stoppage == "pariset-hausser":
                eta_s, c, sn = self.rest_shear(p, parcels)
                g = (-2 * c * sn * rates.dudx + (c * c - sn * sn) * (rates.dudy + rates.dvdx)
                     + 2 * c * sn * rates.dvdy)
                tau = eta_s * g  # sigma_dn = 2 eta_c eps_dn
                sxx += tau * (-2 * c * sn)
                syy += tau * (2 * c * sn)
                sxy += tau * (c * c - sn * sn)
        parcels.stopped |= crit & (speed < self.stop_speed)
        parcels.prev_speed[:] = speed
        return sxx, syy, sxy

    #: The simulator passes ``load_direction`` (the water drag) to :meth:`stress`.
    uses_load_direction = True

    def _granular_rest_state(
        self, rates: StrainRates, p: np.ndarray, velocity: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``-P (K I + (1 - K) d d^T)``, d along ``velocity`` (module docstring), Pa."""
        speed = np.hypot(velocity[:, 0], velocity[:, 1])
        # principal compressive strain-rate direction, for parcels exactly at rest
        theta = 0.5 * np.arctan2(rates.dudy + rates.dvdx, rates.dudx - rates.dvdy) + 0.5 * np.pi
        moving = speed > 0
        safe = np.where(moving, speed, 1.0)
        c = np.where(moving, velocity[:, 0] / safe, np.cos(theta))
        s = np.where(moving, velocity[:, 1] / safe, np.sin(theta))
        k = self.lateral_stress_ratio
        return -p * (k + (1 - k) * c * c), -p * (k + (1 - k) * s * s), -p * (1 - k) * c * s

    def rest_shear(
        self, pressure: np.ndarray, parcels: Parcels
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Shear viscosity of the rest state and its frame, ``(eta_c, cos, sin)``.

        For critical parcels under ``stoppage="pariset-hausser"``:
        ``eta_c = P / (2 e^2 Delta_min)`` (Pa s, the capped shear viscosity of
        eq. 6) and the direction d = (cos, sin) of the frozen state's principal
        compression; zero elsewhere. The stress adds ``2 eta_c eps_dn`` to the
        component sigma_dn (n normal to d), i.e. ``eta_c g (d n^T + n d^T)``
        with ``g = 2 eps_dn = -2cs du/dx + (c^2 - s^2)(du/dy + dv/dx) + 2cs dv/dy``.
        """
        p = np.asarray(pressure, dtype=np.float64)
        n = p.shape[0]
        if self.stoppage != "pariset-hausser":
            z = np.zeros(n)
            return z, np.ones(n), z
        crit = parcels.critical
        sxx = np.where(crit, parcels.sxx_c, 0.0)
        syy = np.where(crit, parcels.syy_c, 0.0)
        sxy = np.where(crit, parcels.sxy_c, 0.0)
        # the most compressive principal direction of the frozen state
        theta = 0.5 * np.arctan2(-2.0 * sxy, syy - sxx)
        eta = np.where(crit, p / (2.0 * self.e**2 * self.delta_min), 0.0)
        return eta, np.cos(theta), np.sin(theta)

    @property
    def releases_on_load(self) -> bool:  # type: ignore[override]
        """True with ``release="load"`` (the simulator then calls :meth:`release_loaded`)."""
        return self.release == "load" and self.stoppage != "off"

    def release_loaded(
        self, parcels: Parcels, held: np.ndarray, net: np.ndarray, load: np.ndarray
    ) -> np.ndarray:
        """Release held parcels carried beyond their own load (``release="load"``).

        Parameters
        ----------
        parcels : Parcels
            Their ``critical``/``stopped`` flags and eq. 50 memory are reset in place.
        held : ndarray of bool, shape (n,)
            The parcels held at rest this step.
        net : ndarray, shape (n, 2)
            The acceleration the step's forces would give each parcel at rest, m/s^2.
        load : ndarray, shape (n,)
            The magnitude of each parcel's own water drag at rest, per unit mass, m/s^2.

        Returns
        -------
        ndarray of bool
            The released parcels: ``held & (|net| > release_load_ratio * load)``.
        """
        held = np.asarray(held, dtype=bool)
        if not self.releases_on_load or not held.any():
            return np.zeros(parcels.n, dtype=bool)
        net = np.asarray(net, dtype=np.float64)
        leave = held & (np.hypot(net[:, 0], net[:, 1])
                        > self.release_load_ratio * np.asarray(load, dtype=np.float64))
        self.release_parcels(parcels, leave)
        return leave

    @staticmethod
    def release_parcels(parcels: Parcels, mask: np.ndarray) -> None:
        """Return the parcels selected by ``mask`` to the plain law.

        Clears ``critical`` and ``stopped`` and resets the eq. 50 memory to NaN.
        An integrator can call this, e.g. for stopped parcels on which the net
        force would accelerate them.
        """
        mask = np.asarray(mask, dtype=bool)
        if not mask.any():
            return
        parcels.critical[mask] = False
        parcels.stopped[mask] = False
        parcels.sxx_c[mask] = np.nan
        parcels.syy_c[mask] = np.nan
        parcels.sxy_c[mask] = np.nan
        parcels.pressure_c[mask] = np.nan
