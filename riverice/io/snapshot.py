"""netCDF snapshots of the ice parcels (and the water mesh), readable with xarray.

One file per output time, ``snapshots/snapshot_<step>.nc``, holding

* dimension ``time`` (length 1) and ``parcel``: the particle variables ``x``,
  ``y``, ``u``, ``v``, ``mass``, ``thickness``, ``concentration``, ``density``,
  ``smoothing_length``, ``sxx``, ``syy``, ``sxy``, ``pressure``, ``stopped``,
  ``critical``, ``grounded``, ``parcel_id``;
* dimension ``profile``: along-channel profiles on the midline of the channel's
  sections (``profile_s``, the distance along it from the inflow section, and the
  points' ``profile_x``/``profile_y``; water-surface elevation ``profile_eta``,
  current ``profile_current_u``/``_v``); dimension ``ice_profile``: the ice volume
  per unit area ``ice_profile_volume_per_area`` = width-averaged N t, in strips
  across the channel at least two parcel sizes long (``ice_profile_s``, and the
  x of their centres ``ice_profile_x``): a bend is followed as its banks draw it;
* when the water model has a triangle mesh: a UGRID-1.0 mesh topology
  variable ``mesh`` with ``mesh_node_x``/``mesh_node_y`` and
  ``mesh_face_nodes``, and node fields (depth, surface elevation, discharge,
  under-ice depth, grounded flag, ...) on dimension ``mesh_node``.

Units follow CF (``m``, ``m s-1``, ``kg``, ``Pa``, ``1``). CF standard names
are given where one exists for the quantity (time, water-surface height);
the CF "sea_ice_*" names are deliberately not used for river ice. Booleans are
stored as ``int8`` with ``flag_values``/``flag_meanings``. Files are written to
a temporary name and renamed, so a reader never sees half a file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

import riverice
from riverice.constants import RHO_ICE
from riverice.io.atomic import atomic_write
from riverice.io.reading import load_dataset
from riverice.io.state import (
    NODE_FIELDS,
    hydro_of,
    mesh_of,
    node_fields_of,
    sim_dt,
    sim_step,
    sim_time,
)

#: Particle variable -> (Parcels attribute or callable, attributes).
PARCEL_VARIABLES: dict[str, tuple[Any, dict[str, str]]] = {
    "x": (lambda p: p.position[:, 0], {"units": "m", "long_name": "parcel centre, x"}),
    "y": (lambda p: p.position[:, 1], {"units": "m", "long_name": "parcel centre, y"}),
    "u": (
        lambda p: p.velocity[:, 0],
        {"units": "m s-1", "long_name": "parcel velocity, x (half step, eq. 35)"},
    ),
    "v": (
        lambda p: p.velocity[:, 1],
        {"units": "m s-1", "long_name": "parcel velocity, y (half step, eq. 35)"},
    ),
    "mass": ("mass", {"units": "kg", "long_name": "parcel mass m (eq. 43)"}),
    "thickness": ("thickness", {"units": "m", "long_name": "ice thickness t"}),
    "concentration": ("concentration", {"units": "1", "long_name": "ice area concentration N"}),
    "density": ("density", {"units": "kg m-2", "long_name": "2-D mass density M (eq. 18)"}),
    "smoothing_length": (
        "smoothing_length",
        {"units": "m", "long_name": "smoothing length l (eqs. 41-42)"},
    ),
    "sxx": ("sxx", {"units": "Pa", "long_name": "ice stress sigma_xx (eq. 5)"}),
    "syy": ("syy", {"units": "Pa", "long_name": "ice stress sigma_yy (eq. 5)"}),
    "sxy": ("sxy", {"units": "Pa", "long_name": "ice stress sigma_xy (eq. 5)"}),
    "pressure": ("pressure", {"units": "Pa", "long_name": "ice strength P (eq. 7)"}),
    "stopped": (
        "stopped",
        {
            "units": "1",
            "long_name": "parcel held at rest",
            "flag_values": "0 1",
            "flag_meanings": "moving stopped",
        },
    ),
    "critical": (
        "critical",
        {
            "units": "1",
            "long_name": "critical stoppage state (eq. 50)",
            "flag_values": "0 1",
            "flag_meanings": "free critical",
        },
    ),
    "grounded": (
        "grounded",
        {
            "units": "1",
            "long_name": "parcel grounded and held by the bed's friction (eq. 37; always "
                         "0 when ice.bed_friction = 0)",
            "flag_values": "0 1",
            "flag_meanings": "floating grounded",
        },
    ),
    "parcel_id": ("ids", {"long_name": "stable parcel identifier"}),
}


def _parcel_array(parcels: Any, source: Any) -> np.ndarray:
    arr = np.asarray(source(parcels) if callable(source) else getattr(parcels, source))
    return arr.astype(np.int8) if arr.dtype == bool else arr


_said_no_profile = False


def _warn_no_profile(exc: Exception) -> None:
    """Say once per process that the channel's profiles cannot be drawn, and why."""
    global _said_no_profile
    if not _said_no_profile:
        _said_no_profile = True
        import warnings

        warnings.warn(f"the snapshots carry no along-channel profiles: the banks cannot be cut "
                      f"into strips across the channel ({exc})", stacklevel=3)


def channel_outline(geometry: dict[str, Any] | None) -> tuple[float, float, Any]:
    """(x_min, x_max, width(x)) of the channel described by a scenario's ``[geometry]``.

    Kept for readers of old snapshots; the profiles are along the channel
    (:func:`channel_strips`), not along x.
    """
    if not geometry:
        return 0.0, 1.0, lambda x: np.ones_like(np.asarray(x, float))
    left, right = geometry.get("left_bank"), geometry.get("right_bank")
    if left is None or right is None:
        length, width = float(geometry["length"]), float(geometry["width"])
        return 0.0, length, lambda x: np.full_like(np.asarray(x, float), width)
    lb, rb = np.asarray(left, float), np.asarray(right, float)
    lb, rb = lb[np.argsort(lb[:, 0])], rb[np.argsort(rb[:, 0])]
    x0, x1 = max(lb[0, 0], rb[0, 0]), min(lb[-1, 0], rb[-1, 0])

    def width(x: np.ndarray) -> np.ndarray:
        return np.abs(np.interp(x, lb[:, 0], lb[:, 1]) - np.interp(x, rb[:, 0], rb[:, 1]))

    return float(x0), float(x1), width


def _banks(geometry: dict[str, Any] | None) -> tuple[np.ndarray, np.ndarray]:
    """The left and right banks of a scenario's ``[geometry]``, (k, 2) each, m."""
    if not geometry:
        return np.array([[0.0, 1.0], [1.0, 1.0]]), np.array([[0.0, 0.0], [1.0, 0.0]])
    if geometry.get("left_bank") is None or geometry.get("right_bank") is None:
        length, width = float(geometry["length"]), float(geometry["width"])
        return (np.array([[0.0, width], [length, width]]),
                np.array([[0.0, 0.0], [length, 0.0]]))
    return np.asarray(geometry["left_bank"], float), np.asarray(geometry["right_bank"], float)


def channel_strips(geometry: dict[str, Any] | None, n: int) -> dict[str, np.ndarray]:
    """The channel cut into about ``n`` strips across it, from the inflow section down.

    (More where fewer would turn a strip inside out across a sharp bend.)

    The strips are the cells of :func:`riverice.hydro.generators.bank_mesh` with one cell
    across: sections between stations on the two banks (one at every bank vertex), so
    that a bend, a widening or a narrowing is followed as the banks draw it. For a
    straight channel the sections are the lines x = const, equally spaced.

    Returns
    -------
    dict
        ``s`` (k + 1,): distance along the midline of the sections' midpoints, from
        the inflow section, m; ``midpoints`` (k + 1, 2), m; ``centres`` (k,): s of the
        strips' centres, m; ``area`` (k,): the strips' areas, m^2; ``mesh``: the strips
        as a :class:`~riverice.hydro.mesh.TriangleMesh` whose triangle t lies in strip
        ``t % k``.
    """
    from riverice.hydro.generators import bank_mesh

    left, right = _banks(geometry)
    n = max(1, int(n))
    for _ in range(6):
        try:  # a strip across a sharp bend can turn inside out: then finer strips
            mesh = bank_mesh(left, right, n, 1)
            break
        except ValueError:
            n *= 2
    else:  # banks no strips follow: a straight strip between the ends' midpoints
        mesh = bank_mesh(np.vstack([left[0], left[-1]]), np.vstack([right[0], right[-1]]),
                         max(1, int(n) // 64), 1)
    nodes = mesh.nodes.reshape(-1, 2, 2)  # station i: (right, left)
    mid = nodes.mean(axis=1)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(mid, axis=0).T))])
    k = mid.shape[0] - 1
    strip = np.arange(mesh.n_triangles) % k
    area = np.bincount(strip, weights=mesh.area, minlength=k)
    return {"s": s, "midpoints": mid, "centres": 0.5 * (s[:-1] + s[1:]), "area": area,
            "mesh": mesh}


def centreline(geometry: dict[str, Any] | None, n: int) -> np.ndarray:
    """About ``n`` points along the channel's midline, shape (k, 2), m (:func:`channel_strips`)."""
    return channel_strips(geometry, max(1, n - 1))["midpoints"]


def ice_profile_bins(geometry: dict[str, Any] | None, n: int, parcel_size: float | None) -> int:
    """Number of along-channel bins of the ice profile: ``n``, but no bin narrower than two
    parcel sizes (narrower bins alias the parcel lattice into a zig-zag)."""
    if not parcel_size:
        return n
    length = float(channel_strips(geometry, 256)["s"][-1])
    return int(max(2, min(n, round(length / (2.0 * parcel_size)))))


def ice_volume_profile(
    parcels: Any, geometry: dict[str, Any] | None, n: int, rho_ice: float = RHO_ICE
) -> tuple[np.ndarray, np.ndarray]:
    """Width-averaged ice volume per unit area (N t, m) in about ``n`` strips along the channel.

    Each parcel's ice volume ``m / rho_i`` (eq. 43) is summed over the strip of
    :func:`channel_strips` that holds it and divided by the strip's area. Under a jam
    at N = N_max this is ``N_max * t``. A parcel outside the channel (on a bank, in a
    gap of round-off) is counted in the strip of its nearest section. Returns (the
    strips' centres as distance along the channel from the inflow section, m; values).
    """
    from riverice.hydro.coupling import PointSampler

    strips = channel_strips(geometry, n)
    k = strips["centres"].size
    pos = np.asarray(parcels.position, dtype=np.float64).reshape(-1, 2)
    tri = PointSampler(strips["mesh"]).locate(pos)
    where = np.where(tri >= 0, tri % k, -1)
    if np.any(where < 0):
        from riverice.geometry.polyline import Polyline

        mid = Polyline(strips["midpoints"]).project(pos[where < 0]).arclength
        where[where < 0] = np.clip(np.searchsorted(strips["s"], mid) - 1, 0, k - 1)
    vol = np.bincount(where, weights=np.asarray(parcels.mass) / rho_ice, minlength=k)
    with np.errstate(invalid="ignore", divide="ignore"):
        return strips["centres"], np.where(strips["area"] > 0, vol / strips["area"], np.nan)


def snapshot_dataset(
    sim: Any, scenario: dict[str, Any] | None = None, attrs: dict[str, Any] | None = None
) -> xr.Dataset:
    """The state of ``sim`` as an :class:`xarray.Dataset` (see the module docstring).

    Parameters
    ----------
    sim : object
        A simulation (see :mod:`riverice.io.state` for what is read).
    scenario : dict, optional
        The resolved scenario data; used for the channel outline of the profiles
        and stored as global attributes ``scenario_name``.
    attrs : dict, optional
        Extra global attributes (e.g. an error message on a failure snapshot).
    """
    parcels = sim.parcels
    time = sim_time(sim)
    data_vars: dict[str, Any] = {}
    for name, (source, var_attrs) in PARCEL_VARIABLES.items():
        arr = _parcel_array(parcels, source)[np.newaxis, :]
        data_vars[name] = (("time", "parcel"), arr, dict(var_attrs))
    geometry = (scenario or {}).get("geometry")
    n_prof = int((scenario or {}).get("output", {}).get("profile_points", 200))
    ice = (scenario or {}).get("ice", {})
    rho_i = float(ice.get("density", RHO_ICE))
    try:
        n_ice = ice_profile_bins(geometry, n_prof, ice.get("parcel_size"))
        si, vpa = ice_volume_profile(parcels, geometry, n_ice, rho_i)
        ends = channel_strips(geometry, n_ice)["midpoints"]
        ice_xy = 0.5 * (ends[:-1] + ends[1:])
        profile = channel_strips(geometry, max(1, n_prof - 1))
        pts, sc = profile["midpoints"], profile["s"]
    except ValueError as exc:  # banks no strips across follow: no profile, not a failed run
        _warn_no_profile(exc)
        si, vpa, ice_xy = np.zeros(0), np.zeros(0), np.zeros((0, 2))
        pts, sc = np.zeros((0, 2)), np.zeros(0)
    data_vars["ice_profile_volume_per_area"] = (
        ("time", "ice_profile"),
        vpa[np.newaxis, :],
        {"units": "m", "long_name": "width-averaged ice volume per unit area (N t)"},
    )
    coords: dict[str, Any] = {
        "time": (
            "time",
            [time],
            {
                "units": "s",
                "standard_name": "time",
                "long_name": "simulated time since the start of the run",
            },
        ),
        "profile_s": ("profile", sc, {"units": "m", "long_name": "distance along the "
                                      "channel's midline from the inflow section"}),
        "profile_x": ("profile", pts[:, 0], {"units": "m",
                                             "long_name": "x of the profile points"}),
        "profile_y": ("profile", pts[:, 1], {"units": "m",
                                             "long_name": "y of the profile points"}),
        "ice_profile_s": ("ice_profile", si, {"units": "m", "long_name": "distance along the "
                                              "channel's midline of the ice-profile strips' "
                                              "centres, from the inflow section"}),
        "ice_profile_x": (
            "ice_profile",
            ice_xy[:, 0],
            {"units": "m", "long_name": "x of the ice-profile strips' centres"},
        ),
    }
    hydro = hydro_of(sim)
    if hydro is not None and len(pts):
        sample = hydro.sample(pts, time)
        data_vars["profile_eta"] = (
            ("time", "profile"),
            np.asarray(sample.eta, float).reshape(1, -1),
            {
                "units": "m",
                "standard_name": "water_surface_height_above_reference_datum",
                "long_name": "water-surface elevation on the centreline",
            },
        )
        for comp in ("u", "v"):
            data_vars[f"profile_current_{comp}"] = (
                ("time", "profile"),
                np.asarray(getattr(sample, comp), float).reshape(1, -1),
                {"units": "m s-1", "long_name": f"depth-averaged current {comp} on the centreline"},
            )
    mesh = mesh_of(hydro)
    if mesh is not None:
        data_vars["mesh"] = (
            (),
            np.int32(0),
            {
                "cf_role": "mesh_topology",
                "topology_dimension": 2,
                "node_coordinates": "mesh_node_x mesh_node_y",
                "face_node_connectivity": "mesh_face_nodes",
                "face_dimension": "mesh_face",
                "long_name": "finite-element mesh of the water model",
            },
        )
        coords["mesh_node_x"] = (
            "mesh_node",
            mesh.nodes[:, 0],
            {"units": "m", "long_name": "node x"},
        )
        coords["mesh_node_y"] = (
            "mesh_node",
            mesh.nodes[:, 1],
            {"units": "m", "long_name": "node y"},
        )
        data_vars["mesh_face_nodes"] = (
            ("mesh_face", "mesh_max_face_nodes"),
            mesh.triangles,
            {
                "cf_role": "face_node_connectivity",
                "start_index": 0,
                "long_name": "nodes of each triangle (counter-clockwise)",
            },
        )
        for name, arr in node_fields_of(hydro, mesh.nodes.shape[0]).items():
            var_attrs = dict(NODE_FIELDS[name][1])
            var_attrs.update(
                {"mesh": "mesh", "location": "node", "coordinates": "mesh_node_x mesh_node_y"}
            )
            data_vars[f"node_{name}"] = (("time", "mesh_node"), arr[np.newaxis, :], var_attrs)
    global_attrs = {
        "Conventions": "CF-1.8 UGRID-1.0" if mesh is not None else "CF-1.8",
        "title": "riverice snapshot: SPH river-ice parcels (Shen, Su & Liu 2000)",
        "source": f"riverice {riverice.__version__}",
        "step": sim_step(sim),
        "dt": sim_dt(sim),
        "n_parcels": int(parcels.n),
    }
    if scenario:
        global_attrs["scenario_name"] = str(scenario["scenario"]["name"])
    global_attrs.update(attrs or {})
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=global_attrs)


def write_snapshot(
    path: str | Path,
    sim: Any,
    scenario: dict[str, Any] | None = None,
    attrs: dict[str, Any] | None = None,
) -> Path:
    """Write :func:`snapshot_dataset` to ``path`` (netCDF4) atomically; return the path."""
    ds = snapshot_dataset(sim, scenario, attrs)
    return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4"))


def read_snapshot(path: str | Path) -> xr.Dataset:
    """Open a snapshot with xarray and load it into memory (the file is closed again)."""
    return load_dataset(path, "snapshot")


def snapshot_files(folder: str | Path) -> list[Path]:
    """Snapshot files of an output folder, in step order.

    Parameters
    ----------
    folder : str or Path
        A run's output folder (``riverice run --out``).

    Returns
    -------
    list of Path
        ``snapshots/snapshot_*.nc`` in step order; empty if the run wrote none.

    Raises
    ------
    FileNotFoundError
        If ``folder`` does not exist (a mistyped path would otherwise give an empty list).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"output folder {str(folder)!r} does not exist")
    return sorted((folder / "snapshots").glob("snapshot_*.nc"))
