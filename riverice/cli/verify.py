"""``riverice verify``: run the verification cases and write the report."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "Run the verification cases (verification/*.py) and write a Markdown + JSON report."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Case names, --out, --quick, --refine, --list, --cases-dir."""
    parser.add_argument(
        "cases", nargs="*", metavar="CASE", help="cases to run (default: all); see --list"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("verification") / "report",
        help="report folder (default: verification/report)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="cheaper runs (coarser, shorter) with their own stated tolerances",
    )
    parser.add_argument(
        "--refine",
        action="store_true",
        help="also the refinement runs of the cases that offer one (marked in --list; "
        "fig3_static_jam: the paper's set-up at 4x the parcels, about 2 h of CPU, "
        "checkpointed in the case's output folder and resumed if run again)",
    )
    parser.add_argument("--list", action="store_true", help="list the cases and exit")
    parser.add_argument(
        "--cases-dir",
        type=Path,
        default=None,
        help="folder of case scripts (default: the repository's verification/)",
    )


def run(args: argparse.Namespace) -> int:
    """Discover, select and run the cases; 1 if any case failed or crashed, else 0."""
    import sys

    from riverice.verify import discover_cases, exit_status, find_cases_dir, run_cases
    from riverice.verify.discovery import select_cases

    folder = find_cases_dir(args.cases_dir)
    names = list(dict.fromkeys(args.cases))  # a case named twice runs once
    cases = select_cases(discover_cases(folder), names)
    if args.list:
        for c in cases:
            mark = "  [expected failure]" if c.expected_failure else ""
            mark += "  [--refine]" if c.offers_refinement else ""
            print(f"{c.name}{mark}: {c.description}")
        if not cases:
            print(f"(no cases in {folder})")
        return 0
    if not cases:
        print(f"riverice verify: no cases found in {folder}", file=sys.stderr)
        return 1
    if args.refine and not any(c.offers_refinement for c in cases):
        print("riverice verify: --refine given, but none of the selected cases offers a "
              "refinement run (see --list); running them without", file=sys.stderr)
    results, md, js = run_cases(cases, args.out, quick=args.quick, refine=args.refine,
                                cases_dir=folder, progress=print)
    bad = [r.name for r in results if r.is_failure]
    print(f"report: {md} and {js}")
    if bad:
        print(f"failed: {', '.join(bad)}")
    return exit_status(results)
