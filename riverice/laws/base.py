"""The constitutive-law contract: stress from velocity gradient and ice state."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from riverice.parcels import Parcels
from riverice.registry import Registry


@dataclass(frozen=True)
class StrainRates:
    """Velocity gradient of each parcel (eqs. 25-28), 1/s."""

    dudx: np.ndarray
    dudy: np.ndarray
    dvdx: np.ndarray
    dvdy: np.ndarray

    @property
    def exx(self) -> np.ndarray:
        """Normal strain rate du/dx, 1/s."""
        return self.dudx

    @property
    def eyy(self) -> np.ndarray:
        """Normal strain rate dv/dy, 1/s."""
        return self.dvdy

    @property
    def exy(self) -> np.ndarray:
        """Shear strain rate (dv/dx + du/dy)/2, 1/s."""
        return 0.5 * (self.dvdx + self.dudy)

    @property
    def divergence(self) -> np.ndarray:
        """D_I = du/dx + dv/dy, 1/s."""
        return self.dudx + self.dvdy


class ConstitutiveLaw(ABC):
    """Maps strain rates and ice state to the stress of each parcel.

    A law object holds only parameters (set in the constructor). Anything that
    evolves with the run (critical-stoppage memory, stopped flags) lives in the
    :class:`~riverice.parcels.Parcels` arrays, so a law can be swapped or a run
    checkpointed without hidden state.

    Attributes
    ----------
    prognostic : bool
        True for a law whose stress is a state advanced over each time step
        (it needs ``dt`` in :meth:`stress`, e.g. the elastic-viscous-plastic
        law); False (default) for a law whose stress is a function of the
        current strain rates.
    uses_load_direction : bool
        True for a law whose :meth:`stress` takes a keyword ``load_direction``
        (the water drag direction, per parcel) that orients its rest state
        (the ``"pariset-hausser"`` stoppage); False (default) otherwise.
    releases_on_load : bool
        True for a law that releases a stopped parcel when the force holding it
        at rest grows beyond a bound (:meth:`release_loaded`, called by the
        simulator with the forces of the step); False (default) otherwise.
    """

    prognostic: bool = False
    uses_load_direction: bool = False
    releases_on_load: bool = False

    def release_loaded(
        self, parcels: Parcels, held: np.ndarray, net: np.ndarray, load: np.ndarray
    ) -> np.ndarray:
        """Release held parcels whose holding force is too large; returns the released mask.

        ``held`` selects the parcels held at rest, ``net`` (m/s^2, shape (n, 2)) is the
        acceleration the forces of the step would give them at rest and ``load``
        (m/s^2, shape (n,)) the magnitude of their own water drag at rest. The
        default releases none.
        """
        return np.zeros(parcels.n, dtype=bool)

    @abstractmethod
    def ice_strength(self, thickness: np.ndarray, concentration: np.ndarray) -> np.ndarray:
        """Ice strength P, Pa (eq. 7 for the paper's law)."""

    @abstractmethod
    def stress(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(sxx, syy, sxy)`` in Pa.

        A law with memory (the critical stoppage of eq. 50) reads and updates the
        memory arrays of ``parcels`` in place; a memoryless law ignores it.

        ``dt`` (s) is the time step over which the stress is advanced. Only laws
        with a prognostic stress (e.g. ``"elastic-viscous-plastic"``) need it; the
        others ignore it. It is keyword-only and optional, so a caller written
        for the three-argument form keeps working.
        """

    def viscosities(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Bulk and shear viscosities ``(zeta, eta)`` linearising the law at ``rates``, Pa s.

        With ``sigma = 2 eta eps + (zeta - eta) D_I I + sigma_0`` (the form of
        eq. 5) these are the coefficients an integrator needs for the explicit
        viscous time-step limit or an implicit viscous step. The default is
        zero viscosity (the stress is then treated as a frozen explicit force);
        laws override it.
        """
        n = np.asarray(rates.divergence).shape[0]
        return np.zeros(n), np.zeros(n)

    @property
    def needs_time_step(self) -> bool:
        """True if :meth:`stress` requires the keyword ``dt`` (prognostic stress)."""
        return False

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in vars(self).items() if not k.startswith("_"))
        return f"{type(self).__name__}({params})"


def check_law_inputs(rates: StrainRates, pressure: ArrayLike,
                     parcels: Parcels | None = None) -> None:
    """Raise ValueError if the strain rates, pressure and parcels do not match in length.

    ``pressure`` may be a scalar (broadcast) or an array of the rates' shape;
    ``parcels``, if given, must have one row per strain-rate entry.
    """
    n = np.shape(rates.divergence)
    for name in ("dudx", "dudy", "dvdx", "dvdy"):
        if np.shape(getattr(rates, name)) != n:
            raise ValueError(
                f"rates.{name} has shape {np.shape(getattr(rates, name))}, expected {n} "
                "(all four velocity-gradient components must match)"
            )
    ps = np.shape(pressure)
    if ps not in ((), n):
        raise ValueError(f"pressure has shape {ps}; expected a scalar or the rates' shape {n}")
    if parcels is not None and (parcels.n,) != n:
        raise ValueError(f"parcels.n = {parcels.n} does not match the {n} strain-rate entries")


LAWS: Registry[ConstitutiveLaw] = Registry("constitutive law")
