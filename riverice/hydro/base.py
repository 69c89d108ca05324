"""The hydrodynamics contract: what the ice sees of the water, and how water advances."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from riverice.parcels import Parcels
from riverice.registry import Registry


@dataclass(frozen=True)
class WaterSample:
    """Water state at a set of points (the coupling from water to ice).

    Attributes
    ----------
    u, v : ndarray
        Depth-averaged current V_w, m/s.
    eta : ndarray
        Water-surface elevation, m.
    deta_dx, deta_dy : ndarray
        Surface slope components (eqs. 33-34), dimensionless.
    depth : ndarray
        Total water depth H, m (``inf`` where the model has no bed, e.g. a
        prescribed current on deep water).
    """

    u: np.ndarray
    v: np.ndarray
    eta: np.ndarray
    deta_dx: np.ndarray
    deta_dy: np.ndarray
    depth: np.ndarray


class Hydrodynamics(ABC):
    """A water model the ice simulator can sample and advance.

    The simulator calls :meth:`sample` at parcel positions every ice step and
    :meth:`advance` once per coupling interval, handing over the parcels; the
    model transfers the ice cover to its own points itself (for the finite-element
    model: kernel interpolation onto the nodes).
    """

    time: float = 0.0

    @abstractmethod
    def sample(self, points: np.ndarray, time: float | None = None) -> WaterSample:
        """Water state at ``points`` (shape (n, 2), m) at ``time`` (s; default: model time)."""

    @abstractmethod
    def advance(self, dt: float, parcels: Parcels | None = None) -> None:
        """Advance the water by ``dt`` seconds under the ice cover given by ``parcels``."""

    def stable_time_step(self) -> float:
        """Largest stable time step of the water model, s (``inf`` if unconstrained)."""
        return float("inf")


HYDRODYNAMICS: Registry[Hydrodynamics] = Registry("hydrodynamics")
