"""Study: what sets the bank coefficient of the SPH jam in the Fig. 4 case.

The ``fig4_bank_friction`` case's other set (V 0.8 m/s, phi 40 deg) comes out short and
thick against eq. 48 (best-fitting bank coefficient mu 0.19 against mu_1 0.30), and a run
with the faster current alone gave mu 0.22. This script separates the current from the
shape of the jam. It runs the case's quick geometry (150 m wide, 288 parcels of 25 m, with
:data:`~verification.fig4_bank_friction.CASE_METHOD`, each run to rest) for:

* the paper set, and the faster current V = 0.8 m/s alone;
* V = 0.8 m/s with the ice supply scaled so that the problem is *similar* to the paper set:
  with P proportional to t (eq. 7 at N = N_max) and the drag to V^2, eq. 48's profile in
  units of t_eq and of B is the same when t_io / V is, so t_io = 0.2 x 0.8 / 0.6 m. Then
  only the dimensional thresholds (the stop speed 0.5 mm/s, the critical stoppage's 1 mm/s
  and 1e-4 1/s, Delta_min 1e-7 1/s, the zig-zag damping time) and the ice's inertia are
  not scaled; a second run scales the thresholds too (x 0.8 / 0.6; the time 1 / that);
* the converse: the paper's current with t_io = 0.15 m (similar to V 0.8, t_io 0.2);
* longer jams (more ice: t_io 0.35 m at V 0.8; t_io 0.3 m with the other set's V and phi);
* the friction angle alone (phi 40 deg, tan(phi_B) = tan 40 deg), and the other set;
* the resolution: V 0.8 with parcels of 18.75 m (8 across the channel instead of 6), and
  the paper set with parcels of 18.75 and 37.5 m (4 across), at the case's thresholds,
  with them scaled to keep delta_c l fixed and with them halved;
* the dimensional thresholds: the other set and V 0.8 with every threshold scaled with
  the current, and the other set with the stoppage speeds, the damping time or the
  critical strain rate alone scaled;
* the threshold sweep: the paper set, the other set and V 0.6 with t_io 0.15 m with every
  threshold (the stop, rest and critical speeds, delta_c, Delta_min) x 0.25, 0.5, 4/3, 2, 3
  and the damping time divided by the same factor, and with the zig-zag damping alone
  off (the paper's method), at 40 s or at 15 s; and the V 0.8 runs (t_io 0.35 m, 18.75 m
  parcels, the other set with t_io 0.3 m) with thresholds x 4/3 (:func:`sweep_kind`;
  their own figure, ``fig4_thresholds.png``, and table);
* the rest state's viscosity: the other set with Delta_min 1e-8 and 1e-6 1/s (the rest
  shear's viscosity P / (2 e^2 Delta_min) ten times higher and lower than the case's);
* the boom's friction: the other set with the bank friction on the banks only
  (:class:`FrictionlessBoomImages`; eq. 48's boom only holds the jam);
* the ice's own shear strength: the paper set and the other set with the yield ellipse's
  axis ratio e = 1.5 or 2.5 instead of the paper's 2 (eq. 6: a shear strength of P / 3
  or P / 5 instead of P / 4; diagnostics, not the paper's method), and with the ellipse
  that passes through the rest state (-P along the drag, -K P across, K = 1 - sin phi):
  ``K^2 + e^2 sin^2 phi = 1``, i.e. e = sqrt((2 - sin phi) / sin phi), 1.334 for phi 46
  deg and 1.453 for 40 deg (:func:`ellipse_through_rest_state`).

The committed records (``docs/measured/fig4_aspect_ratio.*``, ``fig4_thresholds.png``)
were measured on 2026-12-17 and 18 with the stopped wall parcels held across the bank
(``LeapfrogImplicit(hold_stopped_at_walls=True)``, the default; 200 CPU minutes for the 55
runs on a quiet machine, a few of them at a load of 2-3). The
records measured before that change are in the repository's history (commit 13b00ae): the
hold moved single runs by up to 1.5 points of L2 either way and left the fall of mu_fit
with L/B. The docs build its tables from the records (docs/verification.rst).

For each it reports the jam's aspect ratio L/B (jam length over channel width), the errors
against eq. 48, the best-fitting eq. 48 coefficient mu_fit, the share of the banks'
Coulomb capacity the friction uses at rest, and the share of the water drag on the ice
that the bank friction carries while the jam forms and at the end, against eq. 48's share
for a jam of that L/B (:func:`~verification.fig4_bank_friction.eq48_bank_share`).
Writes ``fig4_aspect_ratio.json``, ``fig4_aspect_ratio.png`` (mu_fit, L2 and the bank
share against L/B; the thickness error along the jam; the runs at the case's thresholds)
and ``fig4_thresholds.png`` (mu_fit and L2 against the threshold factor and the damping
rate) into the output folder; each run
is kept as it finishes (``runs/NAME.json``) and is not repeated when the script is run
again, so an interrupted study resumes::

    PYTHONPATH=$PWD python verification/fig4_aspect_ratio.py [--output DIR] [--only NAME ...]

About 1-8 minutes of CPU time per run on a quiet machine (55 runs; up to 11 for
Delta_min 1e-6 and for the 18.75 m parcels with halved thresholds). The
measured outcome is in the ``fig4_bank_friction`` case's docstring and in
docs/verification.rst.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from riverice.boundaries import BOUNDARIES  # noqa: E402
from riverice.boundaries.images import ImageBoundary  # noqa: E402
from riverice.plotting import save_figure  # noqa: E402
from verification import fig4_bank_friction as f4  # noqa: E402

SCALE = 0.8 / 0.6
"""The velocity ratio of the similar pair (the faster current over the paper's)."""


def scaled(value: float, power: int = 1) -> float:
    """``value * SCALE**power`` to five significant digits (the values the study ran)."""
    return float(f"{value * SCALE**power:.5g}")


THRESHOLDS_SCALED = f4.thresholds_times(SCALE)
"""Every dimensional threshold of the rest state scaled with the current (SI units)."""


THRESHOLD_FACTORS = (0.25, 0.5, 2.0, 3.0)
"""The factors of the threshold sweep (with 1 and 4/3, which other runs give)."""

PHI40 = dict(friction_angle_deg=40.0, bank_friction=f4.QUICK_OTHER["bank_friction"])


FRICTIONLESS_BOOM = "images-frictionless-boom"
"""Registry name of :class:`FrictionlessBoomImages`, registered only for a run that uses it
(:func:`run_one`), so that importing the study leaves the boundary family as it was."""


class FrictionlessBoomImages(ImageBoundary):
    """The method of images with the bank friction on the banks only, not on the boom.

    A diagnostic of the study (eq. 48 is one-dimensional: its boom only holds the jam),
    not a treatment for use. The Fig. 4 case's :class:`ImageBoundary` puts tan(phi_B) on
    every wall; this one drops the contacts on walls across the channel (tangent along y,
    the boom of the straight channel) from the stick-slip contacts, removes their explicit
    friction (N), and leaves parcels pressing on the boom alone to the stoppage's hold.
    """

    def forces(self, parcels, walls, internal_force, other_force, dt=None) -> np.ndarray:
        """:meth:`ImageBoundary.forces` without the boom's friction, (n, 2), N."""
        total = super().forces(parcels, walls, internal_force, other_force, dt)
        kept = []
        for parcel, tangent, capacity, friction in self.last_contacts:
            across = np.abs(tangent[:, 0]) < 1e-6  # a wall across the channel
            total[parcel[across]] -= friction[across]
            kept.append((parcel[~across], tangent[~across], capacity[~across],
                         friction[~across]))
        self.last_contacts = kept
        self.last_friction = total.copy()
        return total

    def friction_governed(self, parcels) -> np.ndarray | None:
        """Parcels pressing on a bank (the boom's are held by the stoppage), or None."""
        governed = super().friction_governed(parcels)
        if governed is None:
            return None
        on_bank = np.zeros(parcels.n, dtype=bool)
        for parcel, *_ in self.last_contacts:
            on_bank[parcel] = True
        return governed & on_bank

def ellipse_through_rest_state(friction_angle_deg: float) -> float:
    """Axis ratio e of the yield ellipse (eqs. 5-6) on which the Pariset-Hausser rest state
    lies, dimensionless.

    The rest state is -P along the drag and -K P across, K = 1 - sin(phi). Its stress
    invariants sigma_I = -(1 + K) P / 2 and sigma_II = (1 - K) P / 2 lie on Hibler's
    ellipse ``((sigma_I + P/2) / (P/2))^2 + (sigma_II / (P / (2 e)))^2 = 1`` when
    ``K^2 + e^2 sin^2(phi) = 1``, i.e. e = sqrt((2 - sin phi) / sin phi).
    """
    s = math.sin(math.radians(friction_angle_deg))
    return math.sqrt((2.0 - s) / s)


RUNS: dict[str, tuple[str, dict]] = {
    "paper": ("paper set (V 0.6, t_io 0.2)", {}),
    "v08": ("V 0.8 (t_io 0.2)", dict(current=0.8)),
    "v08_similar": ("V 0.8, t_io 0.267 (similar to the paper set)",
                    dict(current=0.8, t_io=scaled(0.2))),
    "v08_similar_thresholds": ("V 0.8, t_io 0.267, thresholds scaled",
                               dict(current=0.8, t_io=scaled(0.2), **THRESHOLDS_SCALED)),
    "v06_short": ("V 0.6, t_io 0.15 (similar to V 0.8, t_io 0.2)", dict(t_io=0.15)),
    "v08_long": ("V 0.8, t_io 0.35", dict(current=0.8, t_io=0.35)),
    "v08_fine": ("V 0.8 (t_io 0.2), parcels of 18.75 m (8 across)",
                 dict(current=0.8, parcel_size=18.75)),
    "phi40": ("phi 40 deg (V 0.6, t_io 0.2)", dict(PHI40)),
    "other": ("other set (V 0.8, phi 40 deg, t_io 0.2)", dict(current=0.8, **PHI40)),
    "other_long": ("other set, t_io 0.3", dict(current=0.8, t_io=0.3, **PHI40)),
    "paper_e15": ("paper set, ellipse ratio e 1.5 (not the paper's 2)",
                  dict(law_options=dict(e=1.5))),
    "other_e15": ("other set, ellipse ratio e 1.5 (not the paper's 2)",
                  dict(current=0.8, **PHI40, law_options=dict(e=1.5))),
    "paper_e25": ("paper set, ellipse ratio e 2.5 (not the paper's 2)",
                  dict(law_options=dict(e=2.5))),
    "other_e25": ("other set, ellipse ratio e 2.5 (not the paper's 2)",
                  dict(current=0.8, **PHI40, law_options=dict(e=2.5))),
    "paper_e_rest": ("paper set, ellipse through the rest state (e 1.334)",
                     dict(law_options=dict(e=round(ellipse_through_rest_state(46.0), 3)))),
    "other_e_rest": ("other set, ellipse through the rest state (e 1.453)",
                     dict(current=0.8, **PHI40,
                          law_options=dict(e=round(ellipse_through_rest_state(40.0), 3)))),
    "other_thresholds_scaled": ("other set, thresholds scaled with its current (x 4/3)",
                                dict(current=0.8, **PHI40, **THRESHOLDS_SCALED)),
    "other_speeds_scaled": ("other set, stoppage speeds scaled with its current (x 4/3)",
                            dict(current=0.8, **PHI40, stop_speed=scaled(5e-4),
                                 rest_speed=scaled(5e-4),
                                 law_options=dict(critical_speed=scaled(1e-3)))),
    "other_damping_scaled": ("other set, zig-zag damping time scaled with its current (x 3/4)",
                             dict(current=0.8, **PHI40,
                                  damping_time=scaled(f4.CASE_METHOD["damping_time"], -1))),
    "other_strain_rate_scaled": ("other set, critical strain rate scaled (x 4/3)",
                                 dict(current=0.8, **PHI40,
                                      law_options=dict(critical_strain_rate=scaled(1e-4)))),
    "v08_thresholds_scaled": ("V 0.8 (t_io 0.2), thresholds scaled (x 4/3)",
                              dict(current=0.8, **THRESHOLDS_SCALED)),
    "v08_long_thresholds_scaled": ("V 0.8, t_io 0.35, thresholds scaled (x 4/3)",
                                   dict(current=0.8, t_io=0.35, **THRESHOLDS_SCALED)),
    "v08_fine_thresholds_scaled": ("V 0.8, parcels of 18.75 m, thresholds scaled (x 4/3)",
                                   dict(current=0.8, parcel_size=18.75, **THRESHOLDS_SCALED)),
    "other_long_thresholds_scaled": ("other set, t_io 0.3, thresholds scaled (x 4/3)",
                                     dict(current=0.8, t_io=0.3, **PHI40, **THRESHOLDS_SCALED)),
    "phi40_short": ("phi 40 deg, V 0.6, t_io 0.15 (similar to the other set)",
                    dict(t_io=0.15, **PHI40)),
    "v06_short_thresholds_up": ("V 0.6, t_io 0.15, the V 0.8 thresholds (x 4/3)",
                                dict(t_io=0.15, **THRESHOLDS_SCALED)),
    "v06_short_damping_up": ("V 0.6, t_io 0.15, zig-zag damping time x 3/4",
                             dict(t_io=0.15,
                                  damping_time=scaled(f4.CASE_METHOD["damping_time"], -1))),
    "paper_thresholds_up": ("paper set with the V 0.8 thresholds (x 4/3)",
                            dict(THRESHOLDS_SCALED)),
    "other_dmin_1e-8": ("other set, Delta_min 1e-8 1/s (the case's 1e-7)",
                        dict(current=0.8, **PHI40, delta_min=1e-8)),
    "other_dmin_1e-6": ("other set, Delta_min 1e-6 1/s (the case's 1e-7)",
                        dict(current=0.8, **PHI40, delta_min=1e-6)),
    "other_no_boom_friction": ("other set, no friction on the boom (banks only)",
                               dict(current=0.8, **PHI40,
                                    boundary=FRICTIONLESS_BOOM)),
}
"""Name -> (label, overrides of the quick paper configuration)."""

_SWEEP_SETS = {
    "paper": ("paper set", {}),
    "v06_short": ("V 0.6, t_io 0.15", dict(t_io=0.15)),
    "other": ("other set", dict(current=0.8, **PHI40)),
}
for _factor in THRESHOLD_FACTORS:
    for _set, (_label, _cfg) in _SWEEP_SETS.items():
        RUNS[f"{_set}_thresholds_x{_factor:g}"] = (
            f"{_label}, every threshold x {_factor:g} (damping time / {_factor:g})",
            dict(_cfg, **f4.thresholds_times(_factor)))
RUNS["paper_coarse"] = ("paper set, parcels of 37.5 m (4 across)", dict(parcel_size=37.5))
RUNS["paper_coarse_thresholds_x0.667"] = (
    "paper set, parcels of 37.5 m, every threshold x 2/3 (damping time x 3/2)",
    dict(parcel_size=37.5, **f4.thresholds_times(2.0 / 3.0)))
RUNS["paper_coarse_thresholds_x0.5"] = (
    "paper set, parcels of 37.5 m, every threshold x 0.5 (damping time x 2)",
    dict(parcel_size=37.5, **f4.thresholds_times(0.5)))
RUNS["paper_fine_thresholds_x0.5"] = (
    "paper set, parcels of 18.75 m, every threshold x 0.5 (damping time x 2)",
    dict(parcel_size=18.75, **f4.thresholds_times(0.5)))
RUNS["paper_fine"] = ("paper set, parcels of 18.75 m (8 across)", dict(parcel_size=18.75))
RUNS["paper_fine_thresholds_scaled"] = ("paper set, parcels of 18.75 m, thresholds x 4/3",
                                        dict(parcel_size=18.75, **THRESHOLDS_SCALED))
for _set, (_label, _cfg) in _SWEEP_SETS.items():
    RUNS[f"{_set}_no_damping"] = (f"{_label}, no zig-zag damping (the paper's method)",
                                  dict(_cfg, damping_time=math.inf))
    RUNS[f"{_set}_damping_40"] = (f"{_label}, zig-zag damping time 40 s (the case's 20 s)",
                                  dict(_cfg, damping_time=40.0))

KEPT = (
    "l2", "linf", "length_error", "near_boom_error", "mu_fit", "l2_vs_fit", "max_speed",
    "at_rest", "sim_time", "steps", "length_sim", "length_theory", "friction_mobilised",
    "strength_at_critical", "t_eq", "wall_time", "bank_share_forming", "bank_share_end",
    "bank_share_eq48", "mu_from_share_forming", "mu_from_share_end",
)


def is_diagnostic(cfg: dict) -> bool:
    """Whether a run's configuration changes the method, not the problem (a diagnostic).

    Another yield-ellipse axis ratio ``e``, Delta_min alone more than 3x off the case's
    1e-7 1/s (in a threshold sweep, :func:`sweep_kind`, it moves with the others), or
    another boundary treatment than the case's images.
    """
    delta_min = cfg.get("delta_min", 1e-7)
    return ("e" in (cfg.get("law_options") or {})
            or (abs(math.log10(delta_min / 1e-7)) > 0.5 and sweep_kind(cfg) is None)
            or cfg.get("boundary", "images") != "images")


def threshold_ratios(cfg: dict) -> dict:
    """Each rest-state threshold of a run over the case's, and the zig-zag damping rate
    over the case's (``damping_rate``: 20 s / tau; 0 without damping), dimensionless."""
    law = cfg.get("law_options") or {}
    ratios = {k: (law.get(k, v) if k.startswith("critical") else cfg.get(k, v)) / v
              for k, v in f4.CASE_THRESHOLDS.items()}
    ratios["damping_rate"] = (f4.CASE_METHOD["damping_time"]
                              / cfg.get("damping_time", f4.CASE_METHOD["damping_time"]))
    return ratios


def sweep_kind(cfg: dict) -> tuple[str, float] | None:
    """Which threshold sweep a run belongs to, with its factor; None for the case's
    thresholds (or Delta_min alone changed: a diagnostic of the rest state's viscosity).

    ``("all", f)``: every threshold x f and the damping time / f; ``("damping", r)``:
    the damping rate alone x r (0: no damping); ``("partial", nan)``: some of them.
    """
    ratios = threshold_ratios(cfg)
    changed = {k for k, r in ratios.items() if not math.isclose(r, 1.0, rel_tol=1e-3)}
    if not changed or changed == {"delta_min"}:
        return None
    values = list(ratios.values())
    if len(changed) == len(ratios) and all(math.isclose(v, values[0], rel_tol=1e-3)
                                           for v in values):
        return "all", values[0]
    if changed == {"damping_rate"}:
        return "damping", ratios["damping_rate"]
    return "partial", math.nan


def problem_key(cfg: dict) -> str:
    """The problem a run poses, whatever its thresholds and damping (to pair a sweep's runs
    with the run at the case's thresholds)."""
    law = {k: v for k, v in (cfg.get("law_options") or {}).items()
           if k not in f4.CASE_THRESHOLDS}
    rest = {k: v for k, v in cfg.items()
            if k not in f4.CASE_THRESHOLDS and k not in ("damping_time", "law_options")}
    return json.dumps(dict(rest, law_options=law), sort_keys=True, default=float)


def config(name: str) -> dict:
    """The full :func:`~verification.fig4_bank_friction.simulate_bank_jam` arguments."""
    return {**f4.QUICK, **f4.CASE_METHOD, **RUNS[name][1]}


def error_along(r: dict, cfg: dict, n_bins: int = 12) -> dict:
    """Width-averaged thickness error against eq. 48 along the jam, by distance from the
    boom in channel widths (d / B); the parcels of the jam body only."""
    from riverice import analytic

    eq = dict(width=cfg["width"], v_water=cfg["current"], c_w=cfg["c_w"],
              concentration=cfg["max_concentration"],
              friction_angle_deg=cfg["friction_angle_deg"])
    x, t = np.asarray(r["x"]), np.asarray(r["thickness"])
    xj = x - r["x_head"]
    size = cfg["parcel_size"]
    body = (x < r["x_boom"]) & (xj >= size) & (xj <= r["length_sim"] - size)
    th = analytic.jam_thickness_eq48(np.clip(xj, 0, None), **eq)
    d = (r["x_boom"] - x[body]) / cfg["width"]
    edges = np.linspace(0.0, d.max() + 1e-9, n_bins + 1)
    k = np.clip(np.digitize(d, edges) - 1, 0, n_bins - 1)
    centres, errors = [], []
    for b in range(n_bins):
        sel = k == b
        if sel.any():
            centres.append(float(d[sel].mean()))
            errors.append(float(t[body][sel].mean() / th[body][sel].mean() - 1.0))
    return dict(d_over_b=centres, error=errors)


def run_one(name: str, out: Path) -> dict:
    """Run (or load the kept result of) one configuration."""
    path = out / "runs" / f"{name}.json"
    if path.exists():
        return json.loads(path.read_text())
    cfg = config(name)
    if cfg.get("boundary") == FRICTIONLESS_BOOM and FRICTIONLESS_BOOM not in BOUNDARIES:
        BOUNDARIES.register(FRICTIONLESS_BOOM)(FrictionlessBoomImages)
    c0 = time.process_time()
    r = f4.simulate_bank_jam(**cfg, progress=lambda s: print(f"[{name}] {s}", flush=True))
    rec = {k: float(r[k]) for k in KEPT}
    h = np.asarray(r["history"])
    rec["share_history"] = dict(time=h[::10, 0].tolist(), share=h[::10, 3].tolist(),
                                critical=h[::10, 4].tolist())
    rec.update(name=name, label=RUNS[name][0], cpu_time=time.process_time() - c0,
               aspect_ratio=r["length_sim"] / cfg["width"],
               aspect_ratio_eq48=r["length_theory"] / cfg["width"],
               along=error_along(r, cfg),
               config=cfg)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(rec, indent=1, default=float))
    tmp.replace(path)
    return rec


def plot(records: list[dict], path: Path) -> Path:
    """mu_fit and L2 against L/B, and the error along the jam (d / B from the boom)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    ax = axes.ravel()
    colours = plt.get_cmap("tab10")
    n_plain = 0
    for r in sorted(records, key=lambda r: r["aspect_ratio"]):
        a = r["aspect_ratio"]
        phi = r.get("config", {}).get("friction_angle_deg", 46.0)
        fine = r.get("config", {}).get("parcel_size", 25.0) < 25.0
        cfg = r.get("config", {})
        ellipse = (cfg.get("law_options") or {}).get("e", 2.0)
        delta_min = cfg.get("delta_min", 1e-7)
        boom = cfg.get("boundary", "images") != "images"
        diagnostic = is_diagnostic(cfg)
        if fine:
            marker = "D"
        elif cfg.get("parcel_size", 25.0) > 25.0:
            marker = "P"
        elif ellipse != 2.0:
            marker = {1.5: "^", 2.5: "X"}.get(ellipse, "v")
        elif boom:
            marker = "*"
        elif diagnostic:
            marker = "<" if delta_min < 1e-7 else ">"
        else:
            marker = "s" if phi < 46.0 else "o"
        if diagnostic:  # the diagnostic runs: black (phi 46) and grey (phi 40)
            colour = "k" if phi >= 46.0 else "0.55"
        else:
            colour, n_plain = colours(n_plain % 10), n_plain + 1
        style = dict(color=colour, marker=marker, ms=7)
        label = f"{r['name']}: L/B {a:.2f}"
        ax[0].plot(a, r["mu_fit"], ls="none", label=label, **style)
        ax[1].plot(a, 100 * r["l2"], ls="none", **style)
        ax[2].plot(r["along"]["d_over_b"], 100 * np.asarray(r["along"]["error"]), "-",
                   lw=1.2, **dict(style, ms=4), label=label)
        ax[3].plot(a, r.get("bank_share_forming", np.nan), ls="none", **style)
        ax[3].plot(a, r.get("bank_share_end", np.nan), ls="none", mfc="none",
                   **dict(style, ms=8))
    from riverice import analytic

    ratios = np.linspace(1.0, 3.5, 101)
    for phi, ls in ((46.0, "--"), (40.0, ":")):
        mu1, _ = analytic.pariset_hausser_coefficients(phi, 0.6)
        ax[0].axhline(mu1, color="k", ls=ls, lw=0.8, label=f"mu_1 of eq. 48, phi {phi:g} deg")
        ax[3].plot(ratios, [f4.eq48_bank_share(mu1, q) for q in ratios], "k", ls=ls, lw=0.8,
                   label=f"eq. 48 (mu_1 = {mu1:.2f}, phi {phi:g} deg)")
    ax[3].set(xlabel="L/B", ylabel="bank friction / water drag on the ice",
              title="Bank friction's share of the drag (filled: forming, open: end)")
    ax[3].legend(fontsize=8, loc="upper left")
    ax[0].set(xlabel="jam length / channel width, L/B", ylabel="best-fitting mu of eq. 48",
              title="Coefficient that best fits the profile at rest")
    ax[0].legend(fontsize=6.5, loc="upper left", ncol=2)
    ax[0].set_ylim(top=ax[0].get_ylim()[1] + 0.2)  # room for the legend above the points
    ax[1].axhline(5.0, color="r", ls="--", lw=0.8, label="target 5 %")
    ax[1].set(xlabel="L/B", ylabel="relative L2 vs eq. 48 (%)", title="Profile error at rest")
    ax[1].legend(fontsize=8)
    ax[2].axhline(0.0, color="k", lw=0.6)
    ax[2].set(xlabel="distance from the boom / B (the head is at the right end)",
              ylabel="t / t_48 - 1 (%)", title="Width-averaged thickness error along the jam")
    fig.suptitle("Fig. 4 quick geometry (B = 150 m, 25 m parcels, CASE_METHOD), each run "
                 "to rest; squares: phi 40 deg; diamonds: 18.75 m parcels; plus: 37.5 m;\n"
                 "diagnostics (black: phi 46 deg, grey: 40 deg): triangles up e 1.5, crosses e "
                 "2.5, triangles down the ellipse through the rest state, triangles left/right "
                 "Delta_min 1e-8/1e-6, star no boom friction", fontsize=9)
    return save_figure(fig, path)


def threshold_curves(records: list[dict]) -> dict:
    """The sweeps' runs by problem: ``{(kind, problem label): [(factor, record), ...]}``
    by factor, each with the problem's run at the case's thresholds (factor 1) when it
    was run."""
    base = {problem_key(r["config"]): r for r in records
            if sweep_kind(r["config"]) is None and not is_diagnostic(r["config"])}
    by_key: dict = {}
    for r in records:
        kind = sweep_kind(r["config"])
        if kind is not None and kind[0] != "partial":
            by_key.setdefault((kind[0], problem_key(r["config"])), []).append((kind[1], r))
    curves = {}
    for (kind, key), points in by_key.items():
        if key in base:
            points.append((1.0, base[key]))
        label = base[key]["label"] if key in base else points[0][1]["label"]
        curves[(kind, label)] = sorted(points, key=lambda p: p[0])
    return curves


def plot_thresholds(records: list[dict], path: Path) -> Path:
    """mu_fit and L2 against the threshold factor (every threshold x f, the damping time /
    f) and against the zig-zag damping rate alone."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from riverice import analytic

    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    colours = plt.get_cmap("tab10")
    labels = sorted({label for _, label in threshold_curves(records)})
    for (kind, label), points in sorted(threshold_curves(records).items()):
        col = 0 if kind == "all" else 1
        factor = np.array([p[0] for p in points])
        style = dict(color=colours(labels.index(label) % 10), marker="o", ms=6)
        axes[0, col].plot(factor, [p[1]["mu_fit"] for p in points], label=label, **style)
        axes[1, col].plot(factor, [100 * p[1]["l2"] for p in points], label=label, **style)
    for col in (0, 1):
        for phi, ls in ((46.0, "--"), (40.0, ":")):
            mu1, _ = analytic.pariset_hausser_coefficients(phi, 0.6)
            axes[0, col].axhline(mu1, color="k", ls=ls, lw=0.8,
                                 label=f"mu_1 of eq. 48, phi {phi:g} deg")
        axes[1, col].axhline(5.0, color="r", ls="--", lw=0.8, label="target 5 %")
        axes[0, col].set_ylabel("best-fitting mu of eq. 48")
        axes[1, col].set_ylabel("relative L2 vs eq. 48 (%)")
        for row in (0, 1):
            axes[row, col].axvline(1.0, color="0.6", lw=0.6)
    for row in (0, 1):
        axes[row, 0].set_xscale("log")
        axes[row, 0].set_xticks([0.25, 0.5, 2.0 / 3.0, 1.0, 4.0 / 3.0, 2.0, 3.0],
                                ["0.25", "0.5", "2/3", "1", "4/3", "2", "3"])
        axes[row, 0].minorticks_off()
        axes[row, 0].set_xlabel("threshold factor f (stop, rest and critical speeds, delta_c, "
                                "Delta_min x f; damping time / f)")
        axes[row, 1].set_xlabel("zig-zag damping rate / the case's (20 s / tau; 0: none)")
    axes[0, 0].set_title("Every threshold x f: fitted coefficient")
    axes[0, 1].set_title("The damping alone: fitted coefficient")
    axes[1, 0].set_title("Every threshold x f: profile error at rest")
    axes[1, 1].set_title("The damping alone: profile error at rest")
    axes[0, 0].legend(fontsize=7)
    axes[1, 1].legend(fontsize=7)
    fig.suptitle("Fig. 4 quick geometry (B = 150 m, 25 m parcels unless stated, CASE_METHOD), "
                 "each run to rest: the rest state's thresholds and the zig-zag damping "
                 "(f = 1: the case's)", fontsize=9)
    return save_figure(fig, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("fig4_aspect_ratio_out"),
                        help="output folder (default: %(default)s)")
    parser.add_argument("--only", nargs="+", choices=sorted(RUNS), metavar="NAME",
                        help=f"run only these configurations (of: {', '.join(RUNS)})")
    args = parser.parse_args(argv)
    names = args.only or list(RUNS)
    args.output.mkdir(parents=True, exist_ok=True)
    records = []
    for i, name in enumerate(names, 1):
        print(f"run {i}/{len(names)}: {name} ({RUNS[name][0]})", flush=True)
        rec = run_one(name, args.output)
        records.append(rec)
        print(f"  L/B {rec['aspect_ratio']:.2f}, L2 {100 * rec['l2']:.2f} %, mu_fit "
              f"{rec['mu_fit']:.2f}, length {100 * rec['length_error']:+.1f} %, at rest "
              f"{bool(rec['at_rest'])} (t = {rec['sim_time']:.0f} s, {rec['cpu_time']:.0f} s "
              "CPU)", flush=True)
    kept = sorted((args.output / "runs").glob("*.json"))
    every = [json.loads(p.read_text()) for p in kept if p.stem in RUNS]
    (args.output / "fig4_aspect_ratio.json").write_text(json.dumps(
        {"units": "SI; L/B and errors dimensionless", "runs": every}, indent=1, default=float))
    fig = plot([r for r in every if sweep_kind(r["config"]) is None],
               args.output / "fig4_aspect_ratio.png")
    sweep = plot_thresholds(every, args.output / "fig4_thresholds.png")
    print(f"wrote {args.output / 'fig4_aspect_ratio.json'}, {fig} and {sweep}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
