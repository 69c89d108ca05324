"""Neighbour searches: time against N and agreement of the pair sets (issue 2, part 6).

Times every registered search (brute force up to 3e3 parcels, the paper's
single sorted list up to 3e5) on a jittered lattice (spacing 1 m, jitter
±0.25 m, radius 2 m) for N = 1e3 .. 3e5 (1e6 with ``--full``), checks that
all return the identical pair set (exact comparison of the sorted pairs),
prints the table and plots time against N on log-log axes to a PNG.

Run: ``PYTHONPATH=. python verification/compare_neighbour_searches.py [--full |
--quick] [--max-n N] [--out DIR]`` or ``riverice compare-searches``. Writes
``neighbour_search_times.png``, ``.json`` and ``summary.md`` into DIR (default
``out/compare_searches``; ``--output`` is an alias, as the docs gallery calls
it). Exit status 1 if any pair set differs.

As a ``riverice verify`` case (``neighbour_searches``) it holds the number of
(method, N) results whose pair set differs from the first method's to zero:
the methods apply the same pair test to the same floating-point numbers, so
anything but exact agreement is a bug. The timings are reported, not judged
(performance targets live in ``benchmarks/bench_neighbours.py``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from riverice.cli import compare_searches


def main(argv: list[str] | None = None) -> int:
    """Parse the options and run the comparison."""
    parser = argparse.ArgumentParser(description=compare_searches.HELP)
    compare_searches.add_arguments(parser)
    return compare_searches.run(parser.parse_args(argv))


def _case_body(out_dir: Path, quick: bool):
    from riverice.neighbours.comparison import (
        DEFAULT_SIZES,
        QUICK_SIZES,
        format_markdown,
        plot_times,
        run_comparison,
    )
    from riverice.verify import CaseResult, Metric

    sizes = QUICK_SIZES if quick else DEFAULT_SIZES
    results = run_comparison(sizes, repeats=1 if quick else 3)
    differing = sum(len(r.disagreeing) for r in results)
    compared = sum(len(r.times) - 1 for r in results)
    png = plot_times(results, Path(out_dir) / "neighbour_search_times.png")
    return CaseResult(
        metrics=[
            Metric(
                name="pair sets differing from the first method's",
                value=differing,
                tolerance=0,
                reason="every method applies the same pair test to the same shifted "
                "float64 positions, so the sets must be identical",
                unit="1",
            )
        ],
        figures=[png],
        notes=[
            f"{compared} (method, N) pair sets compared exactly for N = {list(sizes)}; "
            "jittered lattice, spacing 1 m, jitter ±0.25 m, radius 2 m, circle.",
            format_markdown(results),
        ],
        data={
            "seconds": {str(r.n): r.times for r in results},
            "pairs": {str(r.n): r.pairs for r in results},
        },
    )


def make_case():
    """The ``neighbour_searches`` verification case (exact agreement of every method)."""
    from riverice.verify import Case

    return Case(
        name="neighbour_searches",
        description="Every neighbour search returns the identical pair set as brute force "
        "(and as each other) on jittered lattices of 1e3 .. 3e5 parcels; times plotted.",
        function=_case_body,
    )


if __name__ == "__main__":
    sys.exit(main())
