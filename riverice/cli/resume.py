"""``riverice resume DIR``: continue a run from its newest checkpoint."""

from __future__ import annotations

import argparse

HELP = "Continue a run from the newest checkpoint in its output folder."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """DIR, --end, --no-progress, --no-figures."""
    parser.add_argument("folder", metavar="DIR", help="output folder of an earlier `riverice run`")
    parser.add_argument(
        "--end",
        type=float,
        default=None,
        metavar="SECONDS",
        help="new end time in s (default: the scenario's time.end)",
    )
    parser.add_argument(
        "--max-steps",
        type=int,
        default=None,
        metavar="N",
        help="new limit on the total number of steps (default: the scenario's time.max_steps)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def run(args: argparse.Namespace) -> int:
    """Resume and print the summary."""
    from pathlib import Path

    from riverice.cli.run import report_outcome
    from riverice.scenario.runner import RunAlreadyFinished, resume_run

    if Path(args.folder).is_dir():
        print(f"riverice: resuming the run in {args.folder}")

    def action():
        result = resume_run(
            args.folder,
            end=args.end,
            max_steps=args.max_steps,
            progress=not args.no_progress,
            figures=not args.no_figures,
        )
        from riverice.io.checkpoint import latest_checkpoint, load_checkpoint

        data = load_checkpoint(latest_checkpoint(result.folder / "checkpoints"))["scenario"]
        return result, data

    try:
        return report_outcome(action, args.folder)
    except RunAlreadyFinished as exc:  # not a failure: nothing was asked that is not done
        print(f"riverice resume: {exc}")
        return 0
