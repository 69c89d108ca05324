"""The verification runner: cases, discovery, report, exit status, ``riverice verify``."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import pytest

from riverice.cli import main
from riverice.verify import (
    Case,
    CaseResult,
    Metric,
    discover_cases,
    exit_status,
    find_cases_dir,
    run_cases,
    select_cases,
)

GOOD = '''
from riverice.verify import Case, CaseResult, Metric


def body(out_dir, quick):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # a real computation: the trapezoid rule on x^2 over [0, 1], error ~ h^2/6
    n = 11 if quick else 101
    h = 1.0 / (n - 1)
    xs = [i * h for i in range(n)]
    approx = h * (sum(x * x for x in xs) - 0.5 * (xs[0] ** 2 + xs[-1] ** 2))
    err = abs(approx - 1.0 / 3.0)
    fig, ax = plt.subplots()
    ax.plot(xs, [x * x for x in xs])
    path = out_dir / "curve.png"
    fig.savefig(path)
    plt.close(fig)
    return CaseResult(
        metrics=[Metric("trapezoid error", err, 2e-3, "h^2/6 with h = 0.1", unit="1")],
        figures=[path], notes=[f"n = {n}"], data={"n": n},
    )


CASE = Case("trapezoid", "trapezoid rule against the exact integral", body)
'''

FAILING = '''
from riverice.verify import Case, CaseResult, Metric


def make_case():
    def body(out_dir, quick):
        return CaseResult(metrics=[Metric("error", 0.5, 0.1, "deliberately too strict")])
    return Case("too-strict", "a case that misses its tolerance", body)
'''

XFAIL = '''
from riverice.verify import Case, CaseResult, Metric


def body(out_dir, quick):
    return CaseResult(metrics=[Metric("error", 0.07, 0.05, "target of the issue")])


CASE = Case("known_gap", "documented gap", body, expected_failure=True,
            xfail_reason="measured 7 % against the 5 % target")
'''

HELPER = '''
raise RuntimeError("helper scripts without CASE must not be imported")
'''

BROKEN = '''
import not_a_module_anywhere  # noqa: F401

CASE = None
'''


def write_cases(folder: Path, **scripts: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in scripts.items():
        (folder / f"{name}.py").write_text(textwrap.dedent(text))
    return folder


def test_metric_pass_rules():
    assert Metric("e", 0.01, 0.05, "r").passed
    assert not Metric("e", 0.06, 0.05, "r").passed
    assert not Metric("e", math.nan, 0.05, "r").passed
    assert Metric("n", 10, 5, "r", comparison=">=").passed
    assert not Metric("n", 1, 5, "r", comparison=">=").passed
    with pytest.raises(ValueError, match="comparison"):
        Metric("e", 1, 1, "r", comparison="<")
    assert Metric("e", math.inf, 1, "r").to_dict()["value"] == "inf"


def test_case_statuses(tmp_path):
    ok = Case("a", "d", lambda out, q: CaseResult(metrics=[Metric("e", 0, 1, "r")])).run(tmp_path)
    assert ok.status == "pass" and ok.name == "a" and ok.wall_time >= 0
    bad = Case("b", "d", lambda out, q: CaseResult(metrics=[Metric("e", 2, 1, "r")])).run(tmp_path)
    assert bad.status == "fail" and bad.is_failure
    empty = Case("c", "d", lambda out, q: CaseResult()).run(tmp_path)
    assert empty.status == "error" and "no metrics" in empty.error

    def crash(out, q):
        raise ZeroDivisionError("boom")

    crashed = Case("d", "d", crash).run(tmp_path)
    assert crashed.status == "error" and "ZeroDivisionError" in crashed.error
    xf = Case("e", "d", lambda out, q: CaseResult(metrics=[Metric("e", 2, 1, "r")]),
              expected_failure=True, xfail_reason="measured 2 > 1").run(tmp_path)
    assert xf.status == "xfail" and not xf.is_failure
    xp = Case("f", "d", lambda out, q: CaseResult(metrics=[Metric("e", 0, 1, "r")]),
              expected_failure=True, xfail_reason="was 2").run(tmp_path)
    assert xp.status == "xpass" and not xp.is_failure
    assert exit_status([ok, xf, xp]) == 0 and exit_status([ok, bad]) == 1
    assert exit_status([crashed]) == 1
    with pytest.raises(ValueError, match="xfail_reason"):
        Case("g", "d", crash, expected_failure=True)


def test_discovery_skips_helpers_and_reports_broken_scripts(tmp_path):
    folder = write_cases(tmp_path / "verification", good=GOOD, failing=FAILING, xf=XFAIL,
                         helper=HELPER, broken=BROKEN, _private=HELPER)
    cases = discover_cases(folder)
    assert [c.name for c in cases] == ["broken", "known_gap", "too-strict", "trapezoid"]
    broken = cases[0].run(tmp_path / "out")
    assert broken.status == "error" and "not_a_module_anywhere" in broken.error
    assert [c.name for c in select_cases(cases, ["too_strict", "Known-Gap"])] == [
        "too-strict", "known_gap"]
    with pytest.raises(ValueError, match="known: broken, known_gap"):
        select_cases(cases, ["nope"])


def test_duplicate_names_rejected(tmp_path):
    folder = write_cases(tmp_path / "v", one=GOOD, two=GOOD)
    with pytest.raises(ValueError, match="defined twice"):
        discover_cases(folder)


def test_find_cases_dir(tmp_path):
    with pytest.raises(FileNotFoundError, match="cases_dir"):
        find_cases_dir(tmp_path / "missing")
    assert find_cases_dir(tmp_path) == tmp_path


def test_run_cases_writes_report(tmp_path):
    folder = write_cases(tmp_path / "verification", good=GOOD, failing=FAILING, xf=XFAIL)
    lines: list[str] = []
    results, md, js = run_cases(discover_cases(folder), tmp_path / "report", quick=True,
                                cases_dir=folder, progress=lines.append)
    assert {r.name: r.status for r in results} == {
        "known_gap": "xfail", "too-strict": "fail", "trapezoid": "pass"}
    assert any("trapezoid: PASS" in line for line in lines)
    report = json.loads(js.read_text())
    assert report["summary"] == {"pass": 1, "fail": 1, "xfail": 1, "xpass": 0, "error": 0,
                                 "total": 3}
    trap = next(c for c in report["cases"] if c["name"] == "trapezoid")
    assert trap["figures"] == ["trapezoid/curve.png"]
    assert (tmp_path / "report" / "trapezoid" / "curve.png").stat().st_size > 0
    assert trap["metrics"][0]["reason"] == "h^2/6 with h = 0.1"
    assert trap["data"] == {"n": 11}
    text = md.read_text()
    assert "![trapezoid](trapezoid/curve.png)" in text
    assert "measured 7 % against the 5 % target" in text
    assert "| too-strict | FAIL | 0/1 |" in text


def test_report_rebuilt_from_its_json_is_the_same(tmp_path):
    """CaseResult.from_dict inverts to_dict: a report rebuilt from report.json (as
    docs/update_verification_report.py does when only some cases are rerun) says the same."""
    from riverice.verify.report import write_report

    folder = write_cases(tmp_path / "verification", good=GOOD, failing=FAILING, xf=XFAIL)
    cases = discover_cases(folder)
    results, md, js = run_cases(cases, tmp_path / "report", quick=True, cases_dir=folder)
    stored = json.loads(js.read_text())
    rebuilt = [CaseResult.from_dict(c, base=tmp_path / "report") for c in stored["cases"]]
    assert [r.status for r in rebuilt] == [r.status for r in results]
    md2, js2 = write_report(rebuilt, tmp_path / "report", quick=True, cases_dir=folder,
                            descriptions={c.name: c.description for c in cases})
    again = json.loads(js2.read_text())
    for key in ("summary", "cases"):
        assert again[key] == stored[key], key
    assert md2.read_text() == md.read_text()


def test_cli_verify_exit_status_and_list(tmp_path, capsys):
    folder = write_cases(tmp_path / "verification", good=GOOD, failing=FAILING, xf=XFAIL)
    out = tmp_path / "rep"
    assert main(["verify", "--cases-dir", str(folder), "--out", str(out), "--quick"]) == 1
    assert main(["verify", "trapezoid", "known_gap", "--cases-dir", str(folder),
                 "--out", str(out)]) == 0
    assert json.loads((out / "report.json").read_text())["summary"]["total"] == 2
    capsys.readouterr()
    assert main(["verify", "--list", "--cases-dir", str(folder)]) == 0
    listing = capsys.readouterr().out
    assert "known_gap  [expected failure]" in listing and "trapezoid:" in listing
    assert main(["verify", "nope", "--cases-dir", str(folder)]) == 1
    assert "unknown verification case 'nope'" in capsys.readouterr().err
    assert main(["verify", "--cases-dir", str(tmp_path / "absent")]) == 1


def test_repository_cases_are_found_and_free_drift_passes_quick(tmp_path):
    cases = discover_cases()  # the repository's verification/ folder
    assert "free_drift" in [c.name for c in cases]
    result = select_cases(cases, ["free_drift"])[0].run(tmp_path, quick=True)
    assert result.status == "pass", [(m.name, m.value, m.tolerance) for m in result.metrics]
    assert result.figures and result.figures[0].exists()


def test_error_norms_and_order():
    from riverice.verify import observed_order, relative_l2_error, relative_linf_error

    assert relative_l2_error([1.0, 2.0], [1.0, 2.0]) == 0.0
    assert relative_l2_error([2.0, 0.0], [1.0, 0.0]) == pytest.approx(1.0)
    assert relative_l2_error([1.0, 3.0], [1.0, 2.0], weights=[0.0, 1.0]) == pytest.approx(0.5)
    assert relative_linf_error([1.0, 2.5], [1.0, 2.0]) == pytest.approx(0.25)
    assert observed_order(0.4, 0.1) == pytest.approx(2.0)
    assert math.isnan(observed_order(0.4, 0.0))
    with pytest.raises(ValueError, match="shape"):
        relative_l2_error([1.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="zero"):
        relative_linf_error([1.0], [0.0])


def test_viscous_plastic_yield_case_passes(tmp_path):
    case = select_cases(discover_cases(), ["viscous_plastic_yield"])[0]
    result = case.run(tmp_path, quick=True)
    assert result.status == "pass", [(m.name, m.value) for m in result.metrics if not m.passed]
    frozen = result.data["frozen"]
    assert frozen["plastic"]["sigma_xx_over_P"] < -1.0 < frozen["paper"]["sigma_xx_over_P"]


def test_markdown_table_cells_escape_pipes(tmp_path):
    from riverice.verify import markdown_report

    r = CaseResult(name="c", metrics=[Metric("max |x|", 1.0, 2.0, "because |y| < 1")])
    text = markdown_report([r], tmp_path, quick=False)
    row = next(line for line in text.splitlines() if line.startswith("| max"))
    assert row.count(" | ") == 5  # six cells: the pipes in the text are escaped
    assert "max \\|x\\|" in row


def test_report_survives_non_finite_case_data(tmp_path):
    """A case's free-form data with NaN/inf (numpy or Python) must not lose the report."""
    import numpy as np

    from riverice.verify import CaseResult, Metric, write_report

    result = CaseResult(
        metrics=[Metric("error", 0.01, 0.05, "stated")],
        data={"run": {"max_speed": np.float64("nan"), "length": 821.8, "steps": np.int64(3)},
              "limit": float("inf")},
    )
    result.name = "nan_data"
    _, js = write_report([result], tmp_path)
    data = json.loads(js.read_text())
    case = data["cases"][0]
    assert case["data"]["run"] == {"max_speed": "nan", "length": 821.8, "steps": 3.0}
    assert case["data"]["limit"] == "inf"


def test_refine_reaches_only_the_cases_that_take_it(tmp_path, capsys):
    seen = {}

    def plain(out, quick):
        seen["plain"] = quick
        return CaseResult(metrics=[Metric("e", 0, 1, "r")])

    def refinable(out, quick, refine=False):
        seen["refinable"] = (quick, refine)
        return CaseResult(metrics=[Metric("e", 0, 1, "r")])

    a, b = Case("a", "d", plain), Case("b", "d", refinable)
    assert not a.offers_refinement and b.offers_refinement
    results, _, _ = run_cases([a, b], tmp_path / "rep", quick=True, refine=True)
    assert [r.status for r in results] == ["pass", "pass"]
    assert seen == {"plain": True, "refinable": (True, True)}
    b.run(tmp_path / "again")
    assert seen["refinable"] == (False, False)


def test_cli_verify_refine_says_when_no_selected_case_offers_it(tmp_path, capsys):
    folder = write_cases(tmp_path / "verification", good=GOOD)
    assert main(["verify", "--refine", "--cases-dir", str(folder),
                 "--out", str(tmp_path / "rep")]) == 0
    assert "none of the selected cases offers a refinement run" in capsys.readouterr().err
    assert main(["verify", "--list"]) == 0
    assert "fig3_static_jam  [--refine]" in capsys.readouterr().out
