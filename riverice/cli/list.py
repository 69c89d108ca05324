"""``riverice list``: the built-in scenarios and the registered methods of every family.

The families are those a scenario's ``[methods]`` table chooses from
(:data:`riverice.scenario.schema.METHOD_FAMILIES`: kernel, neighbour search,
constitutive law, boundary treatment, hydrodynamics, integrator). A registered
method that a scenario file cannot select is listed with a note saying so
(:data:`NOT_IN_SCENARIOS`), e.g. ``function (Python API only)``.
"""

from __future__ import annotations

import argparse

HELP = "List the built-in scenarios and the registered methods of every family."

#: How ``riverice list`` names each family, by its ``[methods]`` key.
FAMILY_LABELS: dict[str, str] = {
    "kernel": "kernels",
    "neighbour_search": "neighbour searches",
    "law": "constitutive laws",
    "boundary": "boundary treatments",
    "hydrodynamics": "hydrodynamics",
    "integrator": "integrators",
}

#: Registered methods that a scenario file cannot select, as ([methods] key, name) -> note.
#: The ``function`` current takes a Python callable, so
#: :func:`riverice.scenario.build.build_hydrodynamics` refuses it.
NOT_IN_SCENARIOS: dict[tuple[str, str], str] = {
    ("hydrodynamics", "function"): "Python API only",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--plugin."""
    parser.add_argument(
        "--plugin", dest="plugins", action="append", default=[], metavar="FILE_OR_MODULE",
        help="import a plug-in (a .py file relative to here, or a module name) first, so "
        "that its methods are listed too (repeatable)",
    )


def families(notes: bool = False) -> dict[str, list[str]]:
    """Registered names per family, importing the implementations first.

    Parameters
    ----------
    notes : bool
        Append the note of a method a scenario file cannot select
        (:data:`NOT_IN_SCENARIOS`), e.g. ``"function (Python API only)"``.

    Returns
    -------
    dict
        Family label (:data:`FAMILY_LABELS`) -> sorted method names, for every family
        of :data:`riverice.scenario.schema.METHOD_FAMILIES`, in that order (an empty list
        for a family whose package is not installed).
    """
    from riverice.scenario.schema import METHOD_FAMILIES
    from riverice.scenario.validate import default_registries

    registries = default_registries()
    out: dict[str, list[str]] = {}
    for key in METHOD_FAMILIES:
        registry = registries.get(key)
        names = registry.available() if registry is not None else []
        if notes:
            names = [
                f"{n} ({NOT_IN_SCENARIOS[key, n]})" if (key, n) in NOT_IN_SCENARIOS else n
                for n in names
            ]
        out[FAMILY_LABELS.get(key, key.replace("_", " "))] = names
    return out


def scenarios() -> dict[str, str]:
    """Built-in scenario names with their one-line descriptions."""
    import tomllib

    from riverice.scenario import builtin_names, builtin_text

    out = {}
    for name in builtin_names():
        meta = tomllib.loads(builtin_text(name)).get("scenario", {})
        out[name] = str(meta.get("description", "")).strip().splitlines()[0:1]
        out[name] = out[name][0] if out[name] else ""
    return out


def run(args: argparse.Namespace) -> int:
    """Print the built-in scenarios, then each family and its methods (plug-ins imported)."""
    from pathlib import Path

    from riverice.scenario.plugins import import_plugins

    import_plugins(getattr(args, "plugins", []), Path.cwd(), name="--plugin")
    print("built-in scenarios (riverice run NAME):")
    for name, description in scenarios().items():
        print(f"  {name:<16} {description}")
    print("methods (chosen in a scenario's [methods] table):")
    for family, names in families(notes=True).items():
        print(f"{family}: {', '.join(names) if names else '(none yet)'}")
    return 0
