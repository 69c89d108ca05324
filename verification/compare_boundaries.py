"""Method comparison: the Fig. 4 jam (bank friction on) with each boundary treatment.

Runs :func:`verification.fig4_bank_friction.simulate_bank_jam` with
``"images"`` (the paper's choice), ``"repulsive"`` (Monaghan-type
Lennard-Jones wall force) and ``"fixed"`` (immobile boundary particles) and
reports, per treatment:

* the relative L2 / L-infinity error of the thickness over the jam body
  against eq. 48 (and the jam length against eqs. 48-49);
* the number of parcels that crossed a bank or the boom (moves counted before
  any guard; for the images the crossing guard's corrections are listed
  separately, and no parcel ends outside), and the parcels outside at the end;
* the normal bank force and the bank friction per unit length of ice-covered
  bank at the end, N/m;
* the run time (wall clock, s) and the number of steps.

Every treatment runs with the case's friction at rest (Coulomb stick-slip at
the walls, ``stick_slip=True``, and the ``"pariset-hausser"`` rest state; see
the case's docstring), so the comparison is of the walls only. The repulsive
wall's own step limit (``BoundaryTreatment.max_time_step``) is honoured by
:class:`~riverice.simulation.Simulation` itself.

It also sweeps the wall-push probe (:mod:`riverice.boundaries.probe`: a
block of ice pushed onto a wall, load ratio Pi = carried weight / pressure
capacity) to show where each treatment starts to let parcels through.

Writes ``summary.md`` (tables), ``compare_boundaries.csv``,
``compare_boundaries.json`` and PNG figures into the output folder::

    PYTHONPATH=$PWD python verification/compare_boundaries.py [--quick | --medium] [--output DIR]

The full run takes the paper's case to rest (6 h simulated) for images and
fixed particles; the repulsive wall's stiffness limits its step to about 1 s
(against ~15 s for the others), so it runs 1 h of simulated time by default
(``--repulsive-t-max``): its cost is part of the result. ``--quick`` (docs
build) runs a 1/5-scale jam for 900 s (not at rest: errors only indicative)
and fewer probe loads. ``--medium`` runs every treatment on the
``fig4_bank_friction`` case's quick geometry (1400 m x 150 m, 288 parcels of
25 m) for 4000 s, long enough for the jam to form (minutes; the docs gallery
shows its committed run, in ``verification/results/boundaries/compare_boundaries_medium``).
Measured there (re-run 2026-12-24, after the simulator began to retry an unbounded step
at half the time step and to check speeds before parcels leave; none of the three at rest
by 0.5 mm/s after 4000 s): images L2 4.7 % (Linf 14.5 %, jam 375 m against 396 m, 6 s),
repulsive 8.1 % (Linf 28.6 %, 18x the steps, 66 s), fixed particles 17.9 % (Linf 51.8 %,
387 m, 4 s) with 24 parcels through a wall, 20 of them removed as bank escapes, and 2
steps retried at dt/2 (none crossed or retried with the other two). The fixed particles'
numbers move most between runs that differ by round-off: a run earlier the same day,
whose retry restarted from the state after ``evaluate()`` (which had already updated the
parcels' stoppage state once), gave 11.2 % with 14 parcels removed and 1 retry; the
run of 2026-12-22 (before the retry existed): images 5.2 %, repulsive 7.1 % (279 s),
fixed 8.8 % with 1 parcel through a wall.
The run of 2026-12-17 (the bordered solve; round-off apart, the same method): images
5.8 %, repulsive 6.1 % (921 s), fixed 8.2 % with 11 parcels through a wall; so single
numbers move by about a point between runs that differ by round-off
(docs/verification.rst, "round-off and the rest state"), while the ranking stays
and the fixed particles still let parcels through. Before the hold of 2026-12-17:
images 6.0 %, repulsive 8.4 %, fixed 5.4 % with no crossing, and that run had not yet
recorded the bank share, whose recorder later stopped the fixed-particle run when a
parcel left through the boom.
The fixed particles used to blow
up at step 241 with the Pariset-Hausser rest state: they carried the previous
step's stress of their parcel, outside the implicit step; they now carry its
current stress, inside the step's Jacobian (see
:mod:`riverice.boundaries.fixed`).
"""

from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

TREATMENTS = ("images", "repulsive", "fixed")
PROBE_LOADS = (0.3, 1.0, 3.0, 10.0, 30.0, 100.0)
COLUMNS = [
    ("treatment", "treatment", "{}"),
    ("l2", "L2 vs eq. 48 (%)", "{:.1f}"),
    ("linf", "Linf vs eq. 48 (%)", "{:.1f}"),
    ("length_sim", "jam length (m)", "{:.0f}"),
    ("length_theory", "eqs. 48-49 length (m)", "{:.0f}"),
    ("crossed", "parcels that crossed (ended a step outside)", "{}"),
    ("crossings", "crossing moves (before guard)", "{}"),
    ("guard_actions", "guard corrections", "{}"),
    ("guarded", "parcels corrected", "{}"),
    ("outside_at_end", "outside at end", "{}"),
    ("bank_normal_force_per_length", "bank normal force (N/m)", "{:.0f}"),
    ("bank_friction_per_length", "bank friction (N/m)", "{:.0f}"),
    ("wall_time", "run time (s)", "{:.0f}"),
    ("steps", "steps", "{}"),
    ("rejected_steps", "steps retried at dt/2", "{}"),
    ("bank_escapes", "parcels removed (left through a bank)", "{}"),
    ("at_rest", "at rest", "{}"),
]


def _here() -> None:
    root = Path(__file__).resolve().parent.parent
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))


def run_jams(t_max: float, treatments=TREATMENTS, **overrides) -> dict[str, dict]:
    """The Fig. 4 jam with each treatment; returns {name: measured dict}."""
    _here()
    from verification.fig4_bank_friction import PAPER, simulate_bank_jam

    params = dict(PAPER, **overrides)
    runs = {}
    for name in treatments:
        t0 = time.perf_counter()
        try:
            r = simulate_bank_jam(
                **params, boundary=name, t_max=t_max, progress=lambda line: print(line, flush=True)
            )
            r["error"] = ""
        except Exception as exc:  # a treatment that blows up is a result, not a crash
            r = {"error": f"{type(exc).__name__}: {exc}", "wall_time": time.perf_counter() - t0}
        r["params"] = params
        r["treatment"] = name
        runs[name] = r
        print(f"{name}: done in {time.perf_counter() - t0:.0f} s {r['error']}", flush=True)
    return runs


def probe_sweep(loads=PROBE_LOADS, treatments=TREATMENTS) -> dict[str, list[dict]]:
    """Wall-push probe for each treatment and load ratio (frictionless walls)."""
    from riverice.boundaries import get
    from riverice.boundaries.probe import wall_push_probe

    out: dict[str, list[dict]] = {}
    for name in treatments:
        rows = []
        for load in loads:
            r = wall_push_probe(
                get(name)(friction_coefficient=0.0), load, rows=3, columns=6, steps=300
            )
            rows.append(vars(r).copy())
        out[name] = rows
    return out


def table(runs: dict[str, dict]) -> list[dict]:
    """One row per treatment with the columns of :data:`COLUMNS` (percent for L2/Linf)."""
    rows = []
    for name, r in runs.items():
        row = {"treatment": name}
        for key, _, _ in COLUMNS[1:]:
            v = r.get(key, float("nan"))
            if key in ("l2", "linf") and isinstance(v, float):
                v = 100 * v
            row[key] = v
        # attempted crossings: for a treatment with a guard (images) its corrections
        if isinstance(row.get("guard_actions"), int) and isinstance(row.get("crossings"), int):
            row["crossings"] = max(row["crossings"], row["guard_actions"])
        row["error"] = r.get("error", "")
        rows.append(row)
    return rows


def markdown(rows: list[dict], probe: dict[str, list[dict]] | None) -> str:
    """The comparison table (and the probe table) as Markdown."""
    head = "| " + " | ".join(h for _, h, _ in COLUMNS) + " |"
    sep = "|" + "|".join("---" for _ in COLUMNS) + "|"
    lines = [head, sep]
    for row in rows:
        cells = []
        for key, _, fmt in COLUMNS:
            v = row.get(key, "")
            try:
                cells.append(fmt.format(v))
            except (ValueError, TypeError):
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    errors = [f"- {r['treatment']}: {r['error']}" for r in rows if r.get("error")]
    if errors:
        lines += ["", "Runs that failed:", *errors]
    if probe:
        loads = [p["load_ratio"] for p in next(iter(probe.values()))]
        lines += [
            "",
            "Wall-push probe: crossing moves / parcels outside at the end, per load "
            "ratio Pi (images: guard corrections in brackets)",
            "",
            "| treatment | " + " | ".join(f"Pi = {x:g}" for x in loads) + " |",
            "|---|" + "|".join("---" for _ in loads) + "|",
        ]
        for name, rs in probe.items():
            cells = []
            for p in rs:
                c = f"{p['crossings']} / {p['outside_at_end']}"
                if name == "images":
                    c += f" ({p['guard_actions']})"
                cells.append(c)
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plots(out: Path, runs: dict[str, dict], probe: dict[str, list[dict]] | None) -> list[Path]:
    """Profiles against eqs. 48-49, final parcel maps, and the probe sweep (PNG)."""
    _here()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from verification.fig4_bank_friction import plot_profiles

    figs = []
    good = {k: r for k, r in runs.items() if not r.get("error")}
    if good:
        figs.append(
            plot_profiles(
                out / "compare_boundaries_profiles.png",
                good,
                "Fig. 4 jam with three boundary treatments",
            )
        )
        fig, axes = plt.subplots(len(good), 1, figsize=(9, 2.2 * len(good)), squeeze=False)
        for ax, (name, r) in zip(axes[:, 0], good.items(), strict=True):
            sc = ax.scatter(r["x"], r["y"], c=r["thickness"], s=6, cmap="viridis")
            w = r["params"]["width"]
            out_mask = (r["y"] < 0) | (r["y"] > w) | (r["x"] > r["x_boom"])
            ax.scatter(
                r["x"][out_mask],
                r["y"][out_mask],
                s=30,
                facecolors="none",
                edgecolors="r",
                label="outside",
            )
            ax.axhline(0, color="k", lw=1)
            ax.axhline(w, color="k", lw=1)
            ax.axvline(r["x_boom"], color="k", lw=2)
            ax.set_xlim(r["x_head"] - 100, r["x_boom"] + 60)
            ax.set_ylim(-60, w + 60)
            ax.set_title(f"{name}: {int(out_mask.sum())} parcels outside at the end", fontsize=9)
            fig.colorbar(sc, ax=ax, label="t (m)")
        axes[-1, 0].set_xlabel("x (m)")
        fig.tight_layout()
        path = out / "compare_boundaries_parcels.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        figs.append(path)
    if probe:
        fig, ax = plt.subplots(figsize=(6, 4))
        for name, rs in probe.items():
            loads = [p["load_ratio"] for p in rs]
            ax.plot(loads, [max(p["crossings"], 0.5) for p in rs], "o-", label=f"{name}: crossings")
            if name == "images":
                ax.plot(
                    loads,
                    [max(p["outside_at_end"], 0.5) for p in rs],
                    "s--",
                    label="images: outside at end (after guard)",
                )
        ax.set(
            xscale="log",
            yscale="log",
            xlabel="load ratio Pi (weight / pressure capacity)",
            ylabel="crossing moves (0 drawn at 0.5)",
            title="Active wall: wall-push probe",
        )
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = out / "compare_boundaries_probe.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        figs.append(path)
    return figs


QUICK_CASE = dict(length=1000.0, width=100.0, boom_from_end=100.0, parcel_size=20.0)
"""The quick (docs-build) jam: a 1/5-scale channel with 225 parcels of 20 m."""

MEDIUM_CASE = dict(length=1400.0, width=150.0, boom_from_end=100.0, fill_from=100.0,
                   parcel_size=25.0)
"""The fig4_bank_friction case's quick geometry: 288 parcels of 25 m on a 150 m channel,
run for :data:`MEDIUM_T_MAX` (the jam forms; the paper-size runs take hours)."""

MEDIUM_T_MAX = 4000.0
"""Simulated time of every treatment in the ``--medium`` comparison, s."""


def report(
    out: Path,
    runs: dict[str, dict],
    probe: dict[str, list[dict]],
    quick: bool,
    t_max: dict[str, float],
    medium: bool = False,
) -> str:
    """Write ``summary.md``, CSV, JSON and figures for ``runs`` into ``out``; return the table."""
    out.mkdir(parents=True, exist_ok=True)
    rows = table(runs)
    params = next(iter(runs.values()))["params"]
    head = (
        f"Fig. 4 jam ({params['length']:g} m x {params['width']:g} m, parcels "
        f"{params['parcel_size']:g} m, bank friction tan(phi_B) = {params['bank_friction']:g}"
        f"){' -- QUICK: reduced case, not at rest, errors only indicative' if quick else ''}"
        f"{' -- MEDIUM: the fig4 case quick geometry' if medium else ''}.\n"
        "Simulated time per treatment (s): "
        + ", ".join(f"{k} {v:g}" for k, v in t_max.items())
        + ". Crossings are moves counted before any guard; images also list the guard's "
        "corrections. Bank forces per unit length of ice-covered bank at the end.\n\n"
    )
    md = head + markdown(rows, probe)
    (out / "summary.md").write_text(md)
    with open(out / "compare_boundaries.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=[k for k, _, _ in COLUMNS] + ["error"])
        writer.writeheader()
        writer.writerows(rows)
    scalars = {k: {kk: vv for kk, vv in r.items() if np.isscalar(vv)} for k, r in runs.items()}
    (out / "compare_boundaries.json").write_text(
        json.dumps(
            {
                "units": "SI (m, s, N/m); l2/linf as fractions",
                "quick": quick,
                "medium": medium,
                "t_max_s": t_max,
                "runs": scalars,
                "probe": probe,
            },
            indent=1,
            default=float,
        )
    )
    plots(out, runs, probe)
    return md


def main(argv: list[str] | None = None) -> int:
    """Run the comparison; write summary.md, CSV, JSON and figures into ``--output``."""
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick",
        action="store_true",
        help="reduced jam (1000 m x 100 m, 20 m parcels, 900 s) and fewer probes",
    )
    parser.add_argument(
        "--medium",
        action="store_true",
        help="the fig4 case's quick geometry (1400 m x 150 m, 25 m parcels), 4000 s each",
    )
    parser.add_argument("--output", type=Path, default=Path("out/compare_boundaries"),
                        help="folder for the figures and the tables (default: "
                        "out/compare_boundaries, relative to the current folder)")
    parser.add_argument(
        "--repulsive-t-max",
        type=float,
        default=3600.0,
        help="simulated time of the repulsive run, s (its stiff wall limits the "
        "step to ~1 s; default 1 h)",
    )
    args = parser.parse_args(argv)
    probe = probe_sweep(PROBE_LOADS[:4] if args.quick else PROBE_LOADS)
    overrides = QUICK_CASE if args.quick else MEDIUM_CASE if args.medium else {}
    runs: dict[str, dict] = {}
    t_max: dict[str, float] = {}
    for name in TREATMENTS:
        if args.quick:
            t = 900.0
        elif args.medium:
            t = MEDIUM_T_MAX
        else:
            t = args.repulsive_t_max if name == "repulsive" else 6 * 3600.0
        runs.update(run_jams(t, treatments=(name,), **overrides))
        t_max[name] = t
    md = report(args.output, runs, probe, args.quick, t_max, medium=args.medium)
    print(md)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
