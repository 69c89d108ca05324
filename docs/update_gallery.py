"""Refresh the committed outputs of the slow method-comparison scripts.

The gallery entries of ``docs/conf.py`` given as ``{"script": ..., "args": [...]}`` are
too slow to run during a documentation build. This script runs each of them into
``docs/gallery_results/<name>/`` (PNG figures, tables) and stamps the run; commit the
result. Run: ``python docs/update_gallery.py [name ...]``.
"""

from __future__ import annotations

import datetime as dt
import os
import runpy
import shutil
import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
TARGET = DOCS / "gallery_results"


def main(argv: list[str]) -> int:
    """Run the committed-mode gallery scripts (all, or those named); return the exit status."""
    conf = runpy.run_path(str(DOCS / "conf.py"))
    entries = [e for e in conf["riverice_gallery"] if isinstance(e, dict)]
    if argv:
        entries = [e for e in entries if Path(e["script"]).stem in argv]
    status = 0
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    for entry in entries:
        stem = Path(entry["script"]).stem
        out = TARGET / stem
        if out.exists():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        args = [a.format(out=out) for a in entry.get("args", ["--quick", "--output", "{out}"])]
        start = dt.datetime.now(dt.UTC)
        proc = subprocess.run(
            [sys.executable, str(ROOT / "verification" / entry["script"]), *args],
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
        )
        (out / "stdout.txt").write_text(proc.stdout.replace(f"{ROOT}/", ""), encoding="utf-8")
        for table in out.glob("*.md"):
            table.write_text(table.read_text(encoding="utf-8").replace(f"{ROOT}/", ""))
        for bulky in list(out.glob("*.json")) + list(out.glob("*.csv")):
            bulky.unlink()  # the Markdown table and the figures are what the page shows
        (out / "RUN.txt").write_text(
            f"run {start:%Y-%m-%d %H:%M} UTC, riverice {conf['release']}, exit status "
            f"{proc.returncode}\n",
            encoding="utf-8",
        )
        print(f"{stem}: exit status {proc.returncode}, outputs in {out}")
        status = status or proc.returncode
    return status


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
