"""The ice layer seen by the water: ice state on the mesh nodes, eqs. 8-9 and 12-13.

Symbols (SI): N concentration, t ice thickness (m), t' = rho_i t / rho the submerged
thickness (m), V the ice velocity (m/s), H the total depth (m), Delta H the submerged
ice-layer thickness: t' for floating ice, H for grounded ice (eqs. 12-13), m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from riverice.constants import RHO_ICE, RHO_WATER
from riverice.validation import check_finite_array

#: Seepage coefficient lambda of eq. 9, m/s (field average for breakup jams).
SEEPAGE_COEFFICIENT = 1.6


@dataclass
class IceCover:
    """Ice state on the ``n`` mesh nodes.

    Attributes
    ----------
    concentration : ndarray (n,)
        N in [0, 1] (1: a solid sheet; grounded ice needs N < 0.99).
    thickness : ndarray (n,)
        Ice-layer thickness t_i >= 0, m.
    velocity : ndarray (n, 2)
        Ice velocity V, m/s.
    grounded : ndarray of bool (n,)
        Ice resting on the bed: there q_l = 0 and water passes through the ice only.
    """

    concentration: np.ndarray
    thickness: np.ndarray
    velocity: np.ndarray
    grounded: np.ndarray

    @classmethod
    def open_water(cls, n: int) -> IceCover:
        """No ice on ``n`` nodes."""
        return cls(np.zeros(n), np.zeros(n), np.zeros((n, 2)), np.zeros(n, dtype=bool))

    @classmethod
    def uniform(
        cls,
        n: int,
        concentration: float,
        thickness: float,
        velocity: tuple[float, float] = (0.0, 0.0),
        grounded: bool = False,
    ) -> IceCover:
        """The same ice on all ``n`` nodes."""
        return cls(
            np.full(n, float(concentration)),
            np.full(n, float(thickness)),
            np.tile(np.asarray(velocity, np.float64), (n, 1)),
            np.full(n, bool(grounded)),
        )

    def validate(self, n: int) -> None:
        """Raise ValueError naming the first bad entry (shape, range)."""
        for name in ("concentration", "thickness", "grounded"):
            a = getattr(self, name)
            if np.shape(a) != (n,):
                raise ValueError(f"ice cover {name} must have shape ({n},), got {np.shape(a)}")
        if np.shape(self.velocity) != (n, 2):
            raise ValueError(
                f"ice cover velocity must have shape ({n}, 2), got {np.shape(self.velocity)}"
            )
        check_finite_array("ice cover velocity", self.velocity)
        for name, lo, hi in (("concentration", 0.0, 1.0), ("thickness", 0.0, np.inf)):
            a = np.asarray(getattr(self, name), np.float64)
            bad = ~(np.isfinite(a) & (a >= lo) & (a <= hi))
            if bad.any():
                k = int(np.argmax(bad))
                raise ValueError(
                    f"ice cover {name}[{k}] = {a[k]!r} is outside the allowed range [{lo}, {hi}]"
                )
        packed = np.asarray(self.grounded, bool) & (np.asarray(self.concentration) >= 0.99)
        if packed.any():
            k = int(np.argmax(packed))
            raise ValueError(
                f"ice cover concentration[{k}] = {self.concentration[k]!r} at a grounded node: "
                "grounded ice must leave pores for the water (N < 0.99, eq. 12)"
            )

    def submerged_thickness(self) -> np.ndarray:
        """Submerged thickness t' = rho_i t / rho, m (eq. 10)."""
        return RHO_ICE * self.thickness / RHO_WATER


def ice_layer_thickness(
    depth: np.ndarray, submerged: np.ndarray, grounded: np.ndarray
) -> np.ndarray:
    """Delta H: t' where the ice floats (eq. 10), the whole depth H where grounded (eq. 12), m."""
    return np.where(grounded, depth, np.minimum(submerged, depth))


def water_storage(depth: np.ndarray, concentration: np.ndarray, layer: np.ndarray) -> np.ndarray:
    """Water volume per unit area, H - N Delta H, m (the bracket of eq. 10 divided by rho,
    without the ice; eq. 12 when grounded: (1 - N) H)."""
    return depth - concentration * layer


def ice_carried_discharge(
    velocity: np.ndarray, layer: np.ndarray, concentration: np.ndarray
) -> np.ndarray:
    """Water moving with the ice, q_i = V Delta H (1 - N), m^2/s (eq. 8), shape (n, 2)."""
    return velocity * (layer * (1.0 - concentration))[:, None]


def seepage_discharge(
    deta_dx: np.ndarray,
    deta_dy: np.ndarray,
    layer: np.ndarray,
    coefficient: float = SEEPAGE_COEFFICIENT,
    gradient_floor: float = 1e-5,
) -> tuple[np.ndarray, np.ndarray]:
    """Seepage discharge q_s = V_s Delta H with V_s = lambda sqrt(J) down the gradient (eqs. 8-9).

    ``q_s = -lambda Delta H grad(eta) / sqrt(max(J, J_0))`` with J = |grad eta|, m^2/s.

    Parameters
    ----------
    deta_dx, deta_dy : ndarray
        Surface slope components.
    layer : ndarray
        Delta H, m.
    coefficient : float
        lambda, m/s (eq. 9; 1.6 m/s by default).
    gradient_floor : float
        J_0: below it the law is continued linearly (Darcy-like,
        V_s = lambda J / sqrt(J_0)). Ergun's law is linear at small gradients too; the
        floor keeps the effective diffusivity lambda Delta H / sqrt(J) of the explicit
        scheme finite (it bounds the time step, see ``stable_time_step``).
    """
    j = np.hypot(deta_dx, deta_dy)
    f = -coefficient * layer / np.sqrt(np.maximum(j, gradient_floor))
    return f * deta_dx, f * deta_dy
