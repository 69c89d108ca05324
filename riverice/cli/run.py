"""``riverice run [SCENARIO] [--set KEY=VALUE ...] [--out DIR]``: run a scenario."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

HELP = "Run a scenario (a built-in name or a TOML file; default: the built-in 'default')."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """SCENARIO, --set, --out, --no-progress, --no-figures."""
    parser.add_argument(
        "scenario",
        nargs="?",
        default="default",
        help="built-in scenario name (see `riverice list`) or path to a TOML file "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set ice.thickness=0.3 (repeatable)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="output folder (default: output.directory, else ./riverice-output/<name>)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def report_outcome(action: Callable[[], tuple[Any, Any]]) -> int:
    """Run ``action()`` (returning a RunResult), print its summary; map failures to exit codes."""
    from riverice.scenario.runner import SimulationFailure, summary_text

    try:
        result, data = action()
    except SimulationFailure as exc:
        print(f"riverice: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print(
            "riverice: interrupted. Continue from the last checkpoint with: riverice resume DIR",
            file=sys.stderr,
        )
        return 130
    print(summary_text(result, data), end="")
    return 0


def run(args: argparse.Namespace) -> int:
    """Load, validate and run the scenario; print where the files are."""
    from riverice.scenario import load_scenario
    from riverice.scenario.runner import default_output_folder, run_scenario

    scenario = load_scenario(args.scenario, args.overrides)
    folder = args.out if args.out is not None else default_output_folder(scenario)
    print(f"riverice: running scenario {scenario.name!r} ({scenario.source}) into {folder}")

    def action():
        result = run_scenario(
            scenario, folder, progress=not args.no_progress, figures=not args.no_figures
        )
        return result, scenario.data

    return report_outcome(action)
