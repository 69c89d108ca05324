"""Study: do the stoppage's thresholds move the Fig. 3 jam (no bank friction)?

The Fig. 4 study (``verification/fig4_aspect_ratio.py``) found that the jam with bank
friction follows the rest state's dimensional thresholds: with every threshold times f,
its best-fitting eq. 48 coefficient rises with f, with no plateau. This script asks the
same of the Fig. 3 case (eq. 47, no bank friction, the isotropic rest state -P I): it runs
:data:`~verification.fig3_static_jam.QUICK` (192 parcels of 25 m, 8 across a 200 m
channel) with the critical speed (1 mm/s) and delta_c (1e-4 1/s) of eq. 50, the stop and
rest speeds (0.5 mm/s) and Delta_min (1e-7 1/s) times f, and the zig-zag damping time
(20 s) divided by f, for f = 0.25, 0.5, 1, 2 and 3, each until at rest or 16000 s, and
reports the errors against eq. 47; and the same on parcels of 50 m (4 across, 48 parcels)
for f = 0.5, 1 and 2. Writes ``fig3_thresholds.json`` (SI units; errors
dimensionless) into the output folder::

    PYTHONPATH=$PWD python verification/fig3_thresholds.py [--output DIR]

About 1.3 minutes of CPU time in all. Measured on 2026-12-18 (records in
docs/measured/fig3_thresholds.json): on 25 m parcels L2 2.0-2.3 % and the jam length within
0.13 % of eq. 47 at every f from 0.25 to 3, so the threshold dependence of Fig. 4 comes
with the bank friction and its rest shear, not with the stoppage as such. On 50 m parcels
(4 across) the jam is 10 % short at f = 1 and 2 alike (L2 4.6 %), and at f = 0.5 it is not
at rest at 16000 s (L2 6.7 %, 12 % short, measured while it still creeps).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from verification import fig3_static_jam as f3  # noqa: E402
from verification import fig4_bank_friction as f4  # noqa: E402

FACTORS = (0.25, 0.5, 1.0, 2.0, 3.0)
"""The threshold factors f of the study (1: the case's thresholds)."""

COARSE_SIZE = 50.0
"""Parcel size of the coarse runs, m: 4 across the channel, 48 parcels (the paper's size)."""

COARSE_FACTORS = (0.5, 1.0, 2.0)
"""The factors run on the coarse parcels."""

KEPT = ("l2", "linf", "length_error", "toe_error", "at_rest", "max_speed", "sim_time",
        "steps", "length_sim", "length_theory")


def config(factor: float, parcel_size: float | None = None) -> dict:
    """:func:`~verification.fig3_static_jam.simulate_jam` arguments for factor f (SI);
    ``parcel_size`` in m (default: QUICK's 25 m). The thresholds are the Fig. 4 case's
    (:func:`~verification.fig4_bank_friction.thresholds_times`, the same values as Fig. 3's
    defaults); ``simulate_jam`` takes the stop speed with the law's options."""
    thresholds = f4.thresholds_times(factor)
    law = dict(thresholds.pop("law_options"), stop_speed=thresholds.pop("stop_speed"))
    size = dict(parcel_size=parcel_size) if parcel_size is not None else {}
    return dict(f3.QUICK, **size, t_max=16000.0, **thresholds, law_options=law)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("fig3_thresholds_out"),
                        help="output folder (default: %(default)s)")
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    records = []
    print(f"{'l (m)':>5} {'f':>5} {'L2':>7} {'Linf':>7} {'length':>8} {'toe':>7} "
          f"{'at rest':>8} {'t (s)':>7} {'CPU (s)':>8}")
    runs = [(f, None) for f in FACTORS] + [(f, COARSE_SIZE) for f in COARSE_FACTORS]
    for factor, size in runs:
        cfg = config(factor, size)
        c0 = time.process_time()
        r = f3.simulate_jam(**cfg)
        rec = {k: float(r[k]) for k in KEPT}
        rec.update(factor=factor, parcel_size=cfg["parcel_size"], n_parcels=float(r["n_parcels"]),
                   cpu_time=time.process_time() - c0)
        records.append(rec)
        print(f"{cfg['parcel_size']:5.0f} {factor:5.2f} {100 * rec['l2']:6.2f}% "
              f"{100 * rec['linf']:6.2f}% "
              f"{100 * rec['length_error']:+7.2f}% {100 * rec['toe_error']:+6.2f}% "
              f"{bool(rec['at_rest'])!s:>8} {rec['sim_time']:7.0f} {rec['cpu_time']:8.1f}",
              flush=True)
    path = args.output / "fig3_thresholds.json"
    path.write_text(json.dumps({"units": "SI; errors dimensionless", "case": "fig3 QUICK",
                                "runs": records}, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
