"""Coarse, fast versions of the hydrodynamic verification cases (verification/hydro_*.py).

The full cases (three or more levels, the finest at the ANUGA thresholds, plots) run in
the verification runner; here the same functions run on their coarse levels, checking
the error levels those give and the observed order between two levels.
"""

import numpy as np
import pytest

from verification import hydro_backwater, hydro_bump, hydro_dam_break, hydro_seepage, hydro_seiche
from verification._hydro_common import observed_orders, relative_norms


def test_lake_at_rest_quick():
    # quick variant: 1000 steps (the full case runs 1e4)
    r = hydro_bump.run_lake_at_rest(steps=1000, n_along=25)
    assert r["eta_max_error"] < 1e-12 and r["q_max"] < 1e-12 and abs(r["mass_error"]) < 1e-13


def test_subcritical_bump_coarse():
    model, steady, ref = hydro_bump.run_subcritical_level(25, tol=1e-6)
    assert steady.converged
    err = relative_norms(model.depth - ref, ref, model.mesh.nodal_area)
    assert err["L1"] < 2e-3  # measured 9e-4 at 25 cells (2.6e-4 at 50, 2.4e-5 at 200)
    q = model.discharge[:, 0]
    assert relative_norms(q - 4.42, np.full_like(q, 4.42), model.mesh.nodal_area)["L1"] < 2e-3


@pytest.mark.parametrize("ice", [False, True], ids=["open", "ice-cover"])
def test_backwater_converges_at_second_order(ice):
    errs, hs = [], []
    for n in (25, 50):
        model, steady, ref = hydro_backwater.run_level(n, ice, tol=1e-7)
        assert steady.converged
        errs.append(relative_norms(model.depth - ref, ref, model.mesh.nodal_area)["L1"])
        hs.append(5000.0 / n)
    assert errs[-1] < 1e-3  # ANUGA threshold is 1 %
    assert observed_orders(hs, errs)[0] > 1.7


def test_dam_break_l1_decreases():
    errs = []
    for n in (200, 400):
        model = hydro_dam_break.run_level(n)
        h, q = hydro_dam_break.stoker(model.mesh.nodes[:, 0], model.time)
        errs.append(relative_norms(model.depth - h, h, model.mesh.nodal_area)["L1"])
        assert abs(model.mass_error()) < 1e-13
    assert errs[1] < 0.01 and errs[1] < 0.6 * errs[0]


def test_seiche_period_and_damping():
    coarse, fine = hydro_seiche.run_level(20, periods=3), hydro_seiche.run_level(40, periods=3)
    e1 = abs(coarse["period"] / hydro_seiche.PERIOD - 1)
    e2 = abs(fine["period"] / hydro_seiche.PERIOD - 1)
    assert e2 < 2e-3 and np.log2(e1 / e2) > 1.7
    assert abs(fine["loss_per_period"]) < 1e-3  # RAW damping: below 1e-3 per period
    assert abs(fine["model"].mass_error()) < 1e-13


def test_seepage_through_grounded_ice_short_reach():
    errs = []
    for n in (5, 10):
        model, steady, ref = hydro_seepage.run_level(n, tol=1e-6, length=250.0)
        assert steady.converged
        errs.append(relative_norms(model.depth - ref, ref, model.mesh.nodal_area)["L1"])
        q = model.total_discharge()[:, 0]
        interior = (model.mesh.nodes[:, 0] > 0) & (model.mesh.nodes[:, 0] < 250.0)
        assert np.allclose(q[interior], hydro_seepage.UNIT_Q, rtol=0.05)
    assert errs[1] < 1e-3 and errs[1] < errs[0]


def test_shared_level_result_and_pass_criterion():
    from riverice.hydro.fem import FiniteElementShallowWater
    from riverice.hydro.generators import rectangle_mesh
    from verification._hydro_common import LevelResult, level_result, meets_thresholds

    mesh = rectangle_mesh(100.0, 10.0, 10, 2, closed=True)
    x = mesh.nodes[:, 0]
    model = FiniteElementShallowWater(mesh, 2.0 + 1e-3 * x / 100.0)
    ref = np.full(mesh.n_nodes, 2.0)
    q, q_ref = 0.1 + 0.0 * x, np.full_like(x, 0.11)
    lv = level_result(model, 10.0, ref, q, q_ref, 1e-9, extra={"converged": True})
    assert lv.depth == relative_norms(model.depth - ref, ref, mesh.nodal_area)
    assert lv.discharge["L1"] == pytest.approx(0.01 / 0.11, rel=1e-12)
    assert (lv.h, lv.nodes, lv.steps, lv.mass_error) == (10.0, mesh.n_nodes, 0, 1e-9)
    scaled = level_result(model, 10.0, ref, q, q_ref, 0.0, scales=(2 * ref, 2 * q_ref))
    assert scaled.discharge["L1"] == pytest.approx(0.5 * lv.discharge["L1"], rel=1e-12)

    def level(depth_l1, q_l1, converged=True):
        return LevelResult(1.0, 3, 1, {"L1": depth_l1}, {"L1": q_l1}, 0.0, {"converged": converged})

    assert meets_thresholds([level(0.5, 0.5, False), level(0.01, 0.02)]) is False  # not steady
    assert meets_thresholds([level(0.5, 0.5, False), level(0.01, 0.02)], steady=False)
    assert meets_thresholds([level(0.01, 0.02)])
    assert not meets_thresholds([level(0.0101, 0.001)])
    assert not meets_thresholds([level(0.001, 0.0201)])
