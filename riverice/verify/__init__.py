"""Verification runner: cases in the repository's ``verification/`` folder, one report.

A case script defines ``CASE = Case(...)`` (or ``make_case()``) whose function
``(out_dir, quick) -> CaseResult`` measures :class:`Metric` values against
stated tolerances. ``riverice verify`` discovers, runs and reports them
(Markdown + JSON + figures).
"""

from riverice.verify.case import COMPARISONS, STATUSES, Case, CaseFunction, CaseResult, Metric
from riverice.verify.discovery import (
    default_cases_dir,
    discover_cases,
    find_cases_dir,
    load_cases_from_file,
    select_cases,
)
from riverice.verify.metrics import observed_order, relative_l2_error, relative_linf_error
from riverice.verify.report import markdown_report, report_dict, summarize, write_report
from riverice.verify.runner import exit_status, run_cases

__all__ = [
    "COMPARISONS",
    "STATUSES",
    "Case",
    "CaseFunction",
    "CaseResult",
    "Metric",
    "default_cases_dir",
    "discover_cases",
    "exit_status",
    "find_cases_dir",
    "load_cases_from_file",
    "markdown_report",
    "observed_order",
    "relative_l2_error",
    "relative_linf_error",
    "report_dict",
    "run_cases",
    "select_cases",
    "summarize",
    "write_report",
]
