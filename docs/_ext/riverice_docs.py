"""Sphinx extension for the riverice docs: pages generated from the repository.

At ``builder-inited`` it writes, under ``docs/generated/`` (not in git):

* ``tutorials/*.ipynb`` -- copies of ``tutorials/*.ipynb`` so that myst-nb renders
  (and executes) them inside the source tree;
* ``gallery/<script>.md`` -- one page per method-comparison script listed in
  ``riverice_gallery``: the script's docstring, the figures it writes when run
  with ``--quick --output DIR``, its ``summary.md`` and its source;
* ``invariants.rst`` -- the table of every hypothesis ``@given`` test under
  ``tests/``, with the invariant it checks (the test's docstring) and its place;
* ``scenario_keys.rst`` -- every scenario key with its default, range and meaning,
  from the schema;
* ``fig4_study_profiles.rst``, ``fig4_study_bank_share.rst``,
  ``fig4_study_thresholds.rst`` -- the tables of the
  Fig. 4 aspect-ratio study, from its committed records (``docs/measured/``).

A comparison script that fails or writes no figure is a build warning, hence an
error under ``sphinx-build -W``.
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import directives
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)


def _write_if_changed(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` unless it already holds exactly that text."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


# --- tutorials ------------------------------------------------------------------


def copy_tutorials(root: Path, generated: Path) -> list[str]:
    """Copy the tutorial notebooks into the docs source tree; return their names."""
    target = generated / "tutorials"
    target.mkdir(parents=True, exist_ok=True)
    names = []
    for nb in sorted((root / "tutorials").glob("*.ipynb")):
        names.append(nb.name)
        dest = target / nb.name
        if not dest.exists() or dest.read_bytes() != nb.read_bytes():
            shutil.copyfile(nb, dest)
    for stale in target.glob("*.ipynb"):
        if stale.name not in names:
            stale.unlink()
    return names


# --- method-comparison gallery --------------------------------------------------


def _source_key(script: Path, root: Path) -> str:
    """Hash of the script and of the library it runs (re-run when either changes)."""
    h = hashlib.sha256(script.read_bytes())
    for path in sorted((root / "riverice").rglob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()


def _docstring(script: Path) -> str:
    tree = ast.parse(script.read_text(encoding="utf-8"))
    return ast.get_docstring(tree) or ""


DEFAULT_ARGS = ("--quick", "--output", "{out}")


def run_comparison(
    script: Path, outdir: Path, root: Path, timeout: float, args: tuple[str, ...] = DEFAULT_ARGS
) -> tuple[bool, str]:
    """Run one comparison script in quick mode (cached by source hash and arguments)."""
    key = _source_key(script, root) + repr(args)
    stamp = outdir / ".source-key"
    if stamp.exists() and stamp.read_text() == key and any(outdir.glob("*.png")):
        return True, "cached"
    if outdir.exists():
        shutil.rmtree(outdir)
    outdir.mkdir(parents=True)
    env = dict(os.environ, PYTHONPATH=str(root), MPLBACKEND="Agg")
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            [sys.executable, str(script), *(a.format(out=outdir) for a in args)],
            cwd=root,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return False, f"timed out after {timeout:.0f} s"
    if proc.returncode != 0:
        return (
            False,
            f"exit status {proc.returncode}:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}",
        )
    if not any(outdir.glob("*.png")):
        return False, "wrote no PNG figure"
    (outdir / "stdout.txt").write_text(proc.stdout, encoding="utf-8")
    stamp.write_text(key)
    return True, f"ran in {time.perf_counter() - start:.1f} s"


def gallery_page(
    script: Path,
    outdir: Path,
    ran: bool,
    args: tuple[str, ...] = DEFAULT_ARGS,
    committed: bool = False,
    where: str = "docs/gallery_results",
    readme: str | None = None,
) -> str:
    """MyST page for one comparison script."""
    doc = _docstring(script).strip()
    title, _, body = doc.partition("\n")
    title = title.strip().rstrip(".") or script.stem
    # the docstring is reST (roles, literals, literal blocks): render it as such
    lines = [f"# {title}", "", "```{eval-rst}", body.strip(), "```", ""]
    rel = f"../../../verification/{script.name}"
    shown = " ".join(a.format(out="out/") for a in args)
    if committed:
        stamp = outdir / "RUN.txt"
        when = stamp.read_text(encoding="utf-8").strip() if stamp.exists() else "see there"
        lines += [
            f"Script: `verification/{script.name}`. It is too slow to run during a "
            f"documentation build; this page shows the outputs of a run committed in "
            f"`{where}/` ({when}).",
            "",
        ]
        if readme:
            lines += [f"How they were made: `{readme}`.", ""]
    else:
        lines += [
            f"Script: `verification/{script.name}`. This page shows the run "
            f"`PYTHONPATH=. python verification/{script.name} {shown}` made during the "
            "documentation build (a reduced size; see the script for the full comparison).",
            "",
        ]
    if ran:
        for png in sorted(outdir.glob("*.png")):
            lines += [f"```{{image}} {outdir.name}/{png.name}", ":width: 90%", "```", ""]
        summary = outdir / "summary.md"
        tables = [summary] if summary.exists() else sorted(outdir.glob("*.md"))
        stdout = outdir / "stdout.txt"
        if tables:
            lines += ["## Numbers from this build", ""]
            for table in tables:
                lines += [table.read_text(encoding="utf-8"), ""]
        elif stdout.exists() and stdout.read_text(encoding="utf-8").strip():
            text = "\n".join(stdout.read_text(encoding="utf-8").rstrip().splitlines()[-60:])
            lines += ["## Output of this build's run", "", "```text", text, "```", ""]
    else:
        why = (
            "no committed outputs exist yet (run `python docs/update_gallery.py`)"
            if committed
            else "this build did not run the script (`RIVERICE_DOCS_GALLERY=off`)"
        )
        lines += ["```{note}", f"No figure is shown: {why}.", "```", ""]
    lines += ["## Source", "", f"```{{literalinclude}} {rel}", ":language: python", "```", ""]
    return "\n".join(lines)


def build_gallery(app: Sphinx, root: Path, generated: Path) -> None:
    """Run the configured comparison scripts and write their pages."""
    target = generated / "gallery"
    target.mkdir(parents=True, exist_ok=True)
    wanted = set()
    committed_dir = Path(app.srcdir) / "gallery_results"
    for entry in app.config.riverice_gallery:
        committed = isinstance(entry, dict)
        if committed:
            name, args = entry["script"], entry.get("args", DEFAULT_ARGS)
        else:
            name, args = (entry, DEFAULT_ARGS) if isinstance(entry, str) else (entry[0], entry[1])
        args = tuple(args)
        script = root / "verification" / name
        stem = Path(name).stem
        wanted.add(stem)
        if not script.exists():
            logger.warning("gallery: verification/%s does not exist", name)
            continue
        outdir = target / stem
        ran = False
        if committed:
            # too slow for a docs build: show the outputs committed by docs/update_gallery.py
            if outdir.exists():
                shutil.rmtree(outdir)
            source = root / entry["results"] if "results" in entry else committed_dir / stem
            if source.is_dir() and any(source.glob("*.png")):
                shutil.copytree(source, outdir)
                ran = True
            where = source.relative_to(root).as_posix()
            notes = source.parent / "README.md"
            readme = notes.relative_to(root).as_posix() if notes.exists() else None
            _write_if_changed(
                target / f"{stem}.md",
                gallery_page(script, outdir, ran, args, committed=True, where=where, readme=readme),
            )
            continue
        if app.config.riverice_gallery_mode == "run":
            ok, message = run_comparison(
                script, outdir, root, app.config.riverice_gallery_timeout, args
            )
            if not ok:
                logger.warning("gallery: verification/%s failed: %s", name, message)
            else:
                logger.info("gallery: verification/%s %s", name, message)
            ran = ok
        _write_if_changed(target / f"{stem}.md", gallery_page(script, outdir, ran, args))
    for stale in target.glob("*.md"):
        if stale.stem not in wanted:
            stale.unlink()


# --- verification report --------------------------------------------------------

_RST_SPECIAL = re.compile(r"([\\*`|_])")


def rst_text(text: object) -> str:
    """``text`` as plain reST text: every markup character escaped, newlines joined."""
    return _RST_SPECIAL.sub(r"\\\1", " ".join(str(text).split()))


def _number(x: object) -> str:
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def case_descriptions(root: Path) -> dict[str, str]:
    """Case name -> description, from the case scripts (empty if they cannot be loaded)."""
    try:
        from riverice.verify.discovery import discover_cases

        return {c.name: c.description for c in discover_cases(root / "verification")}
    except Exception as exc:  # a broken case script is reported by riverice verify itself
        logger.info("verification: case descriptions unavailable (%s)", exc)
        return {}


def verification_page(report: dict, descriptions: dict[str, str]) -> str:
    """The reST page of a verification report (``report.json`` of ``riverice verify``)."""
    summary = report.get("summary", {})
    lines = [
        ".. This file is generated by docs/_ext/riverice_docs.py from report.json; do not edit.",
        "",
        "Verification report",
        "===================",
        "",
        f"riverice {rst_text(report.get('riverice_version', '?'))}, "
        f"{rst_text(report.get('created_utc', '?'))}, Python {rst_text(report.get('python', '?'))}"
        + (
            ", **quick mode** (coarser runs with their own stated tolerances)"
            if report.get("quick")
            else ""
        )
        + ".",
        "",
        f"{summary.get('total', 0)} case(s): {summary.get('pass', 0)} passed, "
        f"{summary.get('fail', 0)} failed, {summary.get('xfail', 0)} expected failure(s), "
        f"{summary.get('xpass', 0)} unexpectedly passed, {summary.get('error', 0)} error(s). "
        f"Units: {rst_text(report.get('units', 'SI'))}.",
        "",
        ".. list-table::",
        "   :header-rows: 1",
        "",
        "   * - case",
        "     - status",
        "     - metrics passed",
        "     - wall time (s)",
    ]
    cases = report.get("cases", [])
    missing = sorted(set(descriptions) - {c["name"] for c in cases})
    for c in cases:
        metrics = c.get("metrics", [])
        ok = sum(bool(m.get("passed")) for m in metrics)
        lines += [
            f"   * - {rst_text(c['name'])}",
            f"     - **{str(c.get('status', '?')).upper()}**",
            f"     - {ok}/{len(metrics)}",
            f"     - {c.get('wall_time_s', float('nan')):.2f}",
        ]
    if missing:
        lines += [
            "",
            ".. note::",
            "",
            "   Cases that exist but were not run for this report (run them with",
            "   ``riverice verify --quick NAME``): "
            + ", ".join(f"``{name}``" for name in missing)
            + ".",
        ]
    for c in cases:
        title = f"{c['name']}: {str(c.get('status', '?')).upper()}"
        lines += ["", rst_text(title), "-" * len(rst_text(title)), ""]
        if descriptions.get(c["name"]):
            lines += [rst_text(descriptions[c["name"]]), ""]
        if c.get("expected_failure"):
            lines += [f"**Expected failure:** {rst_text(c.get('xfail_reason', ''))}", ""]
        metrics = c.get("metrics", [])
        if metrics:
            lines += [
                ".. list-table::",
                "   :header-rows: 1",
                "   :widths: 28 10 12 6 6 38",
                "",
                "   * - metric",
                "     - value",
                "     - tolerance",
                "     - unit",
                "     - result",
                "     - reason for the tolerance",
            ]
            for m in metrics:
                lines += [
                    f"   * - {rst_text(m.get('name', ''))}",
                    f"     - {rst_text(_number(m.get('value')))}",
                    f"     - {rst_text(m.get('comparison', ''))} "
                    f"{rst_text(_number(m.get('tolerance')))}",
                    f"     - {rst_text(m.get('unit', ''))}",
                    f"     - {'pass' if m.get('passed') else '**FAIL**'}",
                    f"     - {rst_text(m.get('reason', ''))}",
                ]
            lines.append("")
        for fig in c.get("figures", []):
            lines += [f".. image:: verification/{fig}", "   :width: 90%", ""]
        for note in c.get("notes", []):
            lines.append(f"* {rst_text(note)}")
        if c.get("notes"):
            lines.append("")
        if c.get("error"):
            lines += ["::", ""] + [f"   {line}" for line in str(c["error"]).splitlines()] + [""]
    return "\n".join(lines) + "\n"


def build_verification(app: Sphinx, root: Path, generated: Path) -> str | None:
    """Put the verification report into ``generated/``; return its page name or None.

    ``riverice_verify_mode``: ``"committed"`` copies ``docs/verification_report/``
    (written by ``docs/update_verification_report.py``); ``"run"`` runs
    ``riverice verify --quick`` at build time; ``"off"`` includes no report. The page
    is rendered from ``report.json``.
    """
    mode = app.config.riverice_verify_mode
    target = generated / "verification"
    if target.exists():
        shutil.rmtree(target)
    if mode == "off":
        return None
    if mode == "run":
        env = dict(os.environ, PYTHONPATH=str(root), MPLBACKEND="Agg")
        try:
            proc = subprocess.run(
                [sys.executable, "-m", "riverice.cli", "verify", "--quick", "--out", str(target)],
                cwd=root,
                env=env,
                capture_output=True,
                text=True,
                timeout=app.config.riverice_verify_timeout,
            )
        except subprocess.TimeoutExpired:
            logger.warning("verification: riverice verify --quick timed out")
            return None
        # exit status 1 means a case failed: the report says so, which is not a build error
        if proc.returncode not in (0, 1) or not (target / "report.json").exists():
            logger.warning("verification: riverice verify crashed:\n%s", proc.stderr[-3000:])
            return None
    else:
        committed = Path(app.srcdir) / "verification_report"
        if not (committed / "report.json").exists():
            return None
        shutil.copytree(committed, target)
    report = json.loads((target / "report.json").read_text(encoding="utf-8"))
    _write_if_changed(
        generated / "verification_report.rst", verification_page(report, case_descriptions(root))
    )
    return "generated/verification_report"


# --- property-test invariants ---------------------------------------------------


def _is_given(decorator: ast.expr) -> bool:
    func = decorator.func if isinstance(decorator, ast.Call) else decorator
    return (isinstance(func, ast.Name) and func.id == "given") or (
        isinstance(func, ast.Attribute) and func.attr == "given"
    )


def find_property_tests(tests_dir: Path) -> list[dict[str, str | int]]:
    """Every ``@given``-decorated test function under ``tests_dir``.

    Returns
    -------
    list of dict
        One entry per test with keys ``file``, ``name`` (``Class.test`` inside a
        class), ``line`` and ``invariant`` (the docstring's first paragraph, or
        the test name in words when there is no docstring).
    """
    found: list[dict[str, str | int]] = []
    for path in sorted(tests_dir.rglob("test_*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))

        def visit(node: ast.AST, prefix: str, path: Path = path) -> None:
            for child in ast.iter_child_nodes(node):
                if isinstance(child, ast.ClassDef):
                    visit(child, f"{prefix}{child.name}.")
                elif isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                    if any(_is_given(d) for d in child.decorator_list):
                        doc = ast.get_docstring(child) or ""
                        text = " ".join(doc.split("\n\n")[0].split())
                        if not text:
                            text = child.name.removeprefix("test_").replace("_", " ") + "."
                        found.append(
                            {
                                "file": path.relative_to(tests_dir.parent).as_posix(),
                                "name": prefix + child.name,
                                "line": child.lineno,
                                "invariant": text,
                            }
                        )

        visit(tree, "")
    return found


def invariants_page(tests: list[dict[str, str | int]]) -> str:
    """The reST table of property tests, grouped by test file."""
    lines = [
        ".. This file is generated by docs/_ext/riverice_docs.py; do not edit.",
        "",
        f"The suite has **{len(tests)}** property-based tests "
        f"in {len({t['file'] for t in tests})} files.",
        "",
    ]
    if not tests:
        return "\n".join(lines + ["No ``@given`` test exists yet.", ""])
    current = None
    for t in tests:
        if t["file"] != current:
            current = t["file"]
            lines += [
                "",
                f"``{current}``",
                "",
                ".. list-table::",
                "   :header-rows: 1",
                "   :widths: 35 65",
                "",
                "   * - test (line)",
                "     - invariant",
            ]
        invariant = str(t["invariant"]).replace("|", "\\|")
        lines += [f"   * - ``{t['name']}`` ({t['line']})", f"     - {invariant}"]
    return "\n".join(lines) + "\n"


# --- docstrings: |x| is an absolute value, not a substitution --------------------

_INLINE_LITERAL = re.compile(r"(``.+?``|:[\w:]+:`.+?`|`[^`]+?`_?)")


def _escape_bars(line: str) -> str:
    """Escape ``|`` outside inline literals and roles, so that ``|V|`` stays text."""
    parts = _INLINE_LITERAL.split(line)
    for k in range(0, len(parts), 2):
        parts[k] = re.sub(r"(?<!\\)\|", r"\\|", parts[k])
    return "".join(parts)


def escape_absolute_values(app, what, name, obj, options, lines: list[str]) -> None:
    """``autodoc-process-docstring`` hook: treat ``|...|`` in docstrings as plain text.

    Docstrings write magnitudes as ``|V|`` or ``|dx|``; reST would read them as
    substitution references and fail the build. Literal blocks (after ``::``) and
    doctest lines are left alone.
    """
    literal_indent: int | None = None
    for k, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if literal_indent is not None:
            if stripped and indent <= literal_indent:
                literal_indent = None
            else:
                continue
        if stripped.startswith((">>>", "... ")):
            continue
        lines[k] = _escape_bars(line)
        if line.rstrip().endswith("::"):
            literal_indent = indent


def skip_foreign_members(app, what, name, obj, skip, options):
    """``autodoc-skip-member`` hook: never document objects imported from other packages.

    autodoc can mistake a compiled class such as ``scipy.spatial.cKDTree`` for a member
    of the riverice module that imports it.
    """
    module = getattr(obj, "__module__", None)
    if what == "module" and isinstance(module, str) and not module.startswith("riverice"):
        return True
    return None


# --- directives -----------------------------------------------------------------


class MethodsTable(SphinxDirective):
    """``.. riverice-methods::`` -- a table of the registered methods of each family.

    Built from :func:`riverice.cli.list.families` at build time, so it always shows
    what the code registers.
    """

    has_content = False

    def run(self) -> list[nodes.Node]:
        """Return the table as parsed reST."""
        from riverice.cli.list import families

        rows = [".. list-table::", "   :header-rows: 1", "", "   * - family", "     - registered"]
        for family, names in families(notes=True).items():
            shown = ", ".join(_as_literal(n) for n in names) if names else "(none yet)"
            rows += [f"   * - {family}", f"     - {shown}"]
        return self._parse(rows)

    def _parse(self, rows: list[str]) -> list[nodes.Node]:
        container = nodes.container()
        self.state.nested_parse(StringList(rows, source="riverice-methods"), 0, container)
        return container.children


def _as_literal(entry: str) -> str:
    """``name`` as a literal, its note (``"function (Python API only)"``) as text."""
    name, _, note = entry.partition(" (")
    return f"``{name}``" + (f" ({note}" if note else "")


class AutoModules(SphinxDirective):
    """``.. riverice-automodules:: package`` -- automodule a package and its submodules.

    Every public submodule that exists is documented, so an API page grows as the
    code lands. With ``:skip:`` a comma-separated list of submodule names is left out.
    """

    required_arguments = 1
    option_spec = {"skip": directives.unchanged}

    def run(self) -> list[nodes.Node]:
        """Return the automodule directives as parsed reST."""
        import importlib
        import pkgutil

        name = self.arguments[0]
        skip = {s.strip() for s in self.options.get("skip", "").split(",") if s.strip()}
        package = importlib.import_module(name)
        modules = [name]
        if hasattr(package, "__path__"):
            for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
                if not info.name.startswith("_") and info.name not in skip:
                    modules.append(f"{name}.{info.name}")
        rows: list[str] = []
        for mod in modules:
            rows += [
                f".. rubric:: ``{mod}``",
                "",
                f".. automodule:: {mod}",
                "   :ignore-module-all:",
                "",
            ]
        container = nodes.container()
        self.state.nested_parse(
            StringList(rows, source=f"riverice-automodules {name}"), 0, container
        )
        return container.children


# --- wiring ---------------------------------------------------------------------


# --- measured study tables ------------------------------------------------------------

FIG4_STUDY = "measured/fig4_aspect_ratio.json"
"""The records of ``verification/fig4_aspect_ratio.py`` (under ``docs/``)."""


def _pct(x: float, signed: bool = False) -> str:
    return f"{100 * x:+.1f} %" if signed else f"{100 * x:.1f} %"


def _study_order(records: list[dict], is_diagnostic) -> list[dict]:
    """The runs with the case's method first, then the diagnostics, each by the jam's L/B."""
    return sorted(records, key=lambda r: (is_diagnostic(r["config"]), r["aspect_ratio"]))


def _list_table(title: str, header: list[str], rows: list[list[str]]) -> str:
    lines = [f".. list-table:: {title}", "   :header-rows: 1", ""]
    for row in [header, *rows]:
        lines.append(f"   * - {rst_text(row[0])}")
        lines.extend(f"     - {rst_text(cell)}" for cell in row[1:])
    return "\n".join(lines) + "\n"


def _fig4_study():
    """The study script's module (its rule for which runs are diagnostics)."""
    root = str(Path(__file__).resolve().parents[2])
    if root not in sys.path:
        sys.path.insert(0, root)
    from verification import fig4_aspect_ratio

    return fig4_aspect_ratio


def fig4_study_tables(records: list[dict]) -> tuple[str, str, str]:
    """The Fig. 4 aspect-ratio study's three tables (rst), built from its records.

    Returns the profile table (errors against eq. 48, at rest) and the bank-share table
    (the bank friction's share of the drag while the jam forms and at the end), both of
    the runs at the case's thresholds, and the threshold table (the runs with other
    rest-state thresholds or zig-zag damping, with the factors).
    """
    study = _fig4_study()
    sweep = [r for r in records if study.sweep_kind(r["config"]) is not None]
    runs = _study_order([r for r in records if r not in sweep], study.is_diagnostic)

    def rest(r: dict) -> str:
        if r["at_rest"]:
            return f"{r['sim_time']:.0f} s"
        return f"not at rest at {r['sim_time']:.0f} s ({1000 * r['max_speed']:.3f} mm/s)"

    profiles = _list_table(
        "Fig. 4 on the quick geometry (B = 150 m; 288 parcels of 25 m unless stated; "
        "CASE_METHOD), each run to rest unless stated (generated from "
        "docs/measured/fig4_aspect_ratio.json)",
        ["run", "L/B at rest", "best-fitting mu", "L2 vs eq. 48", "L-inf", "length",
         "near the boom", "bank friction / capacity", "at rest at", "CPU time"],
        [[r["label"], f"{r['aspect_ratio']:.2f}", f"{r['mu_fit']:.2f}", _pct(r["l2"]),
          _pct(r["linf"]), _pct(r["length_error"], True), _pct(r["near_boom_error"], True),
          f"{r['friction_mobilised']:.2f}", rest(r), f"{r['cpu_time']:.0f} s"] for r in runs],
    )
    shares = _list_table(
        "The bank friction's share of the water drag on the ice (same runs; forming: "
        "median over the steps with 25-90 % of the parcels critical; mu: the coefficient "
        "whose eq. 48 balance gives that share)",
        ["run", "L/B at rest", "eq. 48's share (mu_1)", "share while forming", "mu from it",
         "share at the end", "mu from it", "best-fitting mu of the profile"],
        [[r["label"], f"{r['aspect_ratio']:.2f}", f"{r['bank_share_eq48']:.2f}",
          f"{r['bank_share_forming']:.2f}", f"{r['mu_from_share_forming']:.2f}",
          f"{r['bank_share_end']:.2f}", f"{r['mu_from_share_end']:.2f}",
          f"{r['mu_fit']:.2f}"] for r in runs],
    )

    def factors(r: dict) -> list[str]:
        ratios = study.threshold_ratios(r["config"])
        return [f"{ratios[k]:.3g}" for k in ("critical_speed", "critical_strain_rate",
                                             "stop_speed", "delta_min", "damping_rate")]

    keys = {study.problem_key(r["config"]) for r in sweep}
    bases = [r for r in runs if study.problem_key(r["config"]) in keys]

    def order(r: dict) -> tuple:
        kind = study.sweep_kind(r["config"])
        return (study.problem_key(r["config"]), "all" if kind is None else kind[0],
                study.threshold_ratios(r["config"])["damping_rate"])

    ordered = sorted(sweep + bases, key=order)
    thresholds = _list_table(
        "The rest state's thresholds and the zig-zag damping (same geometry; with the "
        "problem's run at the case's thresholds, factors 1; each factor over the case's: "
        "the critical speed 1 mm/s, delta_c 1e-4 1/s, the stop and rest "
        "speeds 0.5 mm/s, Delta_min 1e-7 1/s, the damping rate 1 / 20 s; 0: no damping)",
        ["run", "critical speed x", "delta_c x", "stop speed x", "Delta_min x",
         "damping rate x", "L/B at rest", "best-fitting mu", "L2 vs eq. 48", "L-inf",
         "length", "near the boom", "at rest at", "CPU time"],
        [[r["label"], *factors(r), f"{r['aspect_ratio']:.2f}", f"{r['mu_fit']:.2f}",
          _pct(r["l2"]), _pct(r["linf"]), _pct(r["length_error"], True),
          _pct(r["near_boom_error"], True), rest(r), f"{r['cpu_time']:.0f} s"]
         for r in ordered],
    )
    return profiles, shares, thresholds


FIG4_ROUNDOFF = "measured/fig4_roundoff.json"
"""The records of ``verification/fig4_roundoff.py`` (under ``docs/``)."""


def _roundoff_label(r: dict) -> str:
    if r["seed"] == 0:
        return f"{r['solve']} solve, unperturbed" + (" (the case)" if r["solve"] == "schur"
                                                     else "")
    return f"{r['solve']} solve, seed {r['seed']}"


def fig4_roundoff_table(record: dict) -> str:
    """The round-off ensemble's table (rst): one row per run, then the spread."""
    runs = record["runs"]

    def l2(x: float) -> str:  # two decimals: the target is crossed by hundredths here
        return f"{100 * x:.2f} %"

    rows = [[_roundoff_label(r), l2(r["l2"]), _pct(r["linf"]), _pct(r["length_error"], True),
             _pct(r["near_boom_error"], True), f"{r['mu_fit']:.2f}", f"{r['sim_time']:.0f} s",
             f"{r['steps']:.0f}", f"{r['cpu_time']:.0f} s"] for r in runs]
    s = record["summary"]

    def span(key: str, pct: bool, signed: bool = False) -> str:
        lo, hi = s[key]["min"], s[key]["max"]
        if key == "l2":
            return f"{l2(lo)} to {l2(hi)}"
        if pct:
            return f"{_pct(lo, signed)} to {_pct(hi, signed)}"
        return f"{lo:.2f} to {hi:.2f}" if key == "mu_fit" else f"{lo:.0f} to {hi:.0f}"

    rows.append([f"spread over the {s['runs']} runs ({s['within_l2_target']} within L2 5 %)",
                 span("l2", True), span("linf", True), span("length_error", True, True),
                 span("near_boom_error", True, True), span("mu_fit", False),
                 span("sim_time", False) + " s", span("steps", False), ""])
    return _list_table(
        "The quick Fig. 4 paper set, runs that differ by round-off only (seed K: every "
        f"initial lateral position times 1 + {record['perturbation']:g} z; generated from "
        "docs/measured/fig4_roundoff.json)",
        ["run", "L2 vs eq. 48", "L-inf", "length", "near the boom", "best-fitting mu",
         "at rest at", "steps", "CPU time"],
        rows,
    )


FIG4_SHEAR = "measured/fig4_shear_strength.json"
"""The records of ``verification/fig4_shear_strength.py`` (under ``docs/``)."""


def fig4_shear_table(record: dict) -> str:
    """The shear-strength study's table (rst): per run, the shear over strength of the
    wall row and the next row while the jam forms (medians), the friction used, and the
    fitted coefficient at the end of the run (at rest, or when the run stopped)."""

    def ratio(x: float) -> str:
        return "--" if x != x else f"{x:.2f}"

    rows = []
    for r in record["runs"]:
        f = r["forming"]
        rows.append([
            r["name"], f"{r['e']:g} ({r['cap']:.3f})",
            (f"{r['sim_time']:.0f} s" if r["at_rest"]
             else f"no, still moving at {r['sim_time']:.0f} s"),
            f"{r['mu_fit']:.2f}", _pct(r["l2"]),
            ratio(f["row0"]["plain_ratio"]), ratio(f["row0"]["held_ratio"]),
            _pct(f["row0"]["held_beyond_cap"]),
            ratio(f["row1"]["plain_ratio"]), ratio(f["row1"]["held_ratio"]),
            ratio(f["row0"]["friction_over_strength"]),
            ratio(f["row0"].get("capacity_over_strength", float("nan"))),
            f"{r['cpu_time']:.0f} s"])
    return _list_table(
        "Shear over strength, abs(sigma_xy) / P, near the bank while the quick Fig. 4 jam forms "
        "(medians over the records with 5-95 % of the jam critical; the jam: parcels slower "
        f"than {record['jam_speed']:g} V; generated from docs/measured/fig4_shear_strength.json)",
        ["run", "e (cap 1/(2e))", "at rest at", "best-fitting mu at the end", "L2 vs eq. 48",
         "wall row, plain law", "wall row, held", "held wall-row parcels beyond the cap",
         "next row, plain law", "next row, held", "wall row: |F_f| / (P N t l_B)",
         "wall row: tan(phi_B) F_N / (P N t l_B)", "CPU time"],
        rows,
    )


def fig4_balance_table(record: dict) -> str:
    """The shear-strength study's balance table (rst): per run, the bank coefficient of
    eq. 48's balance in the jam's stretch beside the wall row, while the jam forms
    (medians) and at the end of the run, against the profile's fitted coefficient."""

    def num(x: float, fmt: str = ".2f") -> str:
        return "--" if x != x else format(x, fmt)

    rows = []
    for r in record["runs"]:
        f, end = r["forming"]["section"], r["end"]
        rows.append([
            r["name"], f"{r['mu_fit']:.2f}",
            num(r["forming"]["row0"]["friction_over_strength"], ".3f"),
            num(f["wall_over_section"]), num(f["longitudinal_over_strength"]),
            num(f["mu_balance"], ".3f"),
            num(end["row0"]["friction_over_strength"], ".3f"), num(end["mu_balance"], ".3f"),
            *(_pct(r["forming"]["loads"][k]) for k in ("bank", "hold", "boom")),
            num(sum(r["forming"]["loads"][k] for k in ("bank", "hold", "boom"))),
            *(_pct(end["loads"][k]) for k in ("bank", "hold", "boom")),
            num(sum(end["loads"][k] for k in ("bank", "hold", "boom"))),
        ])
    return _list_table(
        "Eq. 48's balance in the quick Fig. 4 jams: the bank friction per unit length over "
        "the width-averaged along-channel force per width, in the stretch of jam beside its "
        "wall row, while the jam forms (medians over the same records as above) and at the "
        "end of the run; and who carries the water drag on the ice: the banks' friction, the "
        "hold of the stopped parcels (eq. 50) and the boom (generated from "
        "docs/measured/fig4_shear_strength.json)",
        ["run", "best-fitting mu at the end", "forming: wall row |F_f| / (P N t l_B)",
         "forming: wall row P N t over the section's", "forming: -sigma_xx / P (section)",
         "forming: balance mu", "end: wall row |F_f| / (P N t l_B)", "end: balance mu",
         "forming: share of the drag on the banks", "forming: on the hold of stopped parcels",
         "forming: on the boom", "forming: the three together", "end: on the banks",
         "end: on the hold", "end: on the boom", "end: the three together"],
        rows,
    )


def build_study_tables(docs: Path, generated: Path) -> None:
    """Write ``generated/fig4_study_{profiles,bank_share,thresholds}.rst`` from
    :data:`FIG4_STUDY`, ``generated/fig4_roundoff.rst`` from :data:`FIG4_ROUNDOFF` and
    ``generated/fig4_shear_{strength,balance}.rst`` from :data:`FIG4_SHEAR`."""
    records = json.loads((docs / FIG4_STUDY).read_text(encoding="utf-8"))["runs"]
    profiles, shares, thresholds = fig4_study_tables(records)
    _write_if_changed(generated / "fig4_study_profiles.rst", profiles)
    _write_if_changed(generated / "fig4_study_bank_share.rst", shares)
    _write_if_changed(generated / "fig4_study_thresholds.rst", thresholds)
    roundoff = json.loads((docs / FIG4_ROUNDOFF).read_text(encoding="utf-8"))
    _write_if_changed(generated / "fig4_roundoff.rst", fig4_roundoff_table(roundoff))
    shear = json.loads((docs / FIG4_SHEAR).read_text(encoding="utf-8"))
    _write_if_changed(generated / "fig4_shear_strength.rst", fig4_shear_table(shear))
    _write_if_changed(generated / "fig4_shear_balance.rst", fig4_balance_table(shear))


def toctree(entries: list[str], empty: str) -> str:
    """A hidden-free toctree of ``entries``, or the sentence ``empty`` when there are none."""
    if not entries:
        return empty + "\n"
    return "\n".join([".. toctree::", "   :maxdepth: 1", "", *[f"   {e}" for e in entries], ""])


def on_builder_inited(app: Sphinx) -> None:
    """Generate every page that is built from the repository."""
    root = Path(app.config.riverice_root)
    generated = Path(app.srcdir) / "generated"
    notebooks = copy_tutorials(root, generated)
    _write_if_changed(
        generated / "tutorials_toc.rst",
        toctree(
            [f"generated/tutorials/{Path(n).stem}" for n in notebooks],
            "No tutorial notebook is in this build yet.",
        ),
    )
    build_gallery(app, root, generated)
    pages = sorted(p.stem for p in (generated / "gallery").glob("*.md"))
    _write_if_changed(
        generated / "gallery_toc.rst",
        toctree(
            [f"generated/gallery/{p}" for p in pages], "No comparison script is in this build yet."
        ),
    )
    report = build_verification(app, root, generated)
    if report is None:
        stale = generated / "verification_report.rst"
        if stale.exists():
            stale.unlink()
    _write_if_changed(
        generated / "verification_toc.rst",
        toctree(
            [report] if report else [],
            "No verification report is included in this build (see below for how to make one).",
        ),
    )
    _write_if_changed(
        generated / "invariants.rst", invariants_page(find_property_tests(root / "tests"))
    )
    _write_if_changed(generated / "scenario_keys.rst", scenario_keys_page())
    build_study_tables(Path(app.srcdir), generated)


def scenario_keys_page() -> str:
    """One table per scenario section: every key, its default, what is allowed and its meaning.

    Read from :data:`riverice.scenario.schema.SCHEMA`, the table validation uses, so the
    page cannot drift from what a scenario accepts.
    """
    from riverice.scenario.schema import SCHEMA
    from riverice.scenario.toml_writer import format_value

    parts = []
    for section, keys in SCHEMA.items():
        rows = []
        for name, key in keys.items():
            default = "(derived)" if key.default is None else format_value(key.default)
            if len(default) > 60:
                default = default[:57] + "..."
            rows.append([name, default, key.allowed(), key.doc])
        parts.append(_list_table(f"[{section}]", ["key", "default", "allowed", "meaning"],
                                 rows))
    return "\n".join(parts)


def setup(app: Sphinx) -> dict[str, object]:
    """Register the configuration values and the generator hook."""
    app.add_config_value("riverice_root", "", "env")
    app.add_config_value("riverice_gallery", [], "env")
    app.add_config_value("riverice_gallery_mode", "run", "env")
    app.add_config_value("riverice_gallery_timeout", 90, "env")
    app.add_config_value("riverice_verify_mode", "committed", "env")
    app.add_config_value("riverice_verify_timeout", 300, "env")
    app.connect("builder-inited", on_builder_inited)
    app.connect("autodoc-process-docstring", escape_absolute_values, priority=600)
    app.connect("autodoc-skip-member", skip_foreign_members)
    app.add_directive("riverice-methods", MethodsTable)
    app.add_directive("riverice-automodules", AutoModules)
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True}
