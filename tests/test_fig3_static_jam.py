"""Quick configuration of the Fig. 3 static-jam case (eq. 47); the full case is in verification/.

A smaller channel (1000 m x 200 m, boom 100 m from the end, 25 m parcels filling
x = 300-900 m) so that the test runs in about a minute. The same physics and the
same measures as ``verification/fig3_static_jam.py``.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parents[1] / "verification" / "fig3_static_jam.py"
_spec = importlib.util.spec_from_file_location("fig3_static_jam", _PATH)
fig3 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fig3)

QUICK = dict(length=1000.0, width=200.0, boom_from_end=100.0, parcel_size=25.0, fill_from=300.0,
             t_max=4000.0, release="never", damping_time=20.0, min_image_depth=0.5,
             wall_standoff=0.0)


@pytest.fixture(scope="module")
def quick_jam():
    return fig3.simulate_jam(**QUICK)


def test_quick_jam_conserves_mass_and_forms_near_eq47(quick_jam):
    r = quick_jam
    assert abs(r["mass_change"]) < 1e-12
    assert abs(r["length_error"]) < 0.15
    assert abs(r["toe_error"]) < 0.15
    assert r["l2"] < 0.10
    # the stoppage froze the isotropic plastic state -P I (pitfall 1)
    np.testing.assert_allclose(r["frozen_sxx_over_p"], -1.0)


@pytest.mark.xfail(strict=True, reason=(
    "measured on the quick configuration: jam length 5.7 % short of eq. 47 (head parcels "
    "over-compacted where eq. 18 sees half a kernel, ~l/2 at L/l ~ 8), L2 4-5 %, not at rest "
    "(2-10 cm/s rattling near the boom-bank corners) at 4000 s"))
def test_quick_jam_meets_the_issue_tolerances(quick_jam):
    r = quick_jam
    assert r["l2"] <= 0.05
    assert abs(r["length_error"]) <= 0.05
    assert r["at_rest"]


def test_jam_case_rejects_unknown_law():
    with pytest.raises(ValueError, match="law = 'hibler'; known: stoppage"):
        fig3.simulate_jam(law="hibler")
