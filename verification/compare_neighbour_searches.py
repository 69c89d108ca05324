"""Neighbour searches: time against N and agreement of the pair sets (issue 2, part 6).

Times every registered search (brute force up to 3e3 parcels, the paper's
single sorted list up to 3e5) on a jittered lattice (spacing 1 m, jitter
±0.25 m, radius 2 m) for N = 1e3 .. 3e5 (1e6 with ``--full``), checks that
all return the identical pair set (exact comparison of the sorted pairs),
prints the table and plots time against N on log-log axes to a PNG.

Run: ``PYTHONPATH=. python verification/compare_neighbour_searches.py [--full]
[--max-n N] [--out DIR]`` or ``riverice compare-searches``. Exit status 1 if
any pair set differs.
"""

from __future__ import annotations

import argparse
import sys

from riverice.cli import compare_searches


def main(argv: list[str] | None = None) -> int:
    """Parse the options and run the comparison."""
    parser = argparse.ArgumentParser(description=compare_searches.HELP)
    compare_searches.add_arguments(parser)
    return compare_searches.run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
