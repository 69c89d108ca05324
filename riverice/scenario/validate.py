"""Validate a scenario dictionary against :data:`~riverice.scenario.schema.SCHEMA`.

Everything is checked before anything runs: unknown sections and keys (with
the closest known key suggested), types, ranges, registered method names
(the error lists the known names), method options against the chosen class's
constructor, files named by the scenario, and the consistency of the
geometry. The result is a new, fully resolved dictionary with every default
filled in.
"""

from __future__ import annotations

import difflib
import importlib
import inspect
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from riverice.scenario.errors import ScenarioError, ScenarioFileNotFoundError
from riverice.scenario.plugins import import_plugins
from riverice.scenario.schema import (
    METHOD_FAMILIES,
    OPEN_SECTIONS,
    OPTION_SET_ELSEWHERE,
    OPTION_TARGETS,
    SCHEMA,
    Key,
    defaults,
    unused_hydraulics_keys,
)


def default_registries() -> dict[str, Any]:
    """The registry of each method family, importing the built-in methods first.

    A family whose package does not exist (yet) maps to ``None``; its method
    name is then accepted unchecked.
    """
    import riverice.methods  # noqa: F401  (fills the registries)

    out: dict[str, Any] = {}
    for family, (module, attr) in METHOD_FAMILIES.items():
        try:
            out[family] = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError):
            out[family] = None
    return out


def _suggest(word: str, candidates: list[str]) -> str:
    close = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return f" Did you mean {close[0]!r}?" if close else ""


def _all_keys() -> dict[str, str]:
    return {key: section for section, keys in SCHEMA.items() for key in keys}


def _unknown_key(section: str, key: str) -> ScenarioError:
    known = list(SCHEMA[section])
    hint = _suggest(key, known)
    if not hint:
        elsewhere = _all_keys()
        if key in elsewhere:
            hint = f" Did you mean '{elsewhere[key]}.{key}'?"
        else:
            dotted = [f"{s}.{k}" for k, s in elsewhere.items()]
            close = difflib.get_close_matches(f"{section}.{key}", dotted, n=1, cutoff=0.6)
            hint = f" Did you mean {close[0]!r}?" if close else ""
    return ScenarioError(
        f"unknown key '{section}.{key}'.{hint} Known keys in [{section}]: {', '.join(known)}",
        key=f"{section}.{key}",
    )


def _type_error(name: str, value: Any, spec: Key) -> ScenarioError:
    return ScenarioError(
        f"{name} = {value!r} has the wrong type ({type(value).__name__}); "
        f"allowed: {spec.allowed()}",
        key=name,
    )


def _number(name: str, value: Any, spec: Key) -> float | int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _type_error(name, value, spec)
    if spec.kind == "int" and not isinstance(value, int):
        raise _type_error(name, value, spec)
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(f"{name} = {value!r} is not finite; allowed: {spec.allowed()}", name)
    lo, hi = spec.low, spec.high
    bad = (lo is not None and (value <= lo if spec.low_open else value < lo)) or (
        hi is not None and (value >= hi if spec.high_open else value > hi)
    )
    if bad:
        raise ScenarioError(f"{name} = {value!r} is out of range; allowed: {spec.allowed()}", name)
    return float(value) if spec.kind == "float" else int(value)


def _polyline(name: str, value: Any, spec: Key) -> list[list[float]]:
    if not isinstance(value, list) or len(value) < 2:
        raise _type_error(name, value, spec)
    points = []
    for k, p in enumerate(value):
        ok = (
            isinstance(p, list)
            and len(p) == 2
            and all(isinstance(c, int | float) and not isinstance(c, bool) for c in p)
        )
        if not ok or not all(math.isfinite(c) for c in p):
            raise ScenarioError(
                f"{name}[{k}] = {p!r} is not a point; allowed: {spec.allowed()} (finite numbers)",
                name,
            )
        points.append([float(p[0]), float(p[1])])
    for k in range(len(points) - 1):
        if points[k] == points[k + 1]:
            raise ScenarioError(f"{name}: points {k} and {k + 1} coincide ({points[k]})", name)
    return points


def _convert(name: str, value: Any, spec: Key, base_dir: Path | None, registry: Any) -> Any:
    kind = spec.kind
    if kind in ("float", "int"):
        return _number(name, value, spec)
    if kind == "bool":
        if not isinstance(value, bool):
            raise _type_error(name, value, spec)
        return value
    if kind in ("str", "path", "method"):
        if not isinstance(value, str):
            raise _type_error(name, value, spec)
        if spec.choices is not None and value not in spec.choices:
            raise ScenarioError(f"{name} = {value!r} is not allowed; {spec.allowed()}", name)
        if kind == "path" and value:
            path = Path(value).expanduser()
            if not path.is_absolute() and base_dir is not None:
                path = base_dir / path
            if not path.is_file():
                raise ScenarioFileNotFoundError(
                    f"{name} = {value!r}: file not found (looked for {path.resolve()})", name
                )
            return str(path.resolve())
        if kind == "method" and registry is not None:
            try:
                registry.get(value)
            except (ValueError, TypeError) as exc:
                raise ScenarioError(f"{name}: {exc}", name) from None
            return value.lower()
        return value
    if kind == "polyline":
        return _polyline(name, value, spec)
    if kind == "polylines":
        if not isinstance(value, list):
            raise _type_error(name, value, spec)
        return [_polyline(f"{name}[{k}]", v, spec) for k, v in enumerate(value)]
    if kind == "modules":
        if not isinstance(value, list):
            raise _type_error(name, value, spec)
        return import_plugins(value, base_dir, name)
    if kind == "pair":
        if not (isinstance(value, list) and len(value) == 2):
            raise _type_error(name, value, spec)
        a, b = (_number(name, v, Key("float", None, "")) for v in value)
        if not a < b:
            raise ScenarioError(f"{name} = {value!r}: need a < b; allowed: {spec.allowed()}", name)
        return [a, b]
    raise AssertionError(f"unknown key kind {kind!r}")  # pragma: no cover


def _check_options(
    options: Any, methods: dict[str, str], registries: dict[str, Any]
) -> dict[str, dict[str, Any]]:
    if not isinstance(options, dict):
        raise ScenarioError(f"[options] must be a table, got {options!r}", "options")
    out: dict[str, dict[str, Any]] = {}
    known = [*METHOD_FAMILIES, *OPTION_TARGETS]
    for family, table in options.items():
        if family not in known:
            raise ScenarioError(
                f"unknown section '[options.{family}]'.{_suggest(family, known)} "
                f"Known: {', '.join(f'options.{f}' for f in known)}",
                f"options.{family}",
            )
        if not isinstance(table, dict):
            raise ScenarioError(
                f"options.{family} must be a table of constructor arguments, got {table!r}",
                f"options.{family}",
            )
        cls = None
        if family in OPTION_TARGETS:
            module, attr = OPTION_TARGETS[family]
            try:
                cls = getattr(importlib.import_module(module), attr)
            except (ImportError, AttributeError):
                cls = None
        elif registries.get(family) is not None:
            cls = registries[family].get(methods[family])
        if cls is not None:
            params = inspect.signature(cls).parameters
            takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
            kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
            elsewhere = OPTION_SET_ELSEWHERE.get(family, {})
            named = [n for n, p in params.items() if p.kind in kinds and n not in elsewhere]
            for key in table:
                if key in elsewhere:
                    raise ScenarioError(
                        f"options.{family}.{key} is set by {elsewhere[key]}; set it there",
                        f"options.{family}.{key}",
                    )
                if not takes_any and key not in named:
                    label = methods.get(family, family)
                    emptied = ("" if family in OPTION_TARGETS else
                               f" (a table written for another method is emptied with "
                               f"--set 'options.{family}={{}}')")
                    raise ScenarioError(
                        f"unknown key 'options.{family}.{key}': {cls.__name__} "
                        f"({label!r}) takes {', '.join(named) or 'no options'}."
                        f"{_suggest(key, named)}{emptied}",
                        f"options.{family}.{key}",
                    )
                default = params[key].default if key in params else inspect.Parameter.empty
                if (isinstance(table[key], bool) and isinstance(default, int | float)
                        and not isinstance(default, bool)):
                    raise ScenarioError(
                        f"options.{family}.{key} = {str(table[key]).lower()} is a boolean; "
                        f"allowed: a number, as its default {default!r} "
                        f"({cls.__name__})", f"options.{family}.{key}")
        out[family] = dict(table)
    return out


def _first_boom_x(booms: list[list[list[float]]]) -> float | None:
    if not booms:
        return None
    return min(min(p[0] for p in boom) for boom in booms)


def _check_geometry(geo: dict[str, Any], ice: dict[str, Any]) -> None:
    left, right = geo.get("left_bank"), geo.get("right_bank")
    if (left is None) != (right is None):
        given = "geometry.left_bank" if left is not None else "geometry.right_bank"
        raise ScenarioError(
            f"{given} is set but not its partner: give both banks or neither", given
        )
    if left is None:
        length, width = geo["length"], geo["width"]
        for k, boom in enumerate(geo["booms"]):
            for p in boom:
                if not (0.0 <= p[0] <= length and 0.0 <= p[1] <= width):
                    raise ScenarioError(
                        f"geometry.booms[{k}] point {p} lies outside the channel "
                        f"[0, {length}] x [0, {width}] m",
                        "geometry.booms",
                    )
        if ice["parcel_size"] > width:
            raise ScenarioError(
                f"ice.parcel_size = {ice['parcel_size']!r} m exceeds geometry.width = {width!r} m; "
                "allowed: (0, width]",
                "ice.parcel_size",
            )
    else:
        xs = [p[0] for p in left + right]
        geo["length"] = max(xs) - min(xs)  # the x extent of the banks
        # the mean width, area over mean bank length (not the straight channel's default,
        # which the resolved file showed beside the banks as if it were used)
        lv, rv = np.asarray(left, dtype=float), np.asarray(right, dtype=float)
        x, y = np.vstack([lv, rv[::-1]]).T
        area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
        mean_length = 0.5 * sum(float(np.hypot(*np.diff(v, axis=0).T).sum()) for v in (lv, rv))
        geo["width"] = area / mean_length
    explicit_outflow = geo.get("outflow_x") is not None
    if left is None and not explicit_outflow:
        geo["outflow_x"] = geo["length"]  # the straight channel's own outflow section
    # custom banks without outflow_x keep it unset in the resolved scenario: the Channel
    # puts the section across the banks' last points (they may bulge past them or run
    # towards -x), and a re-run of the resolved file must not read it as set at an x
    x_out = (geo["outflow_x"] if geo.get("outflow_x") is not None
             else max(left[-1][0], right[-1][0]))
    if ice.get("extent") is None:
        x0 = min(p[0] for p in left + right) if left is not None else 0.0
        x1 = _first_boom_x(geo["booms"])
        ice["extent"] = [x0, x1 if x1 is not None else x_out]
    # "downstream" is +x for the straight channel and for a section set at x; custom banks
    # without outflow_x may run any way (the Simulation still refuses parcels off the ice)
    if not (explicit_outflow or left is None):
        return
    x_min = min(p[0] for p in left + right) if left is not None else 0.0
    if ice["extent"][0] < x_min:
        raise ScenarioError(
            f"ice.extent = {ice['extent']!r} m starts upstream of the channel, which begins at "
            f"x = {x_min!r} m; allowed: a start >= {x_min!r} m (the cover would be cut there "
            "without a word)", "ice.extent")
    for k, boom in enumerate(geo["booms"]):
        if max(p[0] for p in boom) > x_out:
            raise ScenarioError(
                f"geometry.booms[{k}] reaches x = {max(p[0] for p in boom)!r} m, downstream of "
                f"geometry.outflow_x = {x_out!r} m, where ice has already left; allowed: "
                "booms upstream of the outflow section", "geometry.booms")
    if ice["extent"][1] > x_out:
        raise ScenarioError(
            f"ice.extent = {ice['extent']!r} m reaches past geometry.outflow_x = {x_out!r} m; "
            "allowed: the initial cover upstream of the outflow section", "ice.extent")


def validate(
    raw: dict[str, Any],
    base_dir: Path | None = None,
    registries: dict[str, Any] | None = None,
    warn_unused: bool = True,
) -> dict[str, Any]:
    """Check a scenario dictionary and return it resolved, with every default filled in.

    Parameters
    ----------
    raw : dict
        The scenario as read from TOML (sections of keys), after ``--set`` overrides.
    base_dir : Path, optional
        Folder relative file names (``hydraulics.bathymetry``) are resolved against.
    registries : dict, optional
        Registry per method family (default: :func:`default_registries`); ``None``
        for a family means its names are not checked.
    warn_unused : bool
        Warn about [hydraulics] keys the scenario's hydrodynamics does not read.

    Returns
    -------
    dict
        A new dictionary; the input is not modified.

    Raises
    ------
    ScenarioError
        For the first problem found, naming the key, the value and what is allowed
        (a :class:`ScenarioFileNotFoundError` for a missing file).
    """
    if registries is None:
        registries = default_registries()
    if not isinstance(raw, dict):
        raise ScenarioError(f"a scenario must be a table of sections, got {type(raw).__name__}")
    known_sections = [*SCHEMA, *OPEN_SECTIONS]
    for section, body in raw.items():
        if section not in known_sections:
            hint = _suggest(section, known_sections)
            if not hint and section in _all_keys():
                hint = f" Did you mean '{_all_keys()[section]}.{section}'?"
            raise ScenarioError(
                f"unknown section [{section}].{hint} Known sections: {', '.join(known_sections)}",
                section,
            )
        if section in SCHEMA and not isinstance(body, dict):
            raise ScenarioError(
                f"'{section}' must be a table ([{section}]) of keys, got {body!r}", section
            )
    resolved = defaults()
    plugins = raw.get("scenario", {}).get("plugins")
    if plugins is not None:  # first: they register the methods that [methods] may name
        resolved["scenario"]["plugins"] = _convert(
            "scenario.plugins", plugins, SCHEMA["scenario"]["plugins"], base_dir, None)
    for section, keys in SCHEMA.items():
        body = raw.get(section, {})
        for key, value in body.items():
            if key not in keys:
                raise _unknown_key(section, key)
            name = f"{section}.{key}"
            if name == "scenario.plugins":
                continue
            resolved[section][key] = _convert(name, value, keys[key], base_dir, registries.get(key))
    resolved["options"] = _check_options(raw.get("options", {}), resolved["methods"], registries)
    method = resolved["methods"]["hydrodynamics"]
    given = {k for k, v in raw.get("hydraulics", {}).items()  # a resolved file has them all
             if resolved["hydraulics"][k] != SCHEMA["hydraulics"][k].default}
    for key, reader in (unused_hydraulics_keys(method, given) if warn_unused else {}).items():
        warnings.warn(f"hydraulics.{key} = {raw['hydraulics'][key]!r} has no effect with "
                      f"methods.hydrodynamics = {method!r} (only {reader!r} reads it: set "
                      f"methods.hydrodynamics = {reader!r} to use it)",
                      stacklevel=2)
    _check_geometry(resolved["geometry"], resolved["ice"])
    ice = resolved["ice"]
    geo = resolved["geometry"]
    for k, boom in enumerate(geo["booms"]):
        length = float(np.sum(np.hypot(*np.diff(np.asarray(boom, dtype=float), axis=0).T)))
        if length / geo["boom_bins"] < ice["parcel_size"]:
            warnings.warn(
                f"geometry.boom_bins = {geo['boom_bins']} cuts boom {k} ({length:.4g} m) into "
                f"bins of {length / geo['boom_bins']:.3g} m, narrower than ice.parcel_size = "
                f"{ice['parcel_size']!r} m: where a jam keeps its rows across the channel "
                "about a parcel size apart (as the default scenario's does), some bins "
                "catch no parcel and the largest bin reads up to twice the line load "
                f"(boom_bins = {max(1, int(length // ice['parcel_size']))} gives a parcel "
                "size a bin)",
                stacklevel=2)
    if ice["friction_angle"] < 5.0:
        warnings.warn(
            f"ice.friction_angle = {ice['friction_angle']!r} degrees is far below ice "
            "rubble's 30-55 (Table I: 46); the key is in degrees, not radians "
            f"({ice['friction_angle']!r} rad = {math.degrees(ice['friction_angle']):.3g} "
            "degrees)", stacklevel=2)
    for key in ("concentration", "inflow_concentration"):
        used = ice["initial_cover"] if key == "concentration" else ice["inflow_discharge"] > 0
        if used and ice[key] > ice["max_concentration"] * (1 + 1e-9):
            raise ScenarioError(
                f"ice.{key} = {ice[key]!r} is above ice.max_concentration = "
                f"{ice['max_concentration']!r}; allowed: (0, N_max]", f"ice.{key}")
    t = resolved["time"]
    if t["output_interval"] > t["end"]:
        t["output_interval"] = t["end"]
    return resolved
