"""The shear-strength study of the Fig. 4 jam (verification/fig4_shear_strength.py)."""

from __future__ import annotations

import inspect
import json

import numpy as np
import pytest

from verification import fig4_bank_friction as f4
from verification import fig4_shear_strength as study


def test_runs_are_the_quick_case_with_their_changes():
    assert study.run_config("paper") == {**f4.QUICK, **f4.CASE_METHOD}
    other = study.run_config("other")
    assert other["current"] == 0.8 and other["friction_angle_deg"] == 40.0
    assert other["courant"] == f4.CASE_METHOD["courant"]
    halved = study.run_config("paper-thresholds-x0.5")
    assert halved["damping_time"] == 2 * f4.CASE_METHOD["damping_time"]
    assert halved["law_options"]["critical_strain_rate"] == pytest.approx(5e-5)
    assert study.ellipse_ratio(study.run_config("paper")) == 2.0
    assert study.ellipse_ratio(study.run_config("paper-e1.5")) == 1.5
    assert study.run_config("paper-delta-min-1e-6")["delta_min"] == 1e-6
    assert study.run_config("paper-delta-min-1e-8")["delta_min"] == 1e-8
    case = inspect.signature(f4.simulate_bank_jam).parameters["delta_min"].default
    assert study.run_config("paper").get("delta_min", case) == case == 1e-7  # between them
    with pytest.raises(ValueError, match="'paper-x'.*allowed"):
        study.run_config("paper-x")


def test_rows_count_parcel_sizes_from_the_nearest_bank():
    y = np.array([0.1, 24.9, 25.0, 60.0, 75.0, 125.1, 149.9, -1.0])
    np.testing.assert_array_equal(study.bank_rows(y, 150.0, 25.0), [0, 0, 1, 2, 3, 0, 0, 0])


def test_shear_over_strength_and_the_recorder_counts_by_row_and_state():
    from riverice.simulation import lattice_parcels

    p = lattice_parcels(0.0, 100.0, 0.0, 150.0, 25.0, 0.2, 0.6)  # 4 x 6 parcels
    p.pressure[:] = 1000.0
    p.sxy[:] = 200.0  # 0.2 P, below the cap 0.25 of e = 2
    p.sxy[0] = -260.0  # beyond it (a held parcel can be)
    p.critical[:] = False
    p.critical[0] = True
    p.velocity[:] = 0.0
    p.velocity[1] = (0.5, 0.0)  # drifting: not in the jam
    ratio = study.shear_over_strength(p)
    assert ratio[0] == pytest.approx(0.26) and ratio[2] == pytest.approx(0.2)

    class Sim:
        parcels, time, boundary = p, 150.0, None

    rec = study.ShearRecorder(150.0, 25.0, 0.6, 2.0, interval=100.0)
    rec(Sim)
    assert len(rec.records) == 1
    r = rec.records[0]
    assert r["jam"] == p.n - 1
    rows = study.bank_rows(p.position[:, 1], 150.0, 25.0)
    in_jam = np.ones(p.n, bool)
    in_jam[1] = False
    assert r["row0"]["plain"] + r["row0"]["held"] == np.sum(in_jam & (rows == 0))
    assert r["row0"]["held"] == (1 if rows[0] == 0 else 0)
    assert r["row0"]["plain_at_cap"] == 0.0
    if rows[0] == 0:
        assert r["row0"]["held_beyond_cap"] == 1.0
    assert np.isnan(r["row0"]["friction_over_strength"])  # no boundary forces yet
    assert np.isnan(r["row0"]["capacity_over_strength"])
    assert np.isnan(r["loads"]["hold"])  # no step taken: no step forces
    Sim.time = 160.0
    rec(Sim)
    assert len(rec.records) == 1  # the next record is due at 200 s
    assert rec.last["time"] == 160.0  # but the last step's state is kept, for the end
    Sim.time = 200.0
    rec(Sim)
    assert len(rec.records) == 2
    with pytest.raises(ValueError, match="interval"):
        study.ShearRecorder(150.0, 25.0, 0.6, 2.0, interval=0.0)


def test_section_strengths_weigh_parcels_by_area_over_the_wall_rows_stretch():
    from riverice.boundaries.friction import contact_length
    from riverice.constants import RHO_ICE
    from riverice.simulation import lattice_parcels

    p = lattice_parcels(0.0, 100.0, 0.0, 150.0, 25.0, 0.2, 0.6)  # 4 x 6 parcels of 25 m
    rows = study.bank_rows(p.position[:, 1], 150.0, 25.0)
    wall = rows == 0
    p.thickness[:] = 0.2
    p.thickness[wall] = 0.4  # thicker at the banks, same mass: half the area there
    p.pressure[:] = 1000.0 * p.thickness  # P proportional to t
    p.sxx[:] = -0.5 * p.pressure
    jam = np.ones(p.n, bool)
    jam[p.position[:, 0] > 80.0] = False  # the last column is not in the jam
    sec = study.section_strengths(p, jam, wall)
    area = p.mass / (RHO_ICE * p.concentration * p.thickness)
    body = jam
    pnt = p.pressure * p.concentration * p.thickness
    expected = np.mean(pnt[wall & jam]) / (np.sum(pnt[body] * area[body]) / np.sum(area[body]))
    assert sec["wall_over_section"] == pytest.approx(expected)
    # by hand: P N t is 4x larger on the wall row, which covers a third of the parcels
    # and (at twice the thickness, same mass) half their area each: weights 1/2 and 1
    assert sec["wall_over_section"] == pytest.approx(4.0 / ((4.0 * 0.5 * 2 + 1.0 * 4) / 5.0))
    assert sec["longitudinal_over_strength"] == pytest.approx(0.5)
    assert sec["thickness_wall_over_section"] == pytest.approx(0.4 / ((0.4 * 1 + 0.2 * 4) / 5))
    none = study.section_strengths(p, jam, np.zeros(p.n, bool))
    assert all(np.isnan(v) for v in none.values())
    # eq. 48's bank term: a uniform bank shear tau (N/m, each bank) over a stretch of
    # length L against a width-averaged force F (N/m) gives mu = tau / F
    friction = np.zeros((p.n, 2))
    tau = 30.0
    friction[wall, 0] = -tau * contact_length(p)[wall]  # the parcel's share of the bank
    mu = study.balance_coefficient(p, friction, jam, wall, 150.0)
    body = jam
    force_per_width = np.sum((-p.sxx * p.concentration * p.thickness * area)[body]) / 150.0
    length = 0.5 * np.sum(contact_length(p)[wall & jam])  # one bank's length in the stretch
    assert mu == pytest.approx(tau * length / force_per_width)
    assert np.isnan(study.balance_coefficient(p, None, jam, wall, 150.0))


def _record(t, critical, wall_ratio, wall=1):
    row = dict(plain=wall, held=0, plain_ratio=wall_ratio, held_ratio=float("nan"),
               plain_at_cap=0.0, held_beyond_cap=float("nan"))
    return dict(time=t, jam=10, critical=critical,
                row0=dict(row, friction_over_strength=0.3, capacity_over_strength=0.5),
                row1=dict(row), row2=dict(row), interior=dict(row),
                section=dict(wall_over_section=1.5, thickness_wall_over_section=1.2,
                             longitudinal_over_strength=0.9, mu_balance=0.25),
                loads=dict(drag=1e6, bank=0.3, boom=0.5, hold=0.2))


def test_forming_medians_keep_only_the_forming_records(tmp_path):
    records = [_record(100.0, 0.0, 0.9), _record(200.0, 0.2, 0.1), _record(300.0, 0.5, 0.2),
               _record(400.0, 0.9, 0.3), _record(500.0, 1.0, 0.9), _record(600.0, 0.5, 0.9, 0)]
    m = study.forming_medians(records)
    assert m["records"] == 3
    assert m["row0"]["plain_ratio"] == pytest.approx(0.2)
    assert m["row0"]["friction_over_strength"] == pytest.approx(0.3)
    assert m["row0"]["capacity_over_strength"] == pytest.approx(0.5)
    assert np.isnan(m["row0"]["held_ratio"])
    assert m["section"]["wall_over_section"] == pytest.approx(1.5)
    assert m["section"]["mu_balance"] == pytest.approx(0.25)
    assert m["loads"] == pytest.approx(dict(bank=0.3, boom=0.5, hold=0.2))
    run = dict(name="paper", cap=0.25, l2=0.043, mu_fit=0.27, at_rest=1.0,
               records=records)
    path = study.plot([run, dict(run, name="other", at_rest=0.0)], tmp_path / "shear.png", 0.29)
    assert path.stat().st_size > 10_000
    json.dumps(m)


@pytest.mark.parametrize("argv, what", [(["--runs", "paper,nope"], "--runs"),
                                        (["--runs", ""], "--runs"),
                                        (["--interval", "0"], "--interval")])
def test_bad_command_lines_are_refused(argv, what, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        study.main(["--output", str(tmp_path)] + argv)
    assert exc.value.code == 2
    assert what in capsys.readouterr().err


def test_committed_loads_close_while_the_jam_forms():
    """Banks + boom + hold account for the drag while the jam forms (the rest is its
    deceleration): a check of :func:`load_shares`' bookkeeping on the committed runs."""
    from pathlib import Path

    record = json.loads((Path(__file__).resolve().parents[1] / "docs" / "measured"
                         / "fig4_shear_strength.json").read_text())
    for run in record["runs"]:
        loads = run["forming"]["loads"]
        assert sum(loads.values()) == pytest.approx(1.0, abs=0.05), run["name"]
        assert run["end"]["loads"]["bank"] == pytest.approx(run["bank_share_end"], rel=1e-9)
