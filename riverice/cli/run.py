"""``riverice run [SCENARIO] [--set KEY=VALUE ...] [--plugin FILE] [--out DIR]``: run a scenario."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

HELP = "Run a scenario (a built-in name or a TOML file; default: the built-in 'default')."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """SCENARIO, --set, --plugin, --out, --overwrite, --no-progress, --no-figures."""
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
        "--plugin",
        dest="plugins",
        action="append",
        default=[],
        metavar="FILE_OR_MODULE",
        help="import a plug-in (a .py file relative to here, or a module name) that "
        "registers methods the scenario names; added to scenario.plugins (repeatable)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="output folder (default: output.directory, else ./riverice-output/<name>)",
    )
    parser.add_argument(
        "--overwrite",
        action="store_true",
        help="if the output folder already holds a run, replace it (only its own files are "
        "removed); without it such a folder is refused",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def report_outcome(action: Callable[[], tuple[Any, Any]], folder: Any) -> int:
    """Run ``action()`` (returning a RunResult), print its summary; map failures to exit codes.

    ``folder`` is the run's output folder, named in the messages after an interruption.
    """
    from riverice.scenario.runner import RunInterrupted, SimulationFailure, summary_text

    try:
        result, data = action()
    except SimulationFailure as exc:
        print(f"riverice: {exc}", file=sys.stderr)
        return 3
    except RunInterrupted as exc:
        saved = (f"a checkpoint of that step is {exc.checkpoint}" if exc.checkpoint
                 else "no checkpoint could be written")
        print(f"riverice: interrupted after step {exc.step} (t = {exc.time:.6g} s); {saved}. "
              f"Continue with: riverice resume {_quoted(folder)}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print(f"riverice: interrupted. {_how_to_continue(folder)}", file=sys.stderr)
        return 130
    print(summary_text(result, data), end="")
    return 0


def _quoted(folder: Any) -> str:
    import shlex

    return shlex.quote(str(folder))


def _how_to_continue(folder: Any) -> str:
    """Where a run interrupted at once can be continued from, if anywhere."""
    from pathlib import Path

    found = sorted((Path(folder) / "checkpoints").glob("checkpoint_*.pkl"))
    if not found:
        return "No checkpoint had been written yet; start the run again."
    return (f"Continue from the newest checkpoint ({found[-1].name}) with: "
            f"riverice resume {_quoted(folder)}")


def run(args: argparse.Namespace) -> int:
    """Load, validate and run the scenario; print where the files are."""
    from riverice.scenario import load_scenario
    from riverice.scenario.runner import default_output_folder, run_scenario

    if args.out is not None and not str(args.out).strip():
        raise ValueError("--out is empty; give an output folder (e.g. --out results/run1)")
    scenario = load_scenario(args.scenario, args.overrides, plugins=args.plugins)
    folder = args.out if args.out is not None else default_output_folder(scenario)
    print(f"riverice: running scenario {scenario.name!r} ({scenario.source}) into {folder}")

    def action():
        result = run_scenario(
            scenario,
            folder,
            progress=not args.no_progress,
            figures=not args.no_figures,
            overwrite=args.overwrite,
        )
        return result, scenario.data

    return report_outcome(action, folder)
