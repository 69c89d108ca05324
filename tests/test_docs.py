"""The documentation builds without a single warning, and its worked example works.

The build runs ``sphinx-build -W`` into a temporary directory. Notebooks are rendered
without executing them here (``RIVERICE_DOCS_EXECUTE=off``) because
``tests/test_notebooks.py`` executes every one of them; the method-comparison gallery
runs its scripts in quick mode, as a full build does.
"""

from __future__ import annotations

import os
import re
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def test_docs_build_without_warnings(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    pytest.importorskip("myst_nb")
    env = dict(os.environ, RIVERICE_DOCS_EXECUTE="off", PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "--keep-going",
            "-q",
            "-b",
            "html",
            "-d",
            str(tmp_path / "doctrees"),
            str(DOCS),
            str(tmp_path / "html"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-5000:] + proc.stderr[-5000:]
    for page in ("index", "theory", "errata", "design", "property_tests", "api/kernels"):
        assert (tmp_path / "html" / f"{page}.html").exists(), page
    # nitpicky is off (docstrings may name objects outside the docs), so a broken
    # :func:/:class: link on our own pages would render as plain text without a warning:
    # check that every Python cross-reference there became a link
    broken = {
        page: unresolved_python_references((tmp_path / "html" / f"{page}.html").read_text())
        for page in OWN_PAGES
    }
    assert not any(broken.values()), {k: v for k, v in broken.items() if v}


OWN_PAGES = ("index", "getting_started", "tutorials", "theory", "errata", "design",
             "verification", "comparisons", "property_tests", "performance")


def unresolved_python_references(html: str) -> list[str]:
    """Targets of Python cross-references in ``html`` that are not inside a link."""
    missing = []
    for match in re.finditer(r'<code class="xref py[^"]*"[^>]*>(.*?)</code>', html):
        before = html[: match.start()]
        if before.rfind("<a ") <= before.rfind("</a>"):
            missing.append(re.sub(r"<[^>]+>", "", match.group(1)))
    return missing


@pytest.fixture
def add_kernel_snippet():
    """Run ``docs/snippets/add_kernel.py`` and unregister its kernel afterwards."""
    from riverice.kernels.base import KERNELS

    namespace = runpy.run_path(str(DOCS / "snippets" / "add_kernel.py"))
    try:
        yield namespace
    finally:
        KERNELS._classes.pop("parabolic", None)


def test_design_snippet_registers_a_kernel_that_integrates_to_one(add_kernel_snippet):
    import riverice.kernels

    source = (DOCS / "snippets" / "add_kernel.py").read_text().splitlines()
    assert len(source) < 30, "the design page promises a kernel in under 30 lines"
    cls = riverice.kernels.get("parabolic")
    assert cls is add_kernel_snippet["ParabolicKernel"]
    kernel = cls()
    l = 3.0
    r = np.linspace(0.0, kernel.support * l * 1.2, 200_001)
    integrand = kernel.w(r, l) * 2.0 * np.pi * r
    integral = np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(r))
    assert integral == pytest.approx(1.0, abs=1e-8)
    assert np.all(kernel.w(r[r >= kernel.support * l], l) == 0.0)
    # dW/dr agrees with a central difference of W inside the support
    rr = np.linspace(0.1, 0.9, 9) * kernel.support * l
    h = 1e-6
    fd = (kernel.w(rr + h, l) - kernel.w(rr - h, l)) / (2 * h)
    np.testing.assert_allclose(kernel.dw_dr(rr, l), fd, rtol=1e-6)


def test_fig4_study_tables_show_every_committed_record():
    """The study's tables come from its records: one row per run, the numbers as measured."""
    import json

    sys.path.insert(0, str(DOCS / "_ext"))
    import riverice_docs

    from verification.fig4_aspect_ratio import sweep_kind

    records = json.loads((DOCS / riverice_docs.FIG4_STUDY).read_text())["runs"]
    profiles, shares, thresholds = riverice_docs.fig4_study_tables(records)
    from verification.fig4_aspect_ratio import problem_key

    sweep = [r for r in records if sweep_kind(r["config"]) is not None]
    n_sweep = len(sweep)
    assert 0 < n_sweep < len(records)
    swept = {problem_key(r["config"]) for r in sweep}
    n_bases = sum(sweep_kind(r["config"]) is None and problem_key(r["config"]) in swept
                  for r in records)
    assert n_bases >= 3  # the paper set, the other set, V 0.6 with t_io 0.15 at least
    for table, n in ((profiles, len(records) - n_sweep), (shares, len(records) - n_sweep),
                     (thresholds, n_sweep + n_bases)):
        rows = [line for line in table.splitlines() if line.startswith("   * - ")]
        assert len(rows) == n + 1  # the header and one row per run
    x2 = next(r for r in records if r["name"] == "other_thresholds_x2")
    row = thresholds[thresholds.index(f"   * - {riverice_docs.rst_text(x2['label'])}"):]
    cells = [line[7:] for line in row.splitlines()[:9]]
    assert cells[1:6] == ["2", "2", "2", "2", "2"]
    assert cells[7] == f"{x2['mu_fit']:.2f}" and cells[8] == f"{100 * x2['l2']:.1f} %"
    other = next(r for r in records if r["name"] == "other")
    row = profiles[profiles.index(f"   * - {riverice_docs.rst_text(other['label'])}"):]
    cells = [line[7:] for line in row.splitlines()[:10]]
    assert cells[1] == f"{other['aspect_ratio']:.2f}"
    assert cells[3] == f"{100 * other['l2']:.1f} %"
    # the case's method first: every diagnostic run comes after every run without
    from verification.fig4_aspect_ratio import is_diagnostic

    order = riverice_docs._study_order(records, is_diagnostic)
    flags = {r["name"]: is_diagnostic(r["config"]) for r in order}
    assert list(flags.values()) == sorted(flags.values())
    assert flags["paper_e15"] and flags["other_dmin_1e-8"] and flags["other_no_boom_friction"]
    # thresholds x 4/3 with Delta_min x 4/3: a run of the threshold sweep, not a diagnostic
    assert not flags["other"] and not flags["v08_similar_thresholds"]
    assert sweep_kind(next(r for r in records if r["name"] == "v08_similar_thresholds")
                      ["config"])[0] == "all"


def test_fig4_roundoff_table_shows_every_committed_run_and_the_spread():
    import json

    sys.path.insert(0, str(DOCS / "_ext"))
    import riverice_docs

    record = json.loads((DOCS / riverice_docs.FIG4_ROUNDOFF).read_text())
    table = riverice_docs.fig4_roundoff_table(record)
    rows = [line for line in table.splitlines() if line.startswith("   * - ")]
    assert len(rows) == len(record["runs"]) + 2  # the header, one per run, the spread
    assert "(the case)" in table
    n_ok = sum(r["l2"] <= 0.05 for r in record["runs"])
    assert f"({n_ok} within L2 5 %)" in rows[-1]
    spread = table[table.index(rows[-1]):].splitlines()
    best, worst = (f(r["l2"] for r in record["runs"]) for f in (min, max))
    assert spread[1] == f"     - {100 * best:.2f} % to {100 * worst:.2f} %"  # L2, best to worst


def test_fig4_shear_table_shows_every_committed_run_with_its_cap():
    import json

    sys.path.insert(0, str(DOCS / "_ext"))
    import riverice_docs

    record = json.loads((DOCS / riverice_docs.FIG4_SHEAR).read_text())
    table = riverice_docs.fig4_shear_table(record)
    rows = [line for line in table.splitlines() if line.startswith("   * - ")]
    assert len(rows) == len(record["runs"]) + 1  # the header and one row per run
    for run, row in zip(record["runs"], rows[1:], strict=True):
        assert row == f"   * - {run['name']}"
        assert run["cap"] == pytest.approx(1.0 / (2.0 * run["e"]))
    from verification.fig4_shear_strength import RUNS

    assert [r["name"] for r in record["runs"]] == list(RUNS)  # every run of the study
    balance = riverice_docs.fig4_balance_table(record)
    rows = [line for line in balance.splitlines() if line.startswith("   * - ")]
    assert rows[1:] == [f"   * - {r['name']}" for r in record["runs"]]
    for run in record["runs"]:  # the end coefficient is the end record's own
        assert run["end"]["mu_balance"] == run["end"]["section"]["mu_balance"]


def test_the_run_from_python_snippet_runs(capsys, tmp_path, monkeypatch):
    """docs/snippets/run_from_python.py, included in getting_started.rst, runs as shown."""
    import tempfile

    monkeypatch.setattr(tempfile, "mkdtemp", lambda **kw: str(tmp_path / "run"))
    runpy.run_path(str(DOCS / "snippets" / "run_from_python.py"))
    out = capsys.readouterr().out
    assert "steps to t = 300 s" in out and f"outputs in {tmp_path / 'run'}" in out
    assert (tmp_path / "run" / "timeseries.nc").is_file()


def test_the_add_law_snippet_runs_and_its_law_is_picked_up(capsys):
    """docs/snippets/add_law.py (design page) runs, registers its law, and defines the
    viscosities the integrators need (no warning)."""
    import warnings

    from riverice.laws import LAWS

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            runpy.run_path(str(DOCS / "snippets" / "add_law.py"), run_name="__main__")
        assert "pressure-viscous" in LAWS.available()
        assert "steps, 80 parcels" in capsys.readouterr().out
    finally:
        LAWS._classes.pop("pressure-viscous", None)


def test_a_law_without_viscosities_is_warned_about():
    import numpy as np

    from riverice.geometry.channel import Channel
    from riverice.laws.base import ConstitutiveLaw
    from riverice.simulation import Simulation, lattice_parcels

    class Bare(ConstitutiveLaw):
        max_concentration, rho_ice = 0.6, 917.0

        def ice_strength(self, thickness, concentration):
            return np.zeros_like(thickness)

        def stress(self, rates, pressure, parcels=None, *, dt=None):
            z = np.zeros_like(pressure)
            return z, z, z

    with pytest.warns(UserWarning, match=r"law Bare does not define viscosities\(\)"):
        Simulation(lattice_parcels(10.0, 50.0, 0.0, 20.0, 10.0, 0.2, 0.6),
                   Channel.straight(100.0, 20.0), law=Bare())
