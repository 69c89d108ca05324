"""``riverice list``: the registered methods of each family."""

from __future__ import annotations

import argparse

HELP = "List the registered methods of each family (and built-in scenarios)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """No options."""


def families() -> dict[str, list[str]]:
    """Registered names per family, importing the implementations first."""
    import riverice.methods  # noqa: F401  (registers every built-in method)
    from riverice.boundaries import BOUNDARIES
    from riverice.hydro import HYDRODYNAMICS
    from riverice.kernels import KERNELS
    from riverice.laws import LAWS
    from riverice.neighbours import NEIGHBOUR_SEARCHES

    return {
        "kernels": KERNELS.available(),
        "neighbour searches": NEIGHBOUR_SEARCHES.available(),
        "constitutive laws": LAWS.available(),
        "boundary treatments": BOUNDARIES.available(),
        "hydrodynamics": HYDRODYNAMICS.available(),
    }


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
    """Print the built-in scenarios, then each family and its methods."""
    print("built-in scenarios (riverice run NAME):")
    for name, description in scenarios().items():
        print(f"  {name:<16} {description}")
    for family, names in families().items():
        print(f"{family}: {', '.join(names) if names else '(none yet)'}")
    return 0
