"""``riverice plot DIR``: draw the standard figures from an output folder."""

from __future__ import annotations

import argparse

HELP = ("Draw the standard figures (thickness, concentration, velocity, profile, boom load, "
        "ice volume).")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """DIR and --dpi."""
    parser.add_argument("folder", metavar="DIR", help="output folder of a run")
    parser.add_argument("--dpi", type=int, default=110, help="resolution (default: %(default)s)")


def run(args: argparse.Namespace) -> int:
    """Write the figures into DIR/figures and list them."""
    from riverice.plotting import standard_figures

    for path in standard_figures(args.folder, dpi=args.dpi):
        print(path)
    return 0
