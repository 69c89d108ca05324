"""Linearisation of a constitutive law about the current strain rates.

Both integrators need the viscosities of the law: the explicit one for its
viscous time-step limit, the implicit one to treat the viscous stress
implicitly. Written as ``sigma = 2 eta eps + (zeta - eta) D_I I + sigma_0``
(eq. 5), a law is linearised as (zeta, eta) frozen over a step.
"""

from __future__ import annotations

import inspect

import numpy as np

from riverice.laws.base import ConstitutiveLaw, StrainRates
from riverice.parcels import Parcels


def law_viscosities(law: ConstitutiveLaw, rates: StrainRates, pressure: np.ndarray,
                    parcels: Parcels | None = None, include_critical: bool = False,
                    dt: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Bulk and shear viscosities (zeta, eta) of ``law`` at ``rates``, Pa s.

    - A law with a ``viscosities(rates, pressure, parcels)`` method is asked;
      ``dt`` (s) is passed on as the keyword ``dt`` if that method takes it
      (the :class:`~riverice.laws.base.ConstitutiveLaw` signature does: the
      elastic-viscous-plastic law's effective viscosities are those of one
      step of length dt). With ``include_critical=True`` the law is asked
      without ``parcels``, so that a law with the critical stoppage of eq. 50
      (which gives zero viscosity to its critical parcels: their stress does
      not depend on the strain rate) returns the capped viscosities of eq. 6
      for them too (see :class:`~riverice.integrators.LeapfrogImplicit`).
    - Otherwise, ``"viscous-plastic"``: eq. 6 with the law's floor
      Delta_min, zero for critical parcels unless ``include_critical``;
      ``"linear-viscous"``: its constants; any other law: zeros (its stress
      is treated explicitly).

    Parameters
    ----------
    law : ConstitutiveLaw
        The law.
    rates : StrainRates
        Velocity gradient of each parcel, 1/s.
    pressure : ndarray, shape (n,)
        Ice strength P, Pa.
    parcels : Parcels, optional
        The parcels (critical-stoppage state).
    include_critical : bool
        Viscosities of eq. 6 also for parcels in the critical state.
    dt : float, optional
        The time step the law's stress is advanced over, s (None: the law's
        own default, for the EVP law the limit of a long step).

    Returns
    -------
    zeta, eta : ndarray, shape (n,)
        Pa s.
    """
    n = np.asarray(pressure).shape[0]
    if hasattr(law, "viscosities"):
        kwargs = {"dt": dt} if dt is not None and _takes_dt(law.viscosities) else {}
        from riverice.laws.contract import checked_output

        zeta, eta = checked_output(
            law, "viscosities",
            law.viscosities(rates, pressure, None if include_critical else parcels, **kwargs),
            n, 2)
        return zeta, eta
    name = getattr(law, "registry_name", "")
    if name == "viscous-plastic":
        from riverice.laws.viscous_plastic import hibler_viscosities

        zeta, eta = hibler_viscosities(rates, pressure, law.e, law.delta_min)
        if (parcels is not None and getattr(law, "stoppage", "off") != "off"
                and not include_critical):
            crit = parcels.critical
            zeta = np.where(crit, 0.0, zeta)
            eta = np.where(crit, 0.0, eta)
        return zeta, eta
    if name == "linear-viscous":
        return np.full(n, float(law.zeta)), np.full(n, float(law.eta))
    return np.zeros(n), np.zeros(n)


def _takes_dt(method) -> bool:
    """True if ``method`` accepts a keyword ``dt`` (or any keyword)."""
    func = getattr(method, "__func__", method)
    cached = _TAKES_DT.get(func)
    if cached is None:
        try:
            params = inspect.signature(method).parameters.values()
        except (TypeError, ValueError):
            params = ()
        cached = any(q.name == "dt" and q.kind in (q.KEYWORD_ONLY, q.POSITIONAL_OR_KEYWORD)
                     or q.kind == q.VAR_KEYWORD for q in params)
        _TAKES_DT[func] = cached
    return cached


_TAKES_DT: dict = {}


def viscous_time_step(zeta: np.ndarray, eta: np.ndarray, concentration: np.ndarray,
                      thickness: np.ndarray, density: np.ndarray, smoothing_length: np.ndarray,
                      coefficient: float = 0.1) -> float:
    """Explicit viscous limit ``C min_k l_k^2 M_k / ((zeta + eta) N t)_k``, s.

    The momentum diffusivity of eq. 5 in eq. 1 is ``nu = (zeta + eta) N t / M``
    (m^2/s); an explicit step is stable for ``dt < C l^2 / nu`` (so ``dt ~ C l^2 M
    Delta_min / P``: milliseconds, docs/theory.rst, "Time stepping"). C = 0.1 was found stable for
    the Gaussian kernel with l = parcel spacing.
    """
    nu = (zeta + eta) * concentration * thickness / density
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = coefficient * smoothing_length**2 / nu
    dt = dt[np.isfinite(dt) & (nu > 0)]
    return float(dt.min()) if dt.size else float("inf")
