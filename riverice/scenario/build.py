"""Turn a validated scenario into a coupled :class:`riverice.simulation.Simulation`.

What each section becomes:

* ``[geometry]`` -> a :class:`~riverice.geometry.channel.Channel` (straight
  ``length`` x ``width`` reach, or the two bank polylines, both listed from
  upstream to downstream) with one :class:`~riverice.geometry.channel.Boom` per
  polyline in ``booms`` (loads in ``boom_bins`` bins along it);
* ``[ice]`` -> square parcels of side ``parcel_size`` filling
  ``extent`` across the channel (eq. 43 masses), the material parameters of
  the law (``friction_angle``, ``max_concentration``), the bank friction of the
  boundary treatment (eq. 40), the water drag C_w (eqs. 31-32) and an upstream
  :class:`~riverice.inflow.IceInflow` when ``inflow_discharge > 0``;
* ``[hydraulics]`` -> the hydrodynamic model named by
  ``methods.hydrodynamics``: ``"uniform"`` gets the prescribed current, slope
  and depth; ``"finite-element"`` gets a structured channel mesh (or the mesh
  of a ``bathymetry`` file), the discharge, stage and Manning coefficients, and
  is spun up alone for ``spin_up`` seconds before the ice starts;
* ``[methods]`` and ``[options.<family>]`` -> each method by registry name,
  built with the scenario-derived parameters above, overridden by the options
  table; ``[options.simulation]`` goes to the Simulation itself;
* ``[processes]`` -> :mod:`riverice.processes` observers kept in
  ``sim.processes`` and applied by the runner after every step, before the
  outputs see the state (options in ``[options.entrainment]``,
  ``[options.erosion]``, ``[options.boom_limit]``).

A bathymetry file is a gridded bed elevation: ``.npz`` or netCDF (``.nc``)
with 1-D ``x`` (nx), ``y`` (ny) and 2-D ``z`` (nx, ny), or a text file with
three columns x y z (whitespace or commas) covering a regular grid.
"""

from __future__ import annotations

import inspect
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from riverice.scenario.errors import ScenarioError
from riverice.scenario.load import Scenario


def _accepts(cls: type, name: str) -> bool:
    params = inspect.signature(cls).parameters
    return name in params or any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())


def _create(registry: Any, name: str, derived: dict[str, Any], options: dict[str, Any]) -> Any:
    """Instantiate ``name`` with the scenario-derived parameters it accepts, then the options."""
    cls = registry.get(name)
    kwargs = {k: v for k, v in derived.items() if _accepts(cls, k)}
    kwargs.update(options)
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{registry.family} {name!r} with {kwargs}: {exc}") from None


def banks_of(data: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Left and right bank vertices (upstream to downstream), m."""
    geo = data["geometry"]
    if geo.get("left_bank") is not None:
        return np.asarray(geo["left_bank"], float), np.asarray(geo["right_bank"], float)
    length, width = geo["length"], geo["width"]
    return np.array([[0.0, width], [length, width]]), np.array([[0.0, 0.0], [length, 0.0]])


#: Material constants that several parts of a simulation share: the option name, the
#: ``[ice]`` key that sets it for every part.
SHARED_MATERIAL = {"max_concentration": "max_concentration", "rho_ice": "density"}


def _check_material_options(opts: dict[str, Any], ice: dict[str, Any]) -> None:
    """Refuse an ``[options.*]`` value of a shared material constant that differs from [ice]."""
    for family, given in opts.items():
        for name, ice_key in SHARED_MATERIAL.items():
            if name in given and not np.isclose(float(given[name]), float(ice[ice_key]),
                                                rtol=1e-12, atol=0.0):
                raise ScenarioError(
                    f"options.{family}.{name} = {given[name]!r} differs from ice.{ice_key} = "
                    f"{ice[ice_key]!r}; it is one material constant of every part of the "
                    f"simulation: set ice.{ice_key} instead", f"options.{family}.{name}")


def build_channel(data: dict[str, Any]) -> Any:
    """The :class:`~riverice.geometry.channel.Channel` of ``[geometry]``."""
    from riverice.geometry.channel import Boom, Channel

    left, right = banks_of(data)
    bins = int(data["geometry"]["boom_bins"])
    booms = [Boom(b, name=f"boom{k}", n_bins=bins) for k, b in enumerate(data["geometry"]["booms"])]
    try:
        channel = Channel(left, right, booms)
    except ValueError as exc:
        raise ScenarioError(f"[geometry]: {exc}") from None
    x_out = data["geometry"].get("outflow_x")
    if x_out is not None and not np.isclose(x_out, float(channel.outflow.vertices[:, 0].max()),
                                            rtol=0.0, atol=1e-9 * max(1.0, abs(x_out))):
        try:
            channel.set_outflow_at(x_out)
        except ValueError as exc:
            raise ScenarioError(f"geometry.outflow_x: {exc}", "geometry.outflow_x") from None
    return channel


def build_parcels(data: dict[str, Any], channel: Any) -> Any:
    """Square parcels of side ``ice.parcel_size`` over ``ice.extent`` inside the channel.

    With ``ice.initial_cover = false`` there are none (open water; ice may enter by inflow).
    """
    from riverice.parcels import Parcels
    from riverice.simulation import lattice_parcels

    ice = data["ice"]
    if not ice["initial_cover"]:
        return Parcels.from_arrays(np.zeros((0, 2)), [], [], [], [])
    left, right = banks_of(data)
    y0 = float(min(left[:, 1].min(), right[:, 1].min()))
    y1 = float(max(left[:, 1].max(), right[:, 1].max()))
    x0, x1 = ice["extent"]
    parcels = lattice_parcels(
        x0,
        x1,
        y0,
        y1,
        ice["parcel_size"],
        ice["thickness"],
        ice["concentration"],
        rho_ice=ice["density"],
    )
    inside = channel.contains(parcels.position)
    if not inside.all():
        parcels = parcels.select(inside)
    if parcels.n == 0:
        raise ScenarioError(
            f"ice.extent = {ice['extent']} places no parcel inside the channel", "ice.extent"
        )
    return parcels


def read_bathymetry(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gridded bed elevation (x (nx,), y (ny,), z (nx, ny)), m, from a file (module docstring).

    Raises
    ------
    ScenarioError
        If the file cannot be read as a regular grid (the message says why).
    """
    path = Path(path)
    try:
        if path.suffix == ".npz":
            with np.load(path) as f:
                x, y, z = (np.asarray(f[k], float) for k in ("x", "y", "z"))
        elif path.suffix in (".nc", ".nc4", ".cdf"):
            import xarray as xr

            with xr.open_dataset(path) as ds:
                x, y = ds["x"].values.astype(float), ds["y"].values.astype(float)
                z = ds["z"].transpose(*ds["x"].dims, *ds["y"].dims).values.astype(float)
        else:
            cols = np.loadtxt(path, delimiter="," if path.suffix == ".csv" else None, ndmin=2)
            if cols.shape[1] != 3:
                raise ValueError(f"expected 3 columns x y z, found {cols.shape[1]}")
            x, y = np.unique(cols[:, 0]), np.unique(cols[:, 1])
            if x.size * y.size != cols.shape[0]:
                raise ValueError(
                    f"{cols.shape[0]} points do not form a regular {x.size} x {y.size} grid"
                )
            z = np.full((x.size, y.size), np.nan)
            z[np.searchsorted(x, cols[:, 0]), np.searchsorted(y, cols[:, 1])] = cols[:, 2]
    except (OSError, KeyError, ValueError) as exc:
        raise ScenarioError(
            f"hydraulics.bathymetry = {str(path)!r} cannot be read: {exc}", "hydraulics.bathymetry"
        ) from None
    if z.shape != (x.size, y.size) or not np.all(np.isfinite(z)):
        raise ScenarioError(
            f"hydraulics.bathymetry = {str(path)!r}: z must be finite with shape (nx, ny) = "
            f"({x.size}, {y.size}), got {z.shape}",
            "hydraulics.bathymetry",
        )
    return x, y, z


def build_hydrodynamics(data: dict[str, Any]) -> Any:
    """The water model named by ``methods.hydrodynamics``, set up from ``[hydraulics]``."""
    from riverice.hydro import HYDRODYNAMICS

    name = data["methods"]["hydrodynamics"]
    hyd = data["hydraulics"]
    options = dict(data["options"].get("hydrodynamics", {}))
    if name == "uniform":
        derived = {
            "velocity": (hyd["current_u"], hyd["current_v"]),
            "surface_slope": (hyd["surface_slope"], 0.0),
            "depth": hyd["depth"],
        }
        return _create(HYDRODYNAMICS, name, derived, options)
    if name == "finite-element":
        return _finite_element(data, options)
    raise ScenarioError(
        f"methods.hydrodynamics = {name!r} cannot be described by a scenario file (it needs "
        "Python objects); use the Python API, or one of 'uniform', 'finite-element'",
        "methods.hydrodynamics",
    )


def _mean_width(left: np.ndarray, right: np.ndarray, geo: dict[str, Any]) -> float:
    """Mean width of the channel, m: of the paired bank vertices, else of its two ends."""
    if left.shape == right.shape:
        return float(np.mean(np.hypot(*(left - right).T)))
    return 0.5 * (float(np.hypot(*(left[0] - right[0])))
                  + float(np.hypot(*(left[-1] - right[-1]))))


def _check_covers_banks(mesh: Any, left: np.ndarray, right: np.ndarray, x: np.ndarray,
                        y: np.ndarray, source: str) -> None:
    """Refuse a bathymetry mesh that leaves the channel uncovered by more than two cells.

    The mesh keeps the grid cells inside the banks, so a strip up to one cell wide along
    them is outside it by construction; a grid that does not reach a bank leaves more.
    """
    from riverice.hydro.coverage import bank_gap

    cell = float(np.hypot(np.max(np.diff(x)), np.max(np.diff(y))))
    gap, where = bank_gap(mesh, left, right, step=0.5 * cell)
    if gap > 2.0 * cell:
        raise ScenarioError(
            f"hydraulics.bathymetry = {source!r}: the grid does not cover the channel: the "
            f"bank at ({where[0]:.6g}, {where[1]:.6g}) m is {gap:.4g} m outside the mesh of "
            f"its wet cells (grid cells up to {cell:.4g} m across; ice there would take the "
            "water of the nearest node); allowed: a grid spanning the banks (x "
            f"{min(left[:, 0].min(), right[:, 0].min()):.6g}..."
            f"{max(left[:, 0].max(), right[:, 0].max()):.6g} m, y "
            f"{min(left[:, 1].min(), right[:, 1].min()):.6g}..."
            f"{max(left[:, 1].max(), right[:, 1].max()):.6g} m; the grid's: x "
            f"{x.min():.6g}...{x.max():.6g}, y {y.min():.6g}...{y.max():.6g})",
            "hydraulics.bathymetry")


def _finite_element(data: dict[str, Any], options: dict[str, Any]) -> Any:
    from riverice.hydro import HYDRODYNAMICS
    from riverice.hydro.generators import bank_mesh, bathymetry_mesh

    hyd, geo = data["hydraulics"], data["geometry"]
    if not hyd["discharge"] > 0:
        raise ScenarioError(
            "hydraulics.discharge = 0.0: the finite-element model needs an upstream discharge "
            "> 0 m^3/s",
            "hydraulics.discharge",
        )
    left, right = banks_of(data)
    if hyd["bathymetry"]:
        x, y, z = read_bathymetry(hyd["bathymetry"])
        mesh = bathymetry_mesh(x, y, z, left, right)
        bed_out = float(np.min(np.broadcast_to(mesh.bed, (mesh.n_nodes,))[
            mesh.nodes_tagged("outflow")]))  # the outflow section's lowest bed
        _check_covers_banks(mesh, left, right, x, y, hyd["bathymetry"])
    else:
        # the mesh follows the banks (a reach that narrows, widens or bends is covered as
        # drawn; a mesh of the mean width around the midline left a narrowing reach's
        # banks up to a quarter of the width outside the water and put water beyond them)
        if left.shape == right.shape:
            centre = 0.5 * (left + right)
            width = float(np.mean(np.hypot(*(left - right).T)))
        else:
            centre = np.array([0.5 * (left[0] + right[0]), 0.5 * (left[-1] + right[-1])])
            width = 0.5 * (float(np.hypot(*(left[0] - right[0])))
                           + float(np.hypot(*(left[-1] - right[-1]))))
        length = float(np.sum(np.hypot(*np.diff(centre, axis=0).T)))
        spacing = hyd["mesh_spacing"]
        z0, slope = hyd["bed_elevation"], hyd["bed_slope"]
        along, across = max(2, round(length / spacing)), max(2, round(width / spacing))
        if spacing > width:
            warnings.warn(
                f"hydraulics.mesh_spacing = {spacing!r} m is wider than the {width:.4g} m "
                f"channel: the mesh takes its least, {across} cells across, which do not "
                f"resolve a cross-section's current (a spacing of {width / 3:.3g} m or less "
                "gives 3)", stacklevel=2)
        nodes = (along + 1) * (across + 1)
        if nodes > 1_000_000:
            warnings.warn(
                f"hydraulics.mesh_spacing = {spacing!r} m makes a mesh of about {nodes:.3g} "
                f"nodes ({along} x {across} cells): building it and each water step take "
                "long (a 1e5-node step takes about 7 ms on 2 cores), and it needs about "
                f"{nodes * 3.1e-6:.2g} GB (3.1 kB a node, measured at 9e5 nodes)",
                stacklevel=2)
        try:
            mesh = bank_mesh(left, right, along, across,
                             bed=(lambda s, n: z0 - slope * s) if slope else z0)
        except ValueError as exc:
            raise ScenarioError(
                f"hydraulics.mesh_spacing = {spacing!r} m: the mesh between the banks "
                f"cannot be built ({exc}); allowed: banks that do not cross, and a spacing "
                "along a bend no larger than its inner radius", "hydraulics.mesh_spacing"
            ) from None
        bed_out = float(np.mean(np.broadcast_to(mesh.bed, (mesh.n_nodes,))[
            mesh.nodes_tagged("outflow")]))  # z0 - slope * (the midline's length)
    stage = hyd.get("downstream_stage")
    if stage is None:
        stage = bed_out + hyd["depth"]
        warnings.warn(
            f"hydraulics.downstream_stage is not set: the outflow stage is the outflow bed "
            f"{bed_out:.6g} m + hydraulics.depth {hyd['depth']:.6g} m = {stage:.6g} m "
            "(set downstream_stage, a water-surface elevation in m, to choose it)",
            stacklevel=2)
    outflow_bed = np.broadcast_to(mesh.bed, (mesh.n_nodes,))[mesh.nodes_tagged("outflow")]
    if outflow_bed.size and not stage > float(outflow_bed.max()):
        given = hyd.get("downstream_stage") is not None
        raise ScenarioError(
            (f"hydraulics.downstream_stage = {stage!r} m" if given else
             f"the outflow stage {stage:.6g} m (its lowest bed + hydraulics.depth)")
            + f" is not above the bed at the outflow section ({float(outflow_bed.min()):.6g}"
            f"..{float(outflow_bed.max()):.6g} m); allowed: a water-surface elevation above "
            "it (a stage, not a depth; the model does not wet and dry)" + (
                "" if given else ": set hydraulics.downstream_stage, or a larger depth"),
            "hydraulics.downstream_stage" if given else "hydraulics.depth")
    initial = stage
    if hyd["bed_slope"]:
        # start near the steady M1/M2 profile: the level pool below the downstream stage and
        # Manning's normal depth above it (a uniform depth parallel to the bed, far above
        # normal depth, drained as a seiche of many times the inflow through the outflow)
        unit_q = hyd["discharge"] / _mean_width(left, right, geo)
        normal = (hyd["manning_bed"] * unit_q / np.sqrt(hyd["bed_slope"])) ** 0.6
        initial = np.maximum(stage, mesh.bed + normal)
        froude = unit_q / (normal * np.sqrt(9.81 * normal))
        if froude >= 1.0:
            warnings.warn(
                f"hydraulics: the normal flow is supercritical (Froude number {froude:.2f} >= 1 "
                f"at normal depth {normal:.3g} m for discharge {hyd['discharge']} m^3/s, "
                f"bed_slope {hyd['bed_slope']}, manning_bed {hyd['manning_bed']}); the "
                "finite-element model's boundary set (upstream discharge, downstream stage) "
                "is for subcritical flow and may collapse or stop",
                stacklevel=2,
            )
    derived = {
        "initial_stage": initial,
        "inflow_discharge": hyd["discharge"],
        # start from the uniform unit discharge Q / W (not from rest: no start-up surge)
        "initial_discharge": (hyd["discharge"] / _mean_width(left, right, geo), 0.0),
        "outflow_stage": stage,
        "manning_bed": hyd["manning_bed"],
        "manning_ice": hyd["manning_ice"],
        "max_concentration": min(data["ice"]["max_concentration"], 0.999),
    }
    cls = HYDRODYNAMICS.get("finite-element")
    kwargs = {k: v for k, v in derived.items() if _accepts(cls, k)}
    kwargs.update(options)
    try:
        model = cls(mesh, **kwargs)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"finite-element hydrodynamics: {exc}") from None
    if hyd["spin_up"] > 0:
        from riverice.hydro.fem import NegativeDepthError

        try:
            model.run(model.time + hyd["spin_up"])
        except NegativeDepthError as exc:
            raise ScenarioError(
                f"hydraulics.spin_up = {hyd['spin_up']!r} s: the open-water spin-up failed "
                f"({exc}); check the discharge, stage and bed: a stage near the bed, a bed "
                "above the stage upstream or a supercritical flow dries a node",
                "hydraulics.spin_up") from None
        model.time = 0.0
    return model


def build_simulation(scenario: Scenario) -> Any:
    """Build the coupled :class:`~riverice.simulation.Simulation` ``scenario`` describes.

    Raises
    ------
    RuntimeError
        If the coupled simulator is not available in this installation.
    ScenarioError
        If a part cannot be built from the scenario (the message names the part).
    """
    try:
        from riverice.simulation import Simulation
    except ImportError as exc:
        raise RuntimeError(
            f"the coupled Simulation (riverice.simulation) is not available: {exc}"
        ) from None
    from riverice.boundaries import BOUNDARIES
    from riverice.forces import ExternalForces
    from riverice.inflow import IceInflow
    from riverice.integrators import INTEGRATORS
    from riverice.kernels import KERNELS
    from riverice.laws import LAWS
    from riverice.neighbours import NEIGHBOUR_SEARCHES

    data = scenario.data
    ice, methods, opts = data["ice"], data["methods"], data["options"]
    rho = ice["density"]
    _check_material_options(opts, ice)
    channel = build_channel(data)
    parcels = build_parcels(data, channel)
    material = {
        "friction_angle_deg": ice["friction_angle"],
        "max_concentration": ice["max_concentration"],
        "rho_ice": rho,
    }
    law = _create(LAWS, methods["law"], material, opts.get("law", {}))
    boundary = _create(
        BOUNDARIES,
        methods["boundary"],
        {"friction_coefficient": ice["bank_friction"], "rho_ice": rho},
        opts.get("boundary", {}),
    )
    kernel = _create(KERNELS, methods["kernel"], {}, opts.get("kernel", {}))
    search = _create(
        NEIGHBOUR_SEARCHES, methods["neighbour_search"], {}, opts.get("neighbour_search", {})
    )
    integrator = _create(
        INTEGRATORS,
        methods["integrator"],
        {"courant": data["time"]["courant"]},
        opts.get("integrator", {}),
    )
    hydro = build_hydrodynamics(data)
    forces = ExternalForces(water_drag_coefficient=ice["drag_coefficient"], rho_ice=rho,
                            bed_friction_coefficient=ice["bed_friction"])
    inflow = None
    if ice["inflow_discharge"] > 0:
        inflow = IceInflow(
            ice["inflow_discharge"],
            ice["inflow_concentration"],
            ice["inflow_thickness"],
            ice["parcel_size"],
            rho_ice=rho,
        )
    kwargs = dict(
        kernel=kernel,
        neighbour_search=search,
        law=law,
        boundary=boundary,
        hydrodynamics=hydro,
        integrator=integrator,
        forces=forces,
        inflow=inflow,
        max_concentration=ice["max_concentration"],
        rho_ice=rho,
        coupling_interval=data["hydraulics"]["coupling_interval"],
    )
    kwargs.update(opts.get("simulation", {}))
    if inflow is not None:
        _warn_if_inflow_packs(ice, channel, hydro)
    try:
        sim = Simulation(parcels, channel, **kwargs)
    except ValueError as exc:
        raise ScenarioError(f"the scenario does not make a valid simulation: {exc}") from None
    sim.processes = build_processes(data)
    return sim


def _warn_if_inflow_packs(ice: dict[str, Any], channel: Any, hydro: Any) -> None:
    """Warn when the inflow asks the ice to enter faster than the current carries it.

    The ice enters across the inflow section at concentration N and thickness t; a
    discharge Q_i needs the speed Q_i / (B N t), and entering slower the new ice packs
    at the section beyond N (found by an audit: 100 m^3/s became N 0.6, t 1.5 m).
    """
    section = channel.inflow.vertices
    width = float(np.hypot(*(section[1] - section[0])))
    needed = ice["inflow_discharge"] / (width * ice["inflow_concentration"]
                                        * ice["inflow_thickness"])
    points = section[0] + (section[1] - section[0]) * np.linspace(0.1, 0.9, 9)[:, None]
    water = hydro.sample(points, getattr(hydro, "time", 0.0))
    normal = np.array([-(section[1] - section[0])[1], (section[1] - section[0])[0]]) / width
    current = float(np.mean(np.abs(water.u * normal[0] + water.v * normal[1])))
    if needed > current:
        warnings.warn(
            f"ice.inflow_discharge = {ice['inflow_discharge']!r} m^3/s needs the ice to enter "
            f"at {needed:.3g} m/s (N = {ice['inflow_concentration']!r}, t = "
            f"{ice['inflow_thickness']!r} m across the {width:.4g} m inflow section), but the "
            f"current there is {current:.3g} m/s: the new ice will pack at the section beyond "
            "that concentration and thickness (a larger inflow_thickness or "
            "inflow_concentration, or a smaller discharge)", stacklevel=3)


def build_processes(data: dict[str, Any]) -> list[Any]:
    """The processes switched on in ``[processes]`` (applied after every step, in this order).

    They are kept on the simulation (``sim.processes``), so that a checkpoint
    holds their state (removed ice, events, submerged booms) with the rest.
    """
    proc, opts = data["processes"], data["options"]
    out: list[Any] = []
    if proc["entrainment"]:
        from riverice.processes.entrainment import Entrainment

        out.append(Entrainment(**opts.get("entrainment", {})))
    if proc["erosion"]:
        from riverice.processes.erosion import UnderIceErosion

        out.append(UnderIceErosion(**opts.get("erosion", {})))
    if proc["boom_limit"] > 0:
        from riverice.processes.boom_limit import BoomLimit

        kwargs = {"design_load": proc["boom_limit"], **opts.get("boom_limit", {})}
        out.append(BoomLimit(**kwargs))
    return out
