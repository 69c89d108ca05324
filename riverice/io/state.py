"""What the writers read from a running simulation (a small, duck-typed protocol).

The writers, observers and checkpoints work with any object that has

* ``parcels`` — a :class:`~riverice.parcels.Parcels`;
* ``time`` — simulated time, s; ``step_count`` — steps taken;
* ``step()`` — advance one step;

and optionally

* ``processes`` — callables ``process(sim)`` applied by the runner after every
  step, before the observers (entrainment, erosion, boom limit);
* ``dt`` — the last time step, s;
* ``hydro`` (or ``hydrodynamics``) — a :class:`~riverice.hydro.base.Hydrodynamics`;
  when it has a triangle mesh (``mesh.nodes`` (n, 2) and ``mesh.triangles``
  (m, 3), or ``nodes``/``triangles`` on the model itself) its node fields are
  written UGRID-style (see :data:`NODE_FIELDS`);
* ``booms`` (or ``channel.booms``) — objects with ``load_history`` and
  ``bin_edges`` (the last record is written), or ``load`` (N/m per station) or
  ``load_per_length()``; or ``boom_loads()`` on the simulation returning
  ``[{"station": ..., "load": ...}, ...]``;
* ``ice_volume_in`` / ``ice_volume_out`` — cumulative inflow/outflow of ice, m^3
  (or ``state.mass_in`` / ``state.mass_out`` in kg, as the Simulation keeps them).

These are read with :func:`getattr` and fall back gracefully, so that the
coupled :class:`~riverice.simulation.Simulation`, a test double or a user's
own stepper can all be written and checkpointed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from riverice.constants import RHO_ICE

#: Output name -> (candidate attribute names on the hydro model or its state, attributes).
NODE_FIELDS: dict[str, tuple[tuple[str, ...], dict[str, str]]] = {
    "depth": (
        ("depth", "H", "h", "water_depth"),
        {"units": "m", "long_name": "total water depth H"},
    ),
    "surface_elevation": (
        ("eta", "surface_elevation", "stage", "zeta"),
        {
            "units": "m",
            "standard_name": "water_surface_height_above_reference_datum",
            "long_name": "water-surface elevation eta",
        },
    ),
    "bed_elevation": (
        ("bed", "zb", "bed_elevation", "z_bed"),
        {"units": "m", "long_name": "bed elevation above the reference datum"},
    ),
    "discharge_x": (
        ("qx", "discharge_x", "q_x"),
        {"units": "m2 s-1", "long_name": "unit-width discharge, x component (lower layer q_l)"},
    ),
    "discharge_y": (
        ("qy", "discharge_y", "q_y"),
        {"units": "m2 s-1", "long_name": "unit-width discharge, y component (lower layer q_l)"},
    ),
    "under_ice_depth": (
        ("under_ice_depth", "h_under", "depth_under_ice", "H_prime"),
        {"units": "m", "long_name": "water depth under the ice H' = H - t_i'"},
    ),
    "ice_thickness": (
        ("ice_thickness", "node_thickness", "t_ice"),
        {"units": "m", "long_name": "ice thickness interpolated to the node"},
    ),
    "ice_concentration": (
        ("ice_concentration", "node_concentration", "N_ice"),
        {"units": "1", "long_name": "ice area concentration interpolated to the node"},
    ),
    "grounded": (
        ("grounded", "grounded_flag", "node_grounded"),
        {
            "units": "1",
            "long_name": "ice grounded on the bed at the node",
            "flag_values": "0 1",
            "flag_meanings": "floating grounded",
        },
    ),
}


@dataclass
class Mesh:
    """A triangle mesh: ``nodes`` (n, 2) in m and ``triangles`` (m, 3) node indices."""

    nodes: np.ndarray
    triangles: np.ndarray


def sim_time(sim: Any) -> float:
    """Simulated time of ``sim``, s."""
    return float(sim.time)


def sim_step(sim: Any) -> int:
    """Steps taken by ``sim``."""
    return int(getattr(sim, "step_count", getattr(sim, "steps", 0)))


def sim_dt(sim: Any) -> float:
    """Last time step of ``sim``, s (NaN if unknown): ``sim.dt`` or ``sim.state.dt_previous``."""
    dt = getattr(sim, "dt", None)
    if dt is None or callable(dt):
        dt = getattr(getattr(sim, "state", None), "dt_previous", None)
    return float("nan") if dt is None or callable(dt) else float(dt)


def hydro_of(sim: Any) -> Any:
    """The hydrodynamic model of ``sim``, or ``None``."""
    for name in ("hydro", "hydrodynamics", "water"):
        h = getattr(sim, name, None)
        if h is not None and hasattr(h, "sample"):
            return h
    return None


def mesh_of(hydro: Any) -> Mesh | None:
    """The triangle mesh of a hydro model, or ``None`` if it has none."""
    if hydro is None:
        return None
    holder = getattr(hydro, "mesh", hydro)
    nodes = next(
        (getattr(holder, n) for n in ("nodes", "points", "xy", "node_xy") if hasattr(holder, n)),
        None,
    )
    tris = next(
        (
            getattr(holder, n)
            for n in ("triangles", "elements", "cells", "faces")
            if hasattr(holder, n)
        ),
        None,
    )
    if nodes is None or tris is None:
        return None
    nodes, tris = np.asarray(nodes, float), np.asarray(tris)
    if nodes.ndim != 2 or nodes.shape[1] != 2 or tris.ndim != 2 or tris.shape[1] != 3:
        return None
    return Mesh(nodes, tris.astype(np.int64))


def node_fields_of(hydro: Any, n_nodes: int) -> dict[str, np.ndarray]:
    """Node fields of the hydro model, by output name (those it has)."""
    if hydro is None:
        return {}
    given: dict[str, Any] = {}
    if callable(getattr(hydro, "node_fields", None)):
        given = dict(hydro.node_fields())
    given.update(_finite_element_fields(hydro, n_nodes))
    holders = [hydro, getattr(hydro, "state", None)]
    out: dict[str, np.ndarray] = {}
    for name, (candidates, _) in NODE_FIELDS.items():
        value = given.get(name)
        for cand in candidates:
            if value is not None:
                break
            value = given.get(cand)
            for h in holders:
                if value is None and h is not None and not callable(getattr(h, cand, None)):
                    value = getattr(h, cand, None)
        if value is None:
            continue
        arr = np.asarray(value)
        if arr.shape == (n_nodes,):
            out[name] = arr.astype(np.int8) if arr.dtype == bool else arr.astype(float)
    return out


def _finite_element_fields(hydro: Any, n_nodes: int) -> dict[str, Any]:
    """Fields of :class:`~riverice.hydro.fem.FiniteElementShallowWater` not held as plain arrays.

    Read from its public :meth:`~riverice.hydro.fem.FiniteElementShallowWater.node_fields`
    (discharge (n, 2) m^2/s, under-ice depth H' m, grounded flag, ice concentration and
    thickness, bed elevation m); a model without it contributes nothing here.
    """
    out: dict[str, Any] = {}
    fields_fn = getattr(hydro, "node_fields", None)
    if not callable(fields_fn):
        return out
    fields = fields_fn()
    q = fields.get("discharge")
    if q is not None and np.shape(q) == (n_nodes, 2):
        out["discharge_x"], out["discharge_y"] = np.asarray(q)[:, 0], np.asarray(q)[:, 1]
    for name, key in (
        ("under_ice_depth", "under_ice_depth"),
        ("grounded", "grounded"),
        ("ice_concentration", "ice_concentration"),
        ("ice_thickness", "ice_thickness"),
        ("bed_elevation", "bed"),
    ):
        if key in fields:
            out[name] = fields[key]
    return out


def boom_loads_of(sim: Any) -> list[dict[str, np.ndarray]]:
    """Per boom: ``{"station": arclength (m), "load": N/m, "x": .., "y": ..}``."""
    raw = None
    if callable(getattr(sim, "boom_loads", None)):
        raw = sim.boom_loads()
    elif getattr(sim, "booms", None) is not None:
        raw = sim.booms
    elif getattr(getattr(sim, "channel", None), "booms", None) is not None:
        raw = sim.channel.booms
    if raw is None:
        return []
    out = []
    for boom in raw:
        if hasattr(boom, "load_history") and hasattr(boom, "bin_edges"):
            edges = np.asarray(boom.bin_edges, float)
            station = 0.5 * (edges[:-1] + edges[1:])
            history = boom.load_history
            load = np.asarray(history[-1], float) if history else np.zeros(station.size)
        elif isinstance(boom, dict):
            load = np.asarray(boom.get("load", []), float)
            station = np.asarray(boom.get("station", np.arange(load.size)), float)
        else:
            if callable(getattr(boom, "load_per_length", None)):
                load = np.asarray(boom.load_per_length(), float)
            else:
                load = np.asarray(getattr(boom, "load", []), float)
            station = np.asarray(getattr(boom, "station", np.arange(load.size)), float)
        out.append({"station": np.atleast_1d(station), "load": np.atleast_1d(load)})
    return out


def ice_budget_of(sim: Any, rho_ice: float = RHO_ICE) -> dict[str, float]:
    """Ice volumes, m^3: in the domain (sum m / rho_i), and cumulative in and out."""
    p = sim.parcels
    state = getattr(sim, "state", None)
    vin = getattr(sim, "ice_volume_in", None)
    vout = getattr(sim, "ice_volume_out", None)
    if vin is None:
        vin = getattr(state, "mass_in", 0.0) / rho_ice
    if vout is None:
        vout = getattr(state, "mass_out", 0.0) / rho_ice
    return {
        "ice_volume_domain": float(np.sum(p.mass) / rho_ice),
        "ice_volume_in": float(vin or 0.0),
        "ice_volume_out": float(vout or 0.0),
    }
