"""The summary of a sweep: one CSV row and one plotted bar per member, failures included."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from riverice.io.atomic import atomic_write, atomic_write_text
from riverice.sweep.engine import STANDARD_METRICS, MemberResult
from riverice.sweep.plan import format_value


def summary_rows(results: Sequence[MemberResult]) -> tuple[list[str], list[dict[str, Any]]]:
    """Header and rows of the summary table.

    Columns: ``member, status``, each varied key, the standard metrics
    (:data:`~riverice.sweep.engine.STANDARD_METRICS`, blank if a member did not
    report one), any further metric a member reported, ``wall_time_s`` and
    ``error`` (the failure message, blank for members that succeeded).
    """
    keys: list[str] = []
    extra: list[str] = []
    standard = [name for name, _ in STANDARD_METRICS]
    for r in results:
        for k, _ in r.member.parameters:
            if k not in keys:
                keys.append(k)
        for k in r.metrics:
            if k not in standard and k not in extra:
                extra.append(k)
    header = ["member", "status", *keys, *standard, *extra, "wall_time_s", "error"]
    rows = []
    for r in results:
        row: dict[str, Any] = {"member": r.member.name, "status": r.status}
        params = r.member.as_dict()
        for k in keys:
            row[k] = format_value(params[k]) if k in params else ""
        for k in (*standard, *extra):
            row[k] = r.metrics.get(k, "")
        row["wall_time_s"] = "" if not math.isfinite(r.wall_time) else f"{r.wall_time:.3f}"
        row["error"] = r.error
        rows.append(row)
    return header, rows


def write_summary(results: Sequence[MemberResult], folder: str | Path) -> tuple[Path, Path]:
    """Write ``summary.csv`` and ``summary.png`` into ``folder`` (atomically); return both paths."""
    folder = Path(folder)
    header, rows = summary_rows(results)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=header, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    csv_path = atomic_write_text(folder / "summary.csv", buf.getvalue())
    png_path = folder / "summary.png"
    atomic_write(png_path, lambda p: _plot(results, p))
    return csv_path, png_path


def _number(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def _plot(results: Sequence[MemberResult], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    names = [r.member.name for r in results]
    panels = [
        ("max_boom_load", "max boom load (kN/m)", 1e-3),
        ("max_thickness", "max thickness (m)", 1.0),
        ("stage_rise", "upstream stage rise (m)", 1.0),
    ]
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(6.0, 0.8 * len(names) + 2), 8),
                             sharex=True, squeeze=False)
    x = range(len(results))
    for ax, (key, label, scale) in zip(axes[:, 0], panels, strict=True):
        for i, r in zip(x, results, strict=True):
            if r.status == "failed":
                ax.bar(i, 0.0)
                ax.annotate("failed", (i, 0.0), ha="center", va="bottom", color="red",
                            fontsize=8, rotation=90)
                continue
            value = _number(r.metrics.get(key)) * scale
            retained = r.metrics.get("retained")
            colour = {True: "tab:blue", False: "tab:orange"}.get(retained, "tab:gray")
            ax.bar(i, 0.0 if math.isnan(value) else value, color=colour)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].set_title("Sweep summary (blue: ice retained, orange: not retained, "
                         "grey: unknown)", fontsize=9)
    axes[-1, 0].set_xticks(list(x))
    axes[-1, 0].set_xticklabels(names, rotation=45, ha="right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)
