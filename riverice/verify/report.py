"""Writing the verification report: ``report.md`` and ``report.json`` in the output folder."""

from __future__ import annotations

import datetime as _dt
import json
import platform
from pathlib import Path
from typing import Any

from riverice.verify.case import CaseResult

_SYMBOL = {"pass": "PASS", "fail": "FAIL", "xfail": "XFAIL", "xpass": "XPASS", "error": "ERROR"}


def summarize(results: list[CaseResult]) -> dict[str, int]:
    """Number of cases per status (see :data:`riverice.verify.case.STATUSES`)."""
    counts = {s: 0 for s in _SYMBOL}
    for r in results:
        counts[r.status] += 1
    counts["total"] = len(results)
    return counts


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell (pipes escaped, no line breaks)."""
    return " ".join(str(text).split()).replace("|", "\\|")


def report_dict(
    results: list[CaseResult], out_dir: Path, *, quick: bool, cases_dir: Path | None
) -> dict[str, Any]:
    """The JSON report as a dict."""
    import riverice

    return {
        "riverice_version": getattr(riverice, "__version__", "unknown"),
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "quick": quick,
        "cases_dir": None if cases_dir is None else str(cases_dir),
        "units": "SI; each metric states its unit ('1' = dimensionless)",
        "summary": summarize(results),
        "cases": [r.to_dict(relative_to=out_dir) for r in results],
    }


def markdown_report(
    results: list[CaseResult],
    out_dir: Path,
    *,
    quick: bool,
    descriptions: dict[str, str] | None = None,
) -> str:
    """The Markdown report: a summary table, then each case's metrics, figures and notes."""
    descriptions = descriptions or {}
    counts = summarize(results)
    lines = ["# riverice verification report", ""]
    lines.append(
        f"{counts['total']} case(s): {counts['pass']} passed, {counts['fail']} failed, "
        f"{counts['xfail']} expected failure(s), {counts['xpass']} unexpectedly passed, "
        f"{counts['error']} error(s)." + (" Quick mode (coarser runs)." if quick else "")
    )
    lines += ["", "| case | status | metrics passed | wall time (s) |", "|---|---|---|---|"]
    for r in results:
        ok = sum(m.passed for m in r.metrics)
        lines.append(
            f"| {r.name} | {_SYMBOL[r.status]} | {ok}/{len(r.metrics)} | {r.wall_time:.2f} |"
        )
    for r in results:
        d = r.to_dict(relative_to=out_dir)
        lines += ["", f"## {r.name}: {_SYMBOL[r.status]}", ""]
        if descriptions.get(r.name):
            lines += [descriptions[r.name], ""]
        if r.expected_failure:
            lines += [f"**Expected failure:** {r.xfail_reason}", ""]
        if r.metrics:
            lines += [
                "| metric | value | tolerance | unit | result | reason for the tolerance |",
                "|---|---|---|---|---|---|",
            ]
            for m in r.metrics:
                lines.append(
                    f"| {_cell(m.name)} | {_fmt(m.value)} | {m.comparison} {_fmt(m.tolerance)} | "
                    f"{_cell(m.unit)} | {'pass' if m.passed else 'FAIL'} | {_cell(m.reason)} |"
                )
            lines.append("")
        for fig in d["figures"]:
            lines += [f"![{r.name}]({fig})", ""]
        for note in r.notes:
            lines += [f"- {note}"]
        if r.notes:
            lines.append("")
        if r.error:
            lines += ["```", r.error.rstrip(), "```", ""]
    return "\n".join(lines).rstrip() + "\n"


def write_report(
    results: list[CaseResult],
    out_dir: Path | str,
    *,
    quick: bool = False,
    cases_dir: Path | None = None,
    descriptions: dict[str, str] | None = None,
) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.json`` into ``out_dir``; return their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    md = out / "report.md"
    js = out / "report.json"
    md.write_text(
        markdown_report(results, out, quick=quick, descriptions=descriptions), encoding="utf-8"
    )
    js.write_text(
        json.dumps(
            report_dict(results, out, quick=quick, cases_dir=cases_dir),
            indent=2,
            default=str,
            allow_nan=False,
        )
        + "\n",
        encoding="utf-8",
    )
    return md, js
