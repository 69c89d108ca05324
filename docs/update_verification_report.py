"""Refresh the verification report included in the docs (``docs/verification_report/``).

Runs ``riverice verify --quick [CASE ...]`` into that folder (all cases by default).
Commit the result: the docs build includes it (``RIVERICE_DOCS_VERIFY=committed``, the
default). A failing case is kept in the report as it is, never removed.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
TARGET = DOCS / "verification_report"


def main(cases: list[str]) -> int:
    """Run the quick verification (all cases, or those named) into ``docs/verification_report``."""
    if TARGET.exists():
        shutil.rmtree(TARGET)
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "riverice.cli", "verify", "--quick", "--out", str(TARGET), *cases]
    status = subprocess.call(cmd, cwd=ROOT, env=env)
    report_json = TARGET / "report.json"
    if not report_json.exists():
        print(f"riverice verify wrote no report (exit status {status})")
        return 1
    report = json.loads(report_json.read_text(encoding="utf-8").replace(f"{ROOT}/", ""))
    report["cases_dir"] = "verification"  # paths relative to the repository, not this machine
    report_json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    report_md = TARGET / "report.md"
    if report_md.exists():
        report_md.write_text(report_md.read_text(encoding="utf-8").replace(f"{ROOT}/", ""))
    print(f"report written to {TARGET} (riverice verify exit status {status})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
