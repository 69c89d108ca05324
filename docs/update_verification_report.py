"""Refresh the verification report included in the docs (``docs/verification_report/``).

Runs ``riverice verify --quick [CASE ...]`` into that folder (all cases by default).
With case names and an existing report, only those cases are rerun: their entries and
folders replace the old ones, and the other cases' results are kept as they were
(``report.json`` is the record; ``report.md`` is rebuilt from it). Commit the result:
the docs build includes it (``RIVERICE_DOCS_VERIFY=committed``, the default). A failing
case is kept in the report as it is, never removed.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
TARGET = DOCS / "verification_report"


def main(cases: list[str]) -> int:
    """Run the quick verification (all cases, or those named) into ``docs/verification_report``."""
    if cases and (TARGET / "report.json").exists():
        return _rerun_some(cases)
    if TARGET.exists():
        shutil.rmtree(TARGET)
    status = _verify(TARGET, cases)
    if status is None:
        return 1
    _relative_paths(TARGET)
    print(f"report written to {TARGET} (riverice verify exit status {status})")
    return 0


def _verify(out: Path, cases: list[str]) -> int | None:
    """``riverice verify --quick --out OUT CASES``; its exit status, None if it wrote no report."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "riverice.cli", "verify", "--quick", "--out", str(out), *cases]
    status = subprocess.call(cmd, cwd=ROOT, env=env)
    if not (out / "report.json").exists():
        print(f"riverice verify wrote no report (exit status {status})")
        return None
    return status


def _relative_paths(folder: Path) -> None:
    """Strip this machine's checkout path from the report (paths relative to the repository)."""
    report_json = folder / "report.json"
    report = json.loads(report_json.read_text(encoding="utf-8").replace(f"{ROOT}/", ""))
    report["cases_dir"] = "verification"
    report_json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    report_md = folder / "report.md"
    if report_md.exists():
        report_md.write_text(report_md.read_text(encoding="utf-8").replace(f"{ROOT}/", ""))


def _rerun_some(cases: list[str]) -> int:
    """Rerun the named cases into a scratch folder and merge them into the committed report."""
    sys.path.insert(0, str(ROOT))  # this checkout's package, as the subprocess's PYTHONPATH
    from riverice.verify import discover_cases, find_cases_dir
    from riverice.verify.case import CaseResult
    from riverice.verify.report import write_report

    old = json.loads((TARGET / "report.json").read_text(encoding="utf-8"))
    with tempfile.TemporaryDirectory() as scratch:
        fresh_dir = Path(scratch) / "report"
        status = _verify(fresh_dir, cases)
        if status is None:
            return 1  # nothing replaced: the committed report stays as it was
        fresh = json.loads((fresh_dir / "report.json").read_text(encoding="utf-8"))
        rerun = {c["name"] for c in fresh["cases"]}
        for name in rerun:
            if (TARGET / name).exists():
                shutil.rmtree(TARGET / name)
            if (fresh_dir / name).exists():
                shutil.copytree(fresh_dir / name, TARGET / name)
        merged = {c["name"]: c for c in old["cases"] if c["name"] not in rerun}
        merged.update({c["name"]: c for c in fresh["cases"]})
        results = [CaseResult.from_dict(merged[k], base=TARGET) for k in sorted(merged)]
    descriptions = {c.name: c.description for c in discover_cases(find_cases_dir(None))}
    write_report(results, TARGET, quick=True, cases_dir=ROOT / "verification",
                 descriptions=descriptions)
    _relative_paths(TARGET)
    print(f"rerun {', '.join(sorted(rerun))}; kept {len(merged) - len(rerun)} other case(s); "
          f"report written to {TARGET} (riverice verify exit status {status})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
