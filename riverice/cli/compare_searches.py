"""``riverice compare-searches``: time every neighbour search and check they agree."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

HELP = (
    "Time every neighbour search for N = 1e3 .. 3e5 (1e6 with --full), check the pair sets agree."
)


def _count(text: str) -> int:
    """A whole number >= 1 written as ``300000`` or ``3e5`` (argparse type)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value >= 1 and value.is_integer()):
        raise argparse.ArgumentTypeError(f"{text!r}; allowed: a whole number >= 1, e.g. 3e5")
    return int(value)


def _repeats(text: str) -> int:
    """A number of repeats, a whole number >= 1 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}; allowed: a whole number >= 1, e.g. 3")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--full, --quick, --max-n, --repeats, --out (alias --output)."""
    parser.add_argument("--full", action="store_true", help="also time N = 1e6 (slower)")
    parser.add_argument(
        "--quick", action="store_true",
        help="N = 1e3 .. 3e4 only, a few seconds (--max-n still sets the largest N)"
    )
    parser.add_argument(
        "--max-n", type=_count, default=None,
        help="largest N to time, e.g. 3e5 (default: 3e5, 1e6 with --full)"
    )
    parser.add_argument("--repeats", type=_repeats, default=3,
                        help="repeats per timing, a whole number >= 1 (best taken; default 3)")
    parser.add_argument(
        "--out",
        "--output",
        dest="out",
        type=Path,
        default=Path("out") / "compare_searches",
        help="folder for the PNG plot and the JSON table (default: out/compare_searches)",
    )


def run(args: argparse.Namespace) -> int:
    """Run the comparison; 1 if any method's pair set differs, else 0."""
    from riverice.io.atomic import ensure_writable_dir
    from riverice.neighbours.comparison import (
        DEFAULT_SIZES,
        FULL_SIZES,
        QUICK_SIZES,
        format_markdown,
        format_table,
        plot_times,
        run_comparison,
    )

    if args.full and args.quick:
        raise ValueError("--full and --quick exclude each other; choose one")
    sizes = FULL_SIZES if args.full else QUICK_SIZES if args.quick else DEFAULT_SIZES
    if args.max_n is not None:
        sizes = tuple(n for n in FULL_SIZES if n <= args.max_n) or (int(args.max_n),)
    repeats = args.repeats
    out = ensure_writable_dir(Path(args.out))  # before the timing, not after it
    print("Neighbour searches, jittered lattice (spacing 1 m, jitter ±0.25 m), radius 2 m")
    print(f"N = {', '.join(map(str, sizes))}; time = best of {repeats}\n")
    results = run_comparison(sizes, repeats, progress=lambda r: print(f"  N = {r.n} done"))
    print()
    print(format_table(results))
    png = plot_times(results, out / "neighbour_search_times.png")
    table = [{"n": r.n, "pairs": r.pairs, "seconds": r.times, "agree": r.agree} for r in results]
    (out / "neighbour_search_times.json").write_text(json.dumps(table, indent=2) + "\n")
    (out / "summary.md").write_text(format_markdown(results) + "\n")
    print(f"\nplot: {png}\ntable: {out / 'neighbour_search_times.json'}")
    bad = [r.n for r in results if not r.agree]
    if bad:
        print(f"pair sets DIFFER at N = {bad}")
        return 1
    print("every method returned the identical pair set at every N")
    return 0
