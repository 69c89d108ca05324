"""The Fig. 4 aspect-ratio study: its similarity argument and its kept-run bookkeeping."""

from __future__ import annotations

import inspect
import json
import math

import pytest

from riverice import analytic
from riverice.laws import ViscousPlasticLaw
from verification import fig4_aspect_ratio as study
from verification import fig4_bank_friction as f4


def _eq48(cfg: dict) -> tuple[float, float]:
    """Jam length over width and t_eq of eqs. 48-49 for a study configuration."""
    eq = dict(width=cfg["width"], v_water=cfg["current"], c_w=cfg["c_w"],
              concentration=cfg["max_concentration"],
              friction_angle_deg=cfg["friction_angle_deg"])
    ice = cfg["concentration"] * cfg["t_io"] * (cfg["length"] - cfg["boom_from_end"]
                                                 - cfg["fill_from"])
    length, _ = analytic.jam_length_eq48(ice, **eq)
    return length / cfg["width"], analytic.equilibrium_thickness_eq49(**eq)


@pytest.mark.parametrize("pair", [("paper", "v08_similar"), ("v06_short", "v08")])
def test_similar_pairs_have_the_same_eq48_jam_in_units_of_b_and_t_eq(pair):
    a, b = (study.config(n) for n in pair)
    (ra, ta), (rb, tb) = _eq48(a), _eq48(b)
    assert a["current"] != b["current"]
    assert rb == pytest.approx(ra, rel=1e-4)  # t_io rounded to five digits
    assert tb / ta == pytest.approx(b["current"] / a["current"], rel=1e-12)
    assert b["t_io"] / b["current"] == pytest.approx(a["t_io"] / a["current"], rel=1e-4)


def test_the_longer_and_shorter_runs_span_the_aspect_ratios_they_claim():
    ratio = {n: _eq48(study.config(n))[0] for n in study.RUNS}
    assert ratio["v08"] < ratio["paper"] < ratio["v08_long"]
    assert ratio["other"] < ratio["phi40"] < ratio["other_long"]
    assert ratio["other_long"] == pytest.approx(ratio["paper"], rel=0.03)


def test_every_configuration_is_accepted_by_the_case_and_the_law():
    params = inspect.signature(f4.simulate_bank_jam).parameters
    law = inspect.signature(ViscousPlasticLaw).parameters
    for name in study.RUNS:
        cfg = study.config(name)
        assert set(cfg) <= set(params), name
        assert set(cfg.get("law_options", {})) <= set(law), name
        assert cfg["kernel_truncation"] == f4.CASE_METHOD["kernel_truncation"]
    thr = study.config("v08_similar_thresholds")
    assert thr["damping_time"] == pytest.approx(f4.CASE_METHOD["damping_time"] / study.SCALE)
    assert thr["stop_speed"] == pytest.approx(5e-4 * study.SCALE, rel=1e-4)
    assert study.scaled(0.2) == 0.26667 and math.isclose(study.scaled(20.0, -1), 15.0)


def test_kept_runs_are_reused_and_summarised(tmp_path, monkeypatch):
    def refuse(**kwargs):
        raise AssertionError("a kept run must not be simulated again")

    monkeypatch.setattr(f4, "simulate_bank_jam", refuse)
    runs = tmp_path / "runs"
    runs.mkdir()
    for k, name in enumerate(("paper", "v08")):
        rec = {key: 0.01 * (k + 1) for key in study.KEPT}
        rec.update(name=name, label=study.RUNS[name][0], cpu_time=1.0, aspect_ratio=2.0 + k,
                   aspect_ratio_eq48=2.1 + k, mu_fit=0.27 - 0.05 * k,
                   along=dict(d_over_b=[0.1, 0.5], error=[0.01, 0.02]), config={})
        (runs / f"{name}.json").write_text(json.dumps(rec))
    assert study.main(["--output", str(tmp_path), "--only", "v08", "paper"]) == 0
    summary = json.loads((tmp_path / "fig4_aspect_ratio.json").read_text())
    assert sorted(r["name"] for r in summary["runs"]) == ["paper", "v08"]
    assert (tmp_path / "fig4_aspect_ratio.png").stat().st_size > 10_000
    assert (tmp_path / "fig4_thresholds.png").stat().st_size > 10_000


def test_an_unknown_configuration_is_refused_by_name(capsys):
    with pytest.raises(SystemExit):
        study.main(["--only", "faster"])
    assert "faster" in capsys.readouterr().err


@pytest.mark.parametrize("phi", [30.0, 40.0, 46.0])
def test_the_ellipse_through_the_rest_state_holds_it_on_the_yield_curve(phi):
    """-P along the drag and -K P across (K = 1 - sin phi) lie on Hibler's ellipse of
    axis ratio e(phi): residual 0; the paper's e = 2 leaves the state outside it."""
    import numpy as np

    from riverice.laws.tensors import yield_ellipse_residual

    e = study.ellipse_through_rest_state(phi)
    k = 1.0 - math.sin(math.radians(phi))
    p = np.array([1.0e4])
    on = yield_ellipse_residual(-p, -k * p, np.zeros(1), p, e=e)
    assert on[0] == pytest.approx(0.0, abs=1e-12)
    assert yield_ellipse_residual(-p, -k * p, np.zeros(1), p, e=2.0)[0] > 0


def test_the_rest_state_ellipse_runs_use_that_ellipse_for_their_friction_angle():
    for name in ("paper_e_rest", "other_e_rest"):
        cfg = study.config(name)
        e = study.ellipse_through_rest_state(cfg["friction_angle_deg"])
        assert cfg["law_options"]["e"] == pytest.approx(e, abs=5e-4), name


def test_importing_the_study_leaves_the_boundary_family_as_it_was():
    """Its diagnostic treatment is registered only for the run that uses it."""
    from riverice.boundaries import BOUNDARIES

    assert study.FRICTIONLESS_BOOM not in BOUNDARIES
    assert study.config("other_no_boom_friction")["boundary"] == study.FRICTIONLESS_BOOM


def test_each_run_is_placed_in_its_threshold_sweep():
    """Every threshold x f (the damping time / f), the damping alone, some thresholds, or
    none (Delta_min alone is the rest viscosity's diagnostic, not a sweep)."""
    assert study.sweep_kind(study.config("other")) is None
    assert study.sweep_kind(study.config("other_dmin_1e-8")) is None
    kind, factor = study.sweep_kind(study.config("other_thresholds_x2"))
    assert kind == "all" and factor == pytest.approx(2.0)
    assert study.sweep_kind(study.config("paper_thresholds_up"))[1] == pytest.approx(4 / 3,
                                                                                  rel=1e-4)
    assert study.sweep_kind(study.config("other_no_damping")) == ("damping", 0.0)
    assert study.sweep_kind(study.config("other_damping_40")) == ("damping", 0.5)
    assert study.sweep_kind(study.config("other_speeds_scaled"))[0] == "partial"
    ratios = study.threshold_ratios(study.config("v06_short_thresholds_x0.5"))
    assert all(r == pytest.approx(0.5) for r in ratios.values())
    # Delta_min x 0.25 is a diagnostic alone, and part of the method's sweep with the others
    assert study.is_diagnostic(study.config("other_dmin_1e-8"))
    assert not study.is_diagnostic(study.config("paper_thresholds_x0.25"))


def test_a_sweep_is_paired_with_its_problem_at_the_case_thresholds():
    keys = {n: study.problem_key(study.config(n)) for n in study.RUNS}
    assert keys["other"] == keys["other_thresholds_x3"] == keys["other_no_damping"]
    assert keys["other"] != keys["paper"] != keys["v06_short"]
    assert keys["other"] != keys["other_e15"]  # the ellipse is part of the problem posed

    def record(name: str, mu: float) -> dict:
        return dict(name=name, label=study.RUNS[name][0], config=study.config(name),
                    mu_fit=mu, l2=0.05)

    curves = study.threshold_curves([record("other", 0.23), record("other_thresholds_x2", 0.35),
                                     record("other_thresholds_x0.5", 0.22),
                                     record("other_no_damping", 0.22)])
    label = study.RUNS["other"][0]
    assert [(f, r["mu_fit"]) for f, r in curves[("all", label)]] == [
        (0.5, 0.22), (1.0, 0.23), (2.0, 0.35)]
    assert [f for f, _ in curves[("damping", label)]] == [0.0, 1.0]
