"""Study: does the ice's shear strength bound the bank coefficient of the Fig. 4 jam?

Hibler's yield ellipse (eqs. 5-6, axis ratio e) lets a parcel that follows the
viscous-plastic law carry a shear stress of at most P/(2e) on any plane (tested in
tests/test_laws.py). A bank can take from a jam no more shear than the ice beside it
transmits, so wherever that ice yields under the plain law the width-averaged balance
of eq. 48, ``d(P t)/dx = tau_w - (2 mu / B) P t`` (``P t = C t^2`` of eq. 47), has a
bank coefficient of at most about 1/(2e) (0.25 for the paper's e = 2, below
Pariset & Hausser's mu_1 = 0.29; exactly 1/(2e) only if the ice at the bank is as
strong as the width average and sheared at its cap). The rest state of the critical
stoppage (``stoppage="pariset-hausser"``: -P along the drag, -K P across, and a viscous
shear 2 upsilon_c eps_dn with upsilon_c = P/(2 e^2 Delta_min)) has no such cap: a held
parcel can carry any shear. So a fitted coefficient above 1/(2e) would mean shear carried
by held parcels, i.e. set by when the stoppage caught them.

This study tests that reading, and the Delta_min runs refute it: the held shear changes
7-fold and the fitted coefficient does not. It runs the quick Fig. 4 geometry (150 m
wide, 288 parcels of 25 m, :data:`~verification.fig4_bank_friction.CASE_METHOD`) to
rest, and every
``interval`` seconds of simulated time records, for the parcels of the jam (slower than
:data:`JAM_SPEED` times the current), row by row from the bank (row k: a distance to
the nearest bank between k and k + 1 parcel sizes):

* the bank-tangential shear over the strength, ``|sigma_xy| / P`` (the banks run along
  x), its mean over the parcels following the plain law and over the held (critical)
  ones, and the share of each that is at the cap (>= 0.95 / (2e)) or beyond it;
* for the wall row, the bank friction used, ``sum |F_f| / sum (P N t l_B)``: the bank
  shear over the strength of the ice that presses on the bank, and the Coulomb capacity
  on the same scale, ``tan(phi_B) sum F_N / sum (P N t l_B)`` (eq. 40's
  ``F_N / (P N t l_B)`` is ``sigma_N / P``).
* for the stretch of jam beside the wall row (:func:`section_strengths`): the wall
  row's strength ``P N t`` over the width average, the along-channel stress over the
  strength, and the bank coefficient of eq. 48's balance over the stretch (the bank
  friction over the along-channel force, both integrated; :func:`balance_coefficient`);
  the same for the run's end state;
* who carries the drag on the ice (:func:`load_shares`): the banks, the boom and the
  hold of the stopped parcels, as shares of the drag.

Runs (``RUNS``): the case's paper set and non-paper set, the paper set with every
rest-state threshold halved (the case's threshold check), the paper set with
e = 1.5 (a diagnostic: a cap of 1/3), and the paper set with Delta_min = 1e-6 and
1e-8 1/s (the case's 1e-7: the rest state's shear viscosity a tenth and ten times the
case's). Writes ``fig4_shear_strength.json`` (the records,
the end state of each run and the medians over the time the jam formed) and
``fig4_shear_strength.png`` into the output folder; each run's record is kept in
``runs/NAME.json`` and reused when the study is run again::

    PYTHONPATH=$PWD python verification/fig4_shear_strength.py [--output DIR] [--runs A,B]

About 1-3 minutes of CPU time per run. The measured outcome is in docs/verification.rst
("Moving ice is weaker in shear than held ice"): held ice does carry more than the cap,
but the fitted coefficient follows the plain-law ice's shear, not the held ice's (the
Delta_min runs change the held shear 7-fold and leave mu_fit unchanged); eq. 48's
balance beside the wall row gives 0.94-1.28 times the fitted coefficient while the jam
forms; and the hold of stopped parcels carries almost none of the drag while it forms
(at most 1.2 %; banks 37-51 %, boom 47-61 %), 15-26 % at rest.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from riverice.analytic import pariset_hausser_coefficients  # noqa: E402
from riverice.boundaries.friction import contact_length  # noqa: E402
from riverice.io.atomic import atomic_write_text  # noqa: E402
from riverice.plotting import save_figure  # noqa: E402
from verification import fig4_bank_friction as f4  # noqa: E402

JAM_SPEED = 0.05
"""A parcel belongs to the jam when it is slower than this fraction of the current
(drifting ice moves at about the current), dimensionless."""

AT_CAP = 0.95
"""A plain-law parcel is counted at the cap when ``|sigma_xy| / P >= AT_CAP / (2e)``."""

ROWS = 3
"""Rows from the bank recorded one by one; the rest of the jam is the interior."""

RUNS = {
    "paper": {},
    "other": dict(f4.QUICK_OTHER),
    "paper-thresholds-x0.5": f4.thresholds_times(f4.THRESHOLD_CHECK),
    "paper-e1.5": dict(law_options=dict(e=1.5)),
    "paper-delta-min-1e-6": dict(delta_min=1e-6),
    "paper-delta-min-1e-8": dict(delta_min=1e-8),
}
"""The study's runs: changes to the quick paper set :data:`~verification.fig4_bank_friction.QUICK`
(with :data:`~verification.fig4_bank_friction.CASE_METHOD`)."""


def run_config(name: str) -> dict:
    """:func:`~verification.fig4_bank_friction.simulate_bank_jam` arguments of a run."""
    if name not in RUNS:
        raise ValueError(f"run {name!r}; allowed: {', '.join(RUNS)}")
    return {**f4.QUICK, **f4.CASE_METHOD, **RUNS[name]}


def ellipse_ratio(cfg: dict) -> float:
    """The run's yield-ellipse axis ratio e (the law's default, 2, unless set)."""
    return float((cfg.get("law_options") or {}).get("e", 2.0))


def bank_rows(y: np.ndarray, width: float, parcel_size: float) -> np.ndarray:
    """Row of each parcel counted from the nearest bank of a straight channel (0: wall row).

    ``y`` lateral positions (m) in a channel of banks y = 0 and y = ``width`` (m); row k
    holds the distances ``[k, k + 1) * parcel_size``.
    """
    d = np.minimum(np.asarray(y, float), width - np.asarray(y, float))
    return np.floor(np.clip(d, 0.0, None) / parcel_size).astype(int)


def shear_over_strength(parcels) -> np.ndarray:
    """``|sigma_xy| / P`` of each parcel (0 where P = 0): the bank-tangential shear over
    the ice strength of eq. 7 for banks along x, dimensionless."""
    p = parcels.pressure
    return np.divide(np.abs(parcels.sxy), p, out=np.zeros_like(p), where=p > 0)


class ShearRecorder:
    """Observer: the jam's shear over strength by row from the bank, every ``interval`` s.

    Parameters
    ----------
    width, parcel_size : float
        Channel width and parcel size, m.
    current : float
        Water speed, m/s (sets the jam's speed limit, :data:`JAM_SPEED`).
    e : float
        Yield-ellipse axis ratio of the run's law (the cap is 1/(2e)).
    interval : float
        Simulated time between records, s.
    """

    def __init__(self, width: float, parcel_size: float, current: float, e: float,
                 interval: float = 100.0) -> None:
        if not interval > 0:
            raise ValueError(f"interval = {interval!r} s; allowed: > 0")
        self.width, self.parcel_size, self.current = width, parcel_size, current
        self.cap = 1.0 / (2.0 * e)
        self.interval = interval
        self.records: list[dict] = []
        self.last: dict | None = None
        self._next = interval

    def __call__(self, sim) -> None:
        # Every step: the record of the run's last step is its end state. Taken here,
        # straight after the step, because the step's forces (the solved stick-slip
        # friction, the hold) are what later evaluations of the state overwrite.
        self.last = self.snapshot(sim)
        if sim.time + 1e-9 < self._next:
            return
        self._next = (np.floor(sim.time / self.interval) + 1.0) * self.interval
        self.records.append(self.last)

    def snapshot(self, sim) -> dict:
        """One record (dimensionless ratios; ``time`` in s) of the current state."""
        p = sim.parcels
        speed = np.hypot(p.velocity[:, 0], p.velocity[:, 1])
        jam = (speed < JAM_SPEED * self.current) & (p.pressure > 0)
        rows = np.minimum(bank_rows(p.position[:, 1], self.width, self.parcel_size), ROWS)
        ratio = shear_over_strength(p)
        held = p.critical
        rec: dict = dict(time=float(sim.time), jam=int(jam.sum()),
                         critical=float(np.mean(held[jam])) if jam.any() else 0.0)
        for k in range(ROWS + 1):
            key = f"row{k}" if k < ROWS else "interior"
            sel = jam & (rows == k)
            plain, rest = sel & ~held, sel & held
            rec[key] = dict(
                plain=int(plain.sum()), held=int(rest.sum()),
                plain_ratio=_mean(ratio[plain]), held_ratio=_mean(ratio[rest]),
                plain_at_cap=_mean(ratio[plain] >= AT_CAP * self.cap),
                held_beyond_cap=_mean(ratio[rest] > self.cap),
            )
        used, capacity = _wall_friction(sim, jam & (rows == 0))
        rec["row0"].update(friction_over_strength=used, capacity_over_strength=capacity)
        rec["section"] = section_strengths(p, jam, rows == 0)
        rec["section"]["mu_balance"] = balance_coefficient(
            p, getattr(sim.boundary, "last_friction", None), jam, rows == 0, self.width)
        rec["loads"] = load_shares(sim)
        return rec


def load_shares(sim) -> dict:
    """Who carries the water drag on the ice along the channel in the last step, as
    shares of it (dimensionless; ``drag`` in N).

    From the step's forces (its ``last_problem``): the drag ``D = sum m a_drag,x`` of
    eqs. 31-32; the banks' stick-slip friction ``-sum F_f,x``; the boom and the walls'
    normal push through the images, ``-sum m a_int,x`` over all parcels (the internal
    forces between parcels cancel in the sum); and the hold of the stopped parcels that
    the integrator keeps at rest (eq. 50; ``problem.held``), ``sum_held m (a_int +
    a_other + a_drag)_x``, the force their hold must supply to keep them still. At rest
    the three add up to about 1; while the jam moves, the rest is its deceleration.
    NaN when the step's arrays do not match the parcels.
    """
    nan = dict(drag=float("nan"), bank=float("nan"), boom=float("nan"), hold=float("nan"))
    prob = getattr(sim, "last_problem", None)
    p = sim.parcels
    if prob is None or prob.water_velocity.shape[0] != p.n:
        return nan
    m = p.mass
    a_drag = prob.drag_acceleration(p.velocity)
    drag = float(np.sum(m * a_drag[:, 0]))
    if not drag > 0:
        return nan
    friction = prob.wall_friction if prob.wall_friction is not None else np.zeros((p.n, 2))
    held = prob.held if prob.held.size == p.n else np.zeros(p.n, bool)
    net = prob.internal_acceleration + prob.other_acceleration + a_drag
    return dict(
        drag=drag,
        bank=float(-np.sum(friction[:, 0]) / drag),
        boom=float(-np.sum(m * prob.internal_acceleration[:, 0]) / drag),
        hold=float(np.sum((m * net[:, 0])[held]) / drag),
    )


def section_strengths(parcels, jam: np.ndarray, wall: np.ndarray) -> dict:
    """How the wall row's strength compares with the jam's cross-sections, dimensionless.

    Over the jam's parcels in the stretch of channel its wall row spans (``jam`` and
    ``wall``: boolean masks), with ``P N t`` a parcel's strength as a force per unit
    width (N/m; ``P`` of eq. 7 in Pa) and each parcel weighted by its area
    ``m / (rho_i N t)``:

    * ``wall_over_section``: the wall row's mean ``P N t`` over the area-weighted mean of
      the whole stretch (the width average of eq. 48's ``P t``);
    * ``thickness_wall_over_section``: the same for the thickness t;
    * ``longitudinal_over_strength``: the area-weighted ``-sigma_xx N t`` over ``P N t``
      (the along-channel force per width that eq. 48 balances, over its strength).

    NaN where there is no wall row in the jam (eq. 48's bank coefficient over the same
    stretch: :func:`balance_coefficient`).
    """
    nan = dict(wall_over_section=float("nan"), thickness_wall_over_section=float("nan"),
               longitudinal_over_strength=float("nan"))
    stretch = _wall_stretch(parcels, jam, wall)
    if stretch is None:
        return nan
    wall, body, area = stretch
    nt = parcels.concentration * parcels.thickness
    strength = parcels.pressure * nt  # N/m
    a = area[body]
    section = np.sum(strength[body] * a) / np.sum(a)
    if not section > 0:
        return nan
    thick = np.sum(parcels.thickness[body] * a) / np.sum(a)
    return dict(
        wall_over_section=float(np.mean(strength[wall]) / section),
        thickness_wall_over_section=float(np.mean(parcels.thickness[wall]) / thick),
        longitudinal_over_strength=float(np.sum(-parcels.sxx[body] * nt[body] * a)
                                         / np.sum(strength[body] * a)),
    )


def _wall_stretch(parcels, jam: np.ndarray, wall: np.ndarray):
    """``(wall, body, area)``: the jam's wall-row parcels, the jam's parcels in the stretch
    of channel they span (boolean masks) and every parcel's area ``m / (rho_i N t)``, m^2;
    None when the jam has no wall row."""
    wall = wall & jam
    if not wall.any():
        return None
    x = parcels.position[:, 0]
    body = jam & (x >= x[wall].min()) & (x <= x[wall].max())
    return wall, body, contact_length(parcels) ** 2


def _mean(values: np.ndarray) -> float:
    return float(np.mean(values)) if values.size else float("nan")


def _wall_friction(sim, wall: np.ndarray) -> tuple[float, float]:
    """Over the wall row of the jam: the friction used, ``sum |F_f| / sum (P N t l_B)``,
    and the Coulomb capacity, ``tan(phi_B) sum F_N / sum (P N t l_B)`` (NaN if none)."""
    b = sim.boundary
    friction = getattr(b, "last_friction", None)
    normal = getattr(b, "last_normal_force", None)
    if friction is None or normal is None or not wall.any() or len(friction) != sim.parcels.n:
        return float("nan"), float("nan")
    p = sim.parcels
    strength = np.sum((p.pressure * p.concentration * p.thickness * contact_length(p))[wall])
    used = np.sum(np.hypot(*friction[wall].T)) / strength
    return float(used), float(b.friction_coefficient * np.sum(normal[wall]) / strength)


def forming_medians(records: list[dict]) -> dict:
    """Medians over the records while the jam forms: at least one wall-row parcel in the
    jam and between 5 and 95 % of the jam's parcels still following the plain law."""
    forming = [r for r in records
               if r["row0"]["plain"] + r["row0"]["held"] > 0 and 0.05 <= r["critical"] <= 0.95]
    out: dict = dict(records=len(forming))
    for key in [f"row{k}" for k in range(ROWS)] + ["interior"]:
        out[key] = {m: _nanmedian([r[key][m] for r in forming])
                    for m in ("plain_ratio", "held_ratio", "plain_at_cap", "held_beyond_cap")}
    for m in ("friction_over_strength", "capacity_over_strength"):
        out["row0"][m] = _nanmedian([r["row0"].get(m, float("nan")) for r in forming])
    out["section"] = {m: _nanmedian([r["section"][m] for r in forming])
                      for m in ("wall_over_section", "thickness_wall_over_section",
                                "longitudinal_over_strength")}
    out["section"]["mu_balance"] = _nanmedian([r["section"]["mu_balance"] for r in forming])
    out["loads"] = {m: _nanmedian([r["loads"][m] for r in forming])
                    for m in ("bank", "boom", "hold")}
    return out


def balance_coefficient(parcels, friction: np.ndarray | None, jam: np.ndarray,
                        wall: np.ndarray, width: float) -> float:
    """The bank coefficient of eq. 48's balance over the stretch of jam beside its wall
    row, dimensionless: the bank friction along one bank over the along-channel force,
    both integrated over the stretch,

    ``mu = (sum_wall |F_f,x| / 2) / (sum_stretch (-sigma_xx) N t A / B)``,

    with ``F_f`` the friction the last step applied (N, ``friction``; both banks, hence
    the 2), ``A = m / (rho_i N t)`` each parcel's area (m^2) and ``B`` the ``width`` (m):
    eq. 48's ``(2 mu / B) P t`` bank term integrated along x, for a constant mu. NaN
    where there is no wall row in the jam, no friction or no compression.
    """
    stretch = _wall_stretch(parcels, jam, wall)
    if friction is None or len(friction) != parcels.n or stretch is None:
        return float("nan")
    wall, body, area = stretch
    force = np.sum((-parcels.sxx * parcels.concentration * parcels.thickness * area)[body])
    if not force > 0:
        return float("nan")
    return float(0.5 * np.sum(np.abs(friction[wall, 0])) / (force / width))


def _nanmedian(values: list[float]) -> float:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(np.median(v)) if v.size else float("nan")


def run_one(name: str, out: Path, interval: float = 100.0) -> dict:
    """Run (or load the kept record of) one run of the study."""
    path = out / "runs" / f"{name}.json"
    if path.exists():
        return json.loads(path.read_text())
    cfg = run_config(name)
    e = ellipse_ratio(cfg)
    recorder = ShearRecorder(cfg["width"], cfg["parcel_size"], cfg["current"], e, interval)
    c0 = time.process_time()
    r = f4.simulate_bank_jam(**cfg, observers=[recorder],
                             progress=lambda s: print(f"[{name}] {s}", flush=True))
    rec = dict(
        name=name, e=e, cap=1.0 / (2.0 * e), cpu_time=time.process_time() - c0,
        **{k: float(r[k]) for k in ("l2", "mu_fit", "length_error", "near_boom_error",
                                    "sim_time", "at_rest", "bank_share_forming",
                                    "bank_share_end")},
        records=recorder.records,
        forming=forming_medians(recorder.records),
    )
    end = recorder.last  # the state after the last step: the one the profile was fitted to
    rec["end"] = dict(section=end["section"], row0=end["row0"], loads=end["loads"],
                      mu_balance=end["section"]["mu_balance"])
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(rec, indent=1))  # a kill keeps no half record
    return rec


def plot(runs: list[dict], path: Path, mu_1: float) -> Path:
    """One panel per run: the wall row's and the next row's shear over strength (plain law:
    solid; held: dashed) and the wall row's friction used (dotted) against time, with the
    cap 1/(2e), eq. 48's mu_1 and the run's fitted coefficient at the end (at rest, or
    when the run stopped)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(runs)
    cols = min(2, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 3.6 * rows), squeeze=False)
    for ax, run in zip(axes.flat, runs, strict=False):  # spare panels are hidden below
        t = np.array([r["time"] for r in run["records"]]) / 3600.0
        for key, colour in (("row0", "C0"), ("row1", "C1")):
            ax.plot(t, [r[key]["plain_ratio"] for r in run["records"]], "-", color=colour,
                    lw=1.2, label=f"{key}, plain law")
            ax.plot(t, [r[key]["held_ratio"] for r in run["records"]], "--", color=colour,
                    lw=1.0, label=f"{key}, held")
        ax.plot(t, [r["row0"]["friction_over_strength"] for r in run["records"]], ":",
                color="C2", lw=1.2, label="wall row: |F_f| / (P N t l_B)")
        ax.axhline(run["cap"], color="k", lw=1, label=f"cap 1/(2e) = {run['cap']:.3f}")
        ax.axhline(mu_1, color="k", ls="--", lw=1, label=rf"$\mu_1$ = {mu_1:.3f}")
        if t.size:
            when = "at rest" if run["at_rest"] else "at the end (not at rest)"
            ax.plot([t[-1]], [run["mu_fit"]], "k*", ms=10,
                    label=rf"fitted $\mu$ {when} = {run['mu_fit']:.2f}")
        ax.set_title(f"{run['name']} (L2 {100 * run['l2']:.1f} %)", fontsize=9)
        ax.set_xlabel("time, h")
        ax.set_ylabel(r"$|\sigma_{xy}| / P$")
        ax.set_ylim(0.0, 1.0)
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=6.5, loc="upper right", ncol=2)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle("Quick Fig. 4 jam: shear over strength near the bank while it forms",
                 fontsize=10)
    return save_figure(fig, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("fig4_shear_strength_out"),
                        help="output folder (default: %(default)s)")
    parser.add_argument("--runs", default=",".join(RUNS),
                        help="comma-separated runs (default: %(default)s)")
    parser.add_argument("--interval", type=float, default=100.0,
                        help="simulated time between records, s (default: %(default)s)")
    args = parser.parse_args(argv)
    names = [n for n in args.runs.split(",") if n]
    unknown = [n for n in names if n not in RUNS]
    if unknown or not names:
        parser.error(f"--runs = {args.runs!r}; allowed: a comma-separated list of "
                     f"{', '.join(RUNS)}")
    if not args.interval > 0:
        parser.error(f"--interval = {args.interval}; allowed: > 0 s")
    args.output.mkdir(parents=True, exist_ok=True)
    runs = []
    for i, name in enumerate(names, 1):
        print(f"run {i}/{len(names)}: {name}", flush=True)
        run = run_one(name, args.output, args.interval)
        runs.append(run)
        fm = run["forming"]
        print(f"  L2 {100 * run['l2']:.2f} %, mu_fit {run['mu_fit']:.2f}, cap "
              f"{run['cap']:.3f}; while forming ({fm['records']} records): wall row "
              f"{fm['row0']['plain_ratio']:.3f} plain / {fm['row0']['held_ratio']:.3f} held, "
              f"next row {fm['row1']['plain_ratio']:.3f} / {fm['row1']['held_ratio']:.3f}, "
              f"friction used {fm['row0']['friction_over_strength']:.3f} of a capacity "
              f"{fm['row0']['capacity_over_strength']:.3f} "
              f"({run['cpu_time']:.0f} s CPU)", flush=True)
    mu_1, _ = pariset_hausser_coefficients(f4.QUICK["friction_angle_deg"],
                                           f4.QUICK["concentration"])
    atomic_write_text(args.output / "fig4_shear_strength.json", json.dumps(
        {"units": "ratios dimensionless; time and sim_time s; cpu_time s",
         "jam_speed": JAM_SPEED, "at_cap": AT_CAP, "mu_1": mu_1,
         "runs": runs}))
    fig = plot(runs, args.output / "fig4_shear_strength.png", mu_1)
    print(f"wrote {args.output / 'fig4_shear_strength.json'} and {fig}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
