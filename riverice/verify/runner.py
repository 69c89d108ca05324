"""Running a set of cases and turning the outcome into an exit status."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from riverice.verify.case import Case, CaseResult
from riverice.verify.report import write_report


def run_cases(
    cases: list[Case],
    out_dir: Path | str,
    *,
    quick: bool = False,
    refine: bool = False,
    cases_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[list[CaseResult], Path, Path]:
    """Run each case into ``out_dir/<case name>/`` and write the report.

    Parameters
    ----------
    cases : list of Case
        The cases, run in order.
    out_dir : path
        Report folder (created).
    quick : bool
        Ask each case for its cheaper run.
    refine : bool
        Also run the refinement of the cases that offer one
        (:attr:`Case.offers_refinement`; long).
    cases_dir : path, optional
        Recorded in the JSON report.
    progress : callable, optional
        Called with one line of text before and after each case.

    Returns
    -------
    (results, markdown_path, json_path)
    """
    out = Path(out_dir)
    results: list[CaseResult] = []
    for case in cases:
        if progress:
            progress(f"running {case.name} ...")
        result = case.run(out / case.name, quick=quick, refine=refine)
        results.append(result)
        if progress:
            progress(f"{case.name}: {result.status.upper()} ({result.wall_time:.1f} s)")
    md, js = write_report(
        results,
        out,
        quick=quick,
        cases_dir=cases_dir,
        descriptions={c.name: c.description for c in cases},
    )
    return results, md, js


def exit_status(results: list[CaseResult]) -> int:
    """0 if no case failed or crashed (expected failures allowed), else 1."""
    return 1 if any(r.is_failure for r in results) else 0
