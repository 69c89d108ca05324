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


def run(args: argparse.Namespace) -> int:
    """Print each family and its methods."""
    for family, names in families().items():
        print(f"{family}: {', '.join(names) if names else '(none yet)'}")
    return 0
