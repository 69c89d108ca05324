"""Switchable physical processes acting on a running simulation.

A :class:`Process` is an observer of the :class:`riverice.simulation.Simulation`
(its public extension point: ``sim.run(until, observers=[...])`` calls each
observer with the simulation after every step). After step n it looks at the
state and changes it: removes ice (entrainment, erosion) or a boom (the boom's
limiting load). Because it runs between two steps, it acts with the step's
``dt`` (``sim.state.dt_previous``) and never changes the time step.

Every process keeps an account of what it did (:attr:`Process.removed_mass`,
kg, and :attr:`Process.events`), and adds the ice it takes off the surface to
``sim.state.mass_out`` so that the simulator's mass balance
(``Simulation.mass_balance_error``) still closes. Every process can be switched
off (``enabled=False``): then it does nothing at all, which is how the paper's
base run ("no entrainment or erosion, no ice passes the boom") is obtained.

The paper (section 5, conclusion) names the three processes but gives no
formulas; each module here states the criterion it uses and its source.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from riverice.registry import Registry


class Process(ABC):
    """A switchable process applied after every simulation step (see module).

    Parameters
    ----------
    enabled : bool
        If False the process does nothing.

    Attributes
    ----------
    removed_mass : float
        Ice mass taken off the surface layer so far, kg.
    events : list of dict
        One record per action: ``time`` (s), ``what``, and amounts (SI units).
    """

    name: str = "process"

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = bool(enabled)
        self.removed_mass = 0.0
        self.events: list[dict[str, Any]] = []

    def __call__(self, sim: Any) -> None:
        """Observer protocol: apply the process after a step (nothing if disabled)."""
        if not self.enabled:
            return
        dt = float(sim.state.dt_previous)
        if not np.isfinite(dt) or dt <= 0:
            return
        self.apply(sim, dt)

    def notify(self, sim: Any) -> None:
        """Alias of ``__call__`` (the ``notify`` observer protocol)."""
        self(sim)

    @abstractmethod
    def apply(self, sim: Any, dt: float) -> None:
        """Act on ``sim`` after a step of ``dt`` seconds."""

    # ------------------------------------------------------------ helpers
    def remove_parcels(self, sim: Any, mask: np.ndarray, what: str) -> float:
        """Take the parcels in ``mask`` off the surface; account for them; return the mass, kg."""
        mask = np.asarray(mask, dtype=bool)
        if not mask.any():
            return 0.0
        p = sim.state.parcels
        gone = float(p.mass[mask].sum())
        sim.state.parcels = p.select(~mask)
        sim.state.mass_out += gone
        self.removed_mass += gone
        self.events.append({"time": float(sim.time), "what": what, "parcels": int(mask.sum()),
                            "mass": gone})
        return gone

    def removed_volume(self, rho_ice: float) -> float:
        """Solid ice volume removed so far, m^3."""
        return self.removed_mass / rho_ice

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({params})"

    def parameters(self) -> dict[str, Any]:
        """Constructor parameters and their values (for ``repr`` and output metadata)."""
        return {"enabled": self.enabled}


#: Registry of the processes: ``PROCESSES.create("entrainment", ...)``.
PROCESSES: Registry[Process] = Registry("processes")


def single_layer_thickness(parcels: Any) -> np.ndarray:
    """Single-layer thickness t_io of each parcel, m.

    Reads ``parcels.single_layer_thickness``; without it, the thickness.
    """
    t_io = getattr(parcels, "single_layer_thickness", None)
    return np.asarray(parcels.thickness if t_io is None else t_io, dtype=np.float64)


def upstream_direction(sim: Any, points: np.ndarray) -> np.ndarray:
    """Unit vectors pointing upstream along the channel at ``points`` (k, 2).

    From the tangent of the left bank at the points' projection (the banks run
    from the inflow to the outflow, so minus the tangent points upstream).
    """
    proj = sim.channel.left_bank.project(np.asarray(points, dtype=np.float64))
    return -np.asarray(proj.tangent, dtype=np.float64)
