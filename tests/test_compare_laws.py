"""The jam measures of the laws gallery (verification/compare_laws.py) on a known profile."""

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from riverice import analytic
from riverice.parcels import Parcels

_PATH = Path(__file__).resolve().parents[1] / "verification" / "compare_laws.py"
_spec = importlib.util.spec_from_file_location("compare_laws", _PATH)
laws = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(laws)


def jam_on_eq47(head: float, length: float) -> SimpleNamespace:
    """Rows of parcels from ``head`` to the boom with the eq. 47 thickness, sigma_xx = -P."""
    j = laws.JAM
    dx = j["size"] / 2
    xs = head + dx / 2 + dx * np.arange(int(round(length / dx)))
    ys = (np.arange(round(j["width"] / j["size"])) + 0.5) * j["size"]
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pos = np.column_stack([gx.ravel(), gy.ravel()])
    t = analytic.jam_thickness_eq47(pos[:, 0] - head, t_io=j["t_io"], v_water=j["current"],
                                    c_w=j["c_w"])
    p = Parcels.from_arrays(pos, np.ones(len(pos)), j["size"], t, 0.6)
    p.pressure = np.full(p.n, 400.0)
    p.sxx = -p.pressure.copy()
    return SimpleNamespace(parcels=p)


def test_a_jam_on_eq47_measures_zero_error_and_its_own_length():
    head = laws.JAM["boom_x"] - 200.0
    out = laws.measure_jam(jam_on_eq47(head, 200.0))
    assert out["head"] == pytest.approx(head)  # the two-row head estimate is exact here
    assert out["length"] == pytest.approx(200.0)
    assert out["l2_eq47"] < 1e-12
    assert out["l2_half"] > 0.1  # the -P/2 balance is a different profile
    assert out["length_eq47"] == pytest.approx(
        analytic.jam_length_eq47(0.6 * 0.2 * 600.0, t_io=0.2, v_water=0.6, c_w=0.02)[0])
    assert out["length_error"] == pytest.approx(200.0 / out["length_eq47"] - 1.0)
    assert out["sxx_over_p"] == pytest.approx(-1.0)


def test_the_jam_compares_the_four_laws_the_issue_names():
    names = list(laws.jam_laws())
    assert len(names) == 4
    assert any("stoppage" in n for n in names) and any("no stoppage" in n for n in names)
    assert any("linear viscous" in n for n in names) and any("EVP" in n for n in names)
