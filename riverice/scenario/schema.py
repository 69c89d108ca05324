"""The scenario schema: every section, key, type, default, unit and allowed range.

A scenario is a TOML document with the sections below. Every key has a
default, so an empty file is a valid scenario (the Fig. 3 channel with a
coarse parcel size); a scenario file only states what differs. The schema is
data (:data:`SCHEMA`), so that validation, the resolved scenario writer and the
documentation's table of keys (docs/scenario_keys.rst) all read the same table.

Units are SI: m, s, m/s, m^3/s, kg/m^3.

Sections
--------
``[scenario]``
    name and description (free text), and the plug-in modules whose methods
    ``[methods]`` may name (``plugins``).
``[geometry]``
    a straight channel (``length`` x ``width``) or two bank polylines, the ice
    booms (``booms``: a list of polylines, each holding all ice) and an optional
    ``outflow_x`` section.
``[hydraulics]``
    the prescribed current (``current_u``, ``current_v``, ``surface_slope``,
    ``depth``) or the finite-element settings (``bathymetry`` file, ``discharge``,
    ``downstream_stage``, Manning coefficients, mesh spacing), and the
    ice-water ``coupling_interval``.
``[ice]``
    initial cover (``thickness``, ``concentration``, ``parcel_size``, extent),
    material (``max_concentration``, ``friction_angle``, ``drag_coefficient``,
    ``bank_friction``) and the upstream inflow.
``[methods]``
    one registered method per family, by name.
``[options.<family>]``
    keyword arguments for the constructor of the chosen method (checked
    against its signature); ``[options.simulation]`` for the Simulation itself
    (e.g. ``damping_time``, ``smoothing_floor``).
``[processes]``
    the switchable processes of the paper's conclusion (entrainment,
    erosion, the boom's limiting load), all off by default (the paper's base run).
``[time]``
    ``end``, ``output_interval``, ``checkpoint_interval``, ``courant``,
    ``max_steps``.
``[output]``
    ``directory``, which files to write (snapshots, VTK, figures) and how many
    checkpoints to keep.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

#: Short spellings accepted by ``--set`` and ``--vary`` and the scenario key each stands for.
KEY_ALIASES: dict[str, str] = {
    "flow.discharge": "hydraulics.discharge",
    "flow.downstream_stage": "hydraulics.downstream_stage",
    "ice.manning": "hydraulics.manning_ice",
    "bed.manning": "hydraulics.manning_bed",
}

#: Families whose method is chosen by name in ``[methods]``: key -> (module, registry attribute).
METHOD_FAMILIES: dict[str, tuple[str, str]] = {
    "kernel": ("riverice.kernels", "KERNELS"),
    "neighbour_search": ("riverice.neighbours", "NEIGHBOUR_SEARCHES"),
    "law": ("riverice.laws", "LAWS"),
    "boundary": ("riverice.boundaries", "BOUNDARIES"),
    "hydrodynamics": ("riverice.hydro", "HYDRODYNAMICS"),
    "integrator": ("riverice.integrators", "INTEGRATORS"),
}


@dataclass(frozen=True)
class Key:
    """One scenario key: its type, default, unit, allowed range and meaning.

    Parameters
    ----------
    kind : str
        ``"float"``, ``"int"``, ``"bool"``, ``"str"``, ``"path"`` (a file name,
        relative to the scenario file; empty = none), ``"method"`` (a registered
        name), ``"polyline"`` (a list of at least two ``[x, y]`` points, m),
        ``"polylines"`` (a list of polylines), ``"pair"`` (two numbers
        ``[a, b]`` with ``a < b``).
    default : object
        Value used when the scenario does not set the key. ``None`` means
        "not set" (the key is then derived from others; see ``doc``).
    doc : str
        One-line meaning, with the unit.
    low, high : float, optional
        Allowed interval for numbers (``None`` = unbounded).
    low_open, high_open : bool
        Whether the interval excludes its ends.
    choices : tuple of str, optional
        Allowed strings.
    """

    kind: str
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] | None = None

    def allowed(self) -> str:
        """Human-readable allowed values, e.g. ``"(0, inf)"`` or ``"one of 'a', 'b'"``."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind in ("float", "int"):
            lo = "-inf" if self.low is None else repr(self.low)
            hi = "inf" if self.high is None else repr(self.high)
            lb = "(" if (self.low_open or self.low is None) else "["
            hb = ")" if (self.high_open or self.high is None) else "]"
            return f"a{'n integer' if self.kind == 'int' else ' number'} in {lb}{lo}, {hi}{hb}"
        return {
            "bool": "true or false",
            "str": "a string",
            "path": "a file name (string; empty for none)",
            "method": "a registered method name",
            "polyline": "a list of at least two [x, y] points",
            "polylines": "a list of polylines, each a list of at least two [x, y] points",
            "pair": "two numbers [a, b] with a < b",
            "modules": "a list of .py files (relative to the scenario) or module names",
        }[self.kind]


def _pos(doc: str, default: Any, **kw: Any) -> Key:
    return Key("float", default, doc, low=0.0, low_open=True, **kw)


def _nonneg(doc: str, default: Any, **kw: Any) -> Key:
    return Key("float", default, doc, low=0.0, **kw)


#: The scenario schema: section -> key -> :class:`Key`.
SCHEMA: dict[str, dict[str, Key]] = {
    "scenario": {
        "name": Key("str", "scenario", "Short name; the default output folder is named after it."),
        "description": Key("str", "", "Free text shown by `riverice list`."),
        "plugins": Key(
            "modules",
            [],
            "Plug-in methods: .py files (relative to the scenario) or module names, imported "
            "before [methods] is read (each registers its classes by name).",
        ),
    },
    "geometry": {
        "length": _pos("Channel length along x for a straight channel, m (with bank "
                       "polylines: their x extent, derived).", 5000.0),
        "width": _pos("Channel width along y for a straight channel, m (with bank "
                      "polylines: their mean width, area over mean bank length, derived).",
                      500.0),
        "left_bank": Key(
            "polyline", None, "Left bank (y large) as [[x, y], ...], m; overrides length/width."
        ),
        "right_bank": Key(
            "polyline", None, "Right bank (y = 0 side) as [[x, y], ...], m; with left_bank."
        ),
        "booms": Key(
            "polylines",
            [[[4500.0, 0.0], [4500.0, 500.0]]],
            "Ice booms, each a polyline [[x, y], ...] across the channel, m (hold all ice).",
        ),
        "boom_bins": Key(
            "int", 10, "Bins along each boom for its load distribution (N/m per bin).", low=1
        ),
        "outflow_x": Key(
            "float",
            None,
            "x of the straight section across the channel where parcels leave (removed and "
            "counted), m, for ice flowing towards +x (default: the section across the banks' "
            "last points, wherever they run; the water's outflow stays there).",
        ),
    },
    "hydraulics": {
        "current_u": Key("float", 0.6, "Prescribed current, x component, m/s."),
        "current_v": Key("float", 0.0, "Prescribed current, y component, m/s."),
        "surface_slope": Key(
            "float", 0.0, "Prescribed water-surface slope d(eta)/dx (dimensionless, eqs. 33-34)."
        ),
        "depth": _pos("Water depth, m: of the prescribed current (for grounding); with the "
                      "finite-element model, the outflow depth when downstream_stage is not "
                      "set (no effect when it is); the static-jam sweep member's depth.", 10.0),
        "bathymetry": Key(
            "path", "", "Bathymetry file for the finite-element model (relative to the scenario)."
        ),
        "bed_elevation": Key("float", 0.0, "Flat bed elevation when no bathymetry file, m."),
        "bed_slope": _nonneg("Bed slope along the channel (drop per metre of its midline) "
                             "without a bathymetry file.", 0.0),
        "discharge": _nonneg("Upstream water discharge, m^3/s (finite-element model).", 0.0),
        "downstream_stage": Key(
            "float", None, "Downstream water-surface elevation, m (finite-element model)."
        ),
        "manning_bed": Key("float", 0.03, "Manning coefficient of the bed, s/m^(1/3) (not "
                           "Strickler's k = 1/n).", low=0.0, low_open=True, high=1.0),
        "manning_ice": Key(
            "float",
            0.03,
            "Manning coefficient n_i of the ice underside (Table I: 0.02-0.06).",
            low=0.0,
            low_open=True,
            high=1.0,
        ),
        "mesh_spacing": _pos("Target node spacing of the generated mesh, m.", 50.0),
        "spin_up": _nonneg(
            "Simulated time the finite-element model runs alone before the ice starts, s.", 0.0
        ),
        "coupling_interval": Key(
            "float",
            None,
            "Ice-water coupling interval, s (default: every ice step).",
            low=0.0,
            low_open=True,
        ),
    },
    "ice": {
        "thickness": _pos("Initial (and inflow) single-layer thickness t_io, m.", 0.2),
        "concentration": Key(
            "float",
            0.6,
            "Initial area concentration N (dimensionless).",
            low=0.0,
            low_open=True,
            high=1.0,
        ),
        "parcel_size": _pos("Initial parcel spacing sqrt(dA_0) = l_0, m.", 50.0),
        "initial_cover": Key(
            "bool", True, "Start with ice over ice.extent (false: open water, inflow only)."
        ),
        "extent": Key(
            "pair", None, "Initial cover from x = a to x = b, m (default: 0 to the first boom)."
        ),
        "max_concentration": Key(
            "float",
            0.6,
            "N_max, maximum concentration (Table I: 0.6).",
            low=0.0,
            low_open=True,
            high=1.0,
        ),
        "friction_angle": Key(
            "float",
            46.0,
            "Internal friction angle phi, degrees (Table I: 46).",
            low=0.0,
            low_open=True,
            high=90.0,
            high_open=True,
        ),
        "drag_coefficient": _nonneg("Water drag coefficient C_w (eqs. 31-32; paper: 0.02).", 0.02),
        "bank_friction": Key(
            "float", 0.0, "Bank friction coefficient tan(phi_B) of eq. 40 (a coefficient, not "
            "an angle; 0 = frictionless; paper: 1.04).", low=0.0, high=10.0,
        ),
        "bed_friction": Key(
            "float", 0.0, "Bed friction coefficient tan(phi_b) of eq. 37 on grounded ice (a "
            "coefficient, not an angle; 0 = none; the paper gives no value: the section 5 "
            "study takes 1.04, as the banks'). Above 0 the parcels it holds are also the "
            "grounded ice of the finite-element model (eqs. 12-13).", low=0.0, high=10.0,
        ),
        "density": _pos("Ice density rho_i, kg/m^3.", 917.0),
        "inflow_discharge": _nonneg("Upstream ice inflow, m^3/s of ice (0 = none).", 0.0),
        "inflow_concentration": Key(
            "float", 0.6, "Concentration of the inflowing ice.", low=0.0, low_open=True, high=1.0
        ),
        "inflow_thickness": _pos("Thickness of the inflowing ice, m.", 0.2),
    },
    "methods": {
        "kernel": Key("method", "gaussian", "Smoothing kernel (riverice list: kernels)."),
        "neighbour_search": Key("method", "heapsort", "Neighbour search (paper section 3.5)."),
        "law": Key("method", "viscous-plastic", "Constitutive law (eqs. 5-7, 50)."),
        "boundary": Key("method", "images", "Boundary treatment (section 3.3)."),
        "hydrodynamics": Key(
            "method", "uniform", "Hydrodynamic model: a prescribed current or 'finite-element'."
        ),
        "integrator": Key(
            "method",
            "leapfrog-implicit",
            "Time integrator: 'leapfrog-rk4' (the paper's eq. 35 with RK4 drag) or "
            "'leapfrog-implicit' (implicit viscous stress; much larger steps).",
        ),
    },
    "processes": {
        "entrainment": Key(
            "bool", False, "Ice entrainment (floe under-turning) at booms and the jam's edge."
        ),
        "erosion": Key("bool", False, "Erosion of the jam's underside above a critical velocity."),
        "boom_limit": _nonneg(
            "Boom design load, N/m: above it the boom submerges and lets ice pass "
            "(0 = the boom holds any load, the paper's base run).",
            0.0,
        ),
    },
    "time": {
        "end": _pos("Simulated time at which the run stops, s.", 3600.0),
        "output_interval": _pos("Simulated time between snapshots, s.", 300.0),
        "checkpoint_interval": _pos("Simulated time between checkpoints, s.", 600.0),
        "courant": Key(
            "float", 1.0, "Courant number beta of eq. 36.", low=0.0, low_open=True, high=10.0
        ),
        "max_dt": Key("float", None, "Upper bound on the time step, s.", low=0.0, low_open=True),
        "rest_speed": _nonneg(
            "Stop early once every parcel is slower than this, m/s (0 = never; paper: 5e-4).", 0.0
        ),
        "rest_after": _nonneg("The rest criterion is checked only after this time, s.", 600.0),
        "max_steps": Key(
            "int",
            0,
            "Stop after this many steps (0 = no limit; for tests and quick looks).",
            low=0,
        ),
    },
    "output": {
        "directory": Key("str", "", "Output folder (default: ./riverice-output/<scenario.name>)."),
        "snapshots": Key("bool", True, "Write netCDF snapshots at every output_interval."),
        "vtk": Key("bool", False, "Also write VTK (.vtp parcels, .vtu mesh) for ParaView."),
        "figures": Key("bool", True, "Draw the standard figures (PNG) at the end of the run."),
        "checkpoints_kept": Key("int", 2, "How many checkpoints to keep (oldest removed).", low=1),
        "profile_points": Key(
            "int", 200, "Points of the along-channel profiles stored in snapshots.", low=2
        ),
    },
}

#: Sections holding free-form tables (method options), checked against constructor signatures.
OPEN_SECTIONS: tuple[str, ...] = ("options",)

#: Option tables that are not a method family: name -> (module, class).
OPTION_TARGETS: dict[str, tuple[str, str]] = {
    "simulation": ("riverice.simulation", "Simulation"),
    "entrainment": ("riverice.processes.entrainment", "Entrainment"),
    "erosion": ("riverice.processes.erosion", "UnderIceErosion"),
    "boom_limit": ("riverice.processes.boom_limit", "BoomLimit"),
}

#: Constructor arguments of an ``[options.<family>]`` target that the scenario builder
#: sets from other keys: family -> argument -> where to set it instead.
OPTION_SET_ELSEWHERE: dict[str, dict[str, str]] = {
    "simulation": {
        "parcels": "the [ice] section (initial cover)",
        "channel": "the [geometry] section",
        "kernel": "methods.kernel",
        "neighbour_search": "methods.neighbour_search",
        "law": "methods.law",
        "boundary": "methods.boundary",
        "hydrodynamics": "methods.hydrodynamics",
        "integrator": "methods.integrator",
        "forces": "ice.drag_coefficient",
        "inflow": "the ice.inflow_* keys",
        "max_concentration": "ice.max_concentration",
        "rho_ice": "ice.density",
        "coupling_interval": "hydraulics.coupling_interval",
    },
    # the parts' parameters that [ice] and [time] set (an option here replaced them
    # silently, and the resolved file still showed the [ice] value)
    "law": {"friction_angle_deg": "ice.friction_angle"},
    "boundary": {"friction_coefficient": "ice.bank_friction"},
    "integrator": {"courant": "time.courant"},
    # the water model's parameters the builder derives from [hydraulics] (an option here
    # used to replace them silently: hydraulics.current_u then had no effect)
    "hydrodynamics": {
        "velocity": "hydraulics.current_u and hydraulics.current_v",
        "surface_slope": "hydraulics.surface_slope",
        "depth": "hydraulics.depth",
        "initial_stage": "hydraulics.downstream_stage (or depth)",
        "outflow_stage": "hydraulics.downstream_stage (or depth)",
        "inflow_discharge": "hydraulics.discharge",
        "initial_discharge": "hydraulics.discharge",
        "manning_bed": "hydraulics.manning_bed",
        "manning_ice": "hydraulics.manning_ice",
        "max_concentration": "ice.max_concentration",
    },
}


def defaults() -> dict[str, dict[str, Any]]:
    """The scenario with every key at its default (``None`` = not set; TOML files omit those)."""
    out: dict[str, dict[str, Any]] = {}
    for section, keys in SCHEMA.items():
        out[section] = {k: _copy(key.default) for k, key in keys.items()}
    out["options"] = {}
    return out


def _copy(value: Any) -> Any:
    if isinstance(value, list):
        return [_copy(v) for v in value]
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    return value


#: The [hydraulics] keys each hydrodynamics of a scenario file reads (riverice.scenario.build);
#: the other keys of the section are read by every method (``depth``, ``coupling_interval``).
HYDRAULICS_READ_ONLY_BY: dict[str, tuple[str, ...]] = {
    "uniform": ("current_u", "current_v", "surface_slope"),
    "finite-element": ("bathymetry", "bed_elevation", "bed_slope", "discharge",
                       "downstream_stage", "manning_bed", "manning_ice", "mesh_spacing",
                       "spin_up"),
}


def unused_hydraulics_keys(hydrodynamics: str, keys: Iterable[str]) -> dict[str, str]:
    """The ``keys`` of [hydraulics] that ``hydrodynamics`` does not read, with the reader.

    Parameters
    ----------
    hydrodynamics : str
        ``methods.hydrodynamics`` of the scenario.
    keys : iterable of str
        Keys of the [hydraulics] section (without the section name).

    Returns
    -------
    dict
        ``{key: name of the method that reads it}`` for every key read only by another
        method; empty if all are read.
    """
    out: dict[str, str] = {}
    if hydrodynamics not in HYDRAULICS_READ_ONLY_BY:  # a method of the user's: unknown
        return out
    for key in keys:
        for method, read in HYDRAULICS_READ_ONLY_BY.items():
            if key in read and method != hydrodynamics:
                out[key] = method
    return out
