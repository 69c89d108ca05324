"""Refresh the verification report included in the docs (``docs/verification_report/``).

Runs ``riverice verify --quick`` into that folder. Commit the result: the docs build
includes it (``RIVERICE_DOCS_VERIFY=committed``, the default). A failing case is kept in
the report as it is, never removed.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
TARGET = DOCS / "verification_report"


def main() -> int:
    """Run the quick verification into ``docs/verification_report``; return its exit status."""
    if TARGET.exists():
        shutil.rmtree(TARGET)
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "riverice.cli", "verify", "--quick", "--out", str(TARGET)]
    status = subprocess.call(cmd, cwd=ROOT, env=env)
    print(f"report written to {TARGET} (riverice verify exit status {status})")
    return 0 if (TARGET / "report.md").exists() else 1


if __name__ == "__main__":
    raise SystemExit(main())
