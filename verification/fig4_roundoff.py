"""Study: how far round-off alone moves the Fig. 4 jam at rest (an ensemble).

The quick paper set of the ``fig4_bank_friction`` case (150 m wide channel, 288
parcels of 25 m, :data:`~verification.fig4_bank_friction.CASE_METHOD`, run to rest)
is run several times with changes that are round-off and nothing else:

* ``schur-0``: the case as it stands (the stick-slip solve through the Schur
  complement, ``LeapfrogImplicit(stick_slip_solve="schur")``, the default);
* ``bordered-0``: the same with the bordered active-set systems (the reference solve;
  the same equations, velocities equal to about 1e-13 after one step);
* ``schur-K`` (K = 1, 2, ...): the case with every parcel's initial lateral position
  multiplied by ``1 + 1e-15 z`` (z standard normal, seed K), a few units in the last
  place.

Each run ends at rest. Its errors against eq. 48 (L2, L-inf, jam length, thickness near
the boom), the best-fitting eq. 48 coefficient mu_fit, the time it came to rest and its
steps are kept (``runs/NAME.json``, resumed when run again). The spread over the
ensemble is the resolution of every single-run number of the case and of its study
(``verification/fig4_aspect_ratio.py``): two runs that differ by less than it are not
distinguished by one run each. Writes ``fig4_roundoff.json`` (the records and the
summary: smallest, largest, mean and standard deviation of each measure) and
``fig4_roundoff.png`` (the measures run by run, with the case's 5 % target and eq. 48's
mu_1) into the output folder::

    PYTHONPATH=$PWD python verification/fig4_roundoff.py [--output DIR] [--seeds N]

About 2-3 minutes of CPU time per run on a quiet machine (the committed records: the
default 12 seeds, 14 runs, 31 CPU minutes). The measured outcome is in
docs/verification.rst ("Round-off and the rest state").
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

from riverice.io.atomic import atomic_write_text  # noqa: E402
from riverice.plotting import save_figure  # noqa: E402
from verification import fig4_bank_friction as f4  # noqa: E402

PERTURBATION = 1e-15
"""Relative size of the perturbation of the initial lateral positions (dimensionless)."""

MEASURES = ("l2", "linf", "length_error", "near_boom_error", "mu_fit", "sim_time", "steps")
"""The kept measures (errors dimensionless, ``mu_fit`` dimensionless, ``sim_time`` s)."""

L2_TARGET = 0.05
"""The case's target for the relative L2 error against eq. 48 (issue 4), dimensionless."""

KEPT = MEASURES + ("at_rest", "max_speed", "length_sim", "length_theory", "cpu_time")


def run_names(seeds: int) -> list[str]:
    """The ensemble's runs: the case, its bordered solve and ``seeds`` perturbed runs."""
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 0:
        raise ValueError(f"seeds = {seeds!r}; allowed: an integer >= 0")
    return ["schur-0", "bordered-0"] + [f"schur-{k}" for k in range(1, seeds + 1)]


def parse_name(name: str) -> tuple[str, int]:
    """``(solve, seed)`` of a run name ``SOLVE-SEED`` (seed 0: unperturbed)."""
    solve, _, seed = name.partition("-")
    if solve not in ("schur", "bordered") or not seed.isdigit():
        raise ValueError(f"run name {name!r}; allowed: 'schur-K' or 'bordered-K', K >= 0")
    return solve, int(seed)


def perturb_lateral_positions(sim, seed: int, size: float = PERTURBATION) -> None:
    """Multiply the parcels' y positions (m) by ``1 + size z``, z ~ N(0, 1) of ``seed``."""
    if seed == 0:
        return
    rng = np.random.default_rng(seed)
    y = sim.parcels.position[:, 1]
    y *= 1.0 + size * rng.standard_normal(y.size)


def run_one(name: str, out: Path) -> dict:
    """Run (or load the kept result of) one member of the ensemble."""
    path = out / "runs" / f"{name}.json"
    if path.exists():
        return json.loads(path.read_text())
    solve, seed = parse_name(name)
    cfg = dict(f4.QUICK, **f4.CASE_METHOD)
    c0 = time.process_time()
    r = f4.simulate_bank_jam(
        **cfg, integrator_options=dict(stick_slip_solve=solve),
        on_simulation=lambda sim: perturb_lateral_positions(sim, seed),
        progress=lambda s: print(f"[{name}] {s}", flush=True))
    rec = {k: float(r[k]) for k in KEPT if k != "cpu_time"}
    rec.update(name=name, solve=solve, seed=seed, cpu_time=time.process_time() - c0,
               perturbation=PERTURBATION if seed else 0.0)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(rec, indent=1))  # a kill keeps no half record
    return rec


def summary(records: list[dict]) -> dict:
    """Smallest, largest, mean and standard deviation (ddof 1) of each measure."""
    out = {}
    for m in MEASURES:
        v = np.array([r[m] for r in records], dtype=float)
        out[m] = dict(min=float(v.min()), max=float(v.max()), mean=float(v.mean()),
                      std=float(v.std(ddof=1)) if v.size > 1 else 0.0)
    out["runs"] = len(records)
    out["within_l2_target"] = int(sum(r["l2"] <= L2_TARGET for r in records))
    return out


def plot(records: list[dict], path: Path) -> Path:
    """The measures run by run: L2 and L-inf (%), mu_fit, rest time (h)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from riverice.analytic import pariset_hausser_coefficients

    mu_1, _ = pariset_hausser_coefficients(f4.QUICK["friction_angle_deg"],
                                           f4.QUICK["concentration"])
    names = [r["name"] for r in records]
    x = np.arange(len(records))
    fig, axes = plt.subplots(1, 3, figsize=(12.0, 3.8))
    ax = axes[0]
    ax.plot(x, [100 * r["l2"] for r in records], "o", label="L2")
    ax.plot(x, [100 * abs(r["near_boom_error"]) for r in records], "s", mfc="none",
            label="|near the boom|")
    ax.axhline(100 * L2_TARGET, color="k", ls="--", lw=1, label=f"target {100 * L2_TARGET:g} %")
    ax.set_ylabel("error against eq. 48, %")
    ax.set_ylim(0.0, 1.35 * max(6.0, 100 * max(r["l2"] for r in records)))
    ax.legend(fontsize=8, loc="upper left", ncol=3)  # above the points
    ax = axes[1]
    ax.plot(x, [r["mu_fit"] for r in records], "o")
    ax.axhline(mu_1, color="k", ls="--", lw=1, label=rf"eq. 48's $\mu_1$ = {mu_1:.3f}")
    ax.set_ylabel(r"best-fitting $\mu$")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(x, [r["sim_time"] / 3600.0 for r in records], "o")
    ax.set_ylabel("time at rest, h")
    for ax in axes:
        ax.set_xticks(x, names, rotation=45, ha="right", fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle("Quick Fig. 4 paper set, runs that differ by round-off only", fontsize=10)
    return save_figure(fig, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("fig4_roundoff_out"),
                        help="output folder (default: %(default)s)")
    parser.add_argument("--seeds", type=int, default=12,
                        help="perturbed runs besides the case and its bordered solve "
                             "(default: %(default)s)")
    args = parser.parse_args(argv)
    if args.seeds < 0:
        parser.error(f"--seeds = {args.seeds}; allowed: >= 0")
    args.output.mkdir(parents=True, exist_ok=True)
    records = []
    names = run_names(args.seeds)
    for i, name in enumerate(names, 1):
        print(f"run {i}/{len(names)}: {name}", flush=True)
        rec = run_one(name, args.output)
        records.append(rec)
        print(f"  L2 {100 * rec['l2']:.2f} %, mu_fit {rec['mu_fit']:.2f}, length "
              f"{100 * rec['length_error']:+.1f} %, near the boom "
              f"{100 * rec['near_boom_error']:+.1f} %, at rest {bool(rec['at_rest'])} "
              f"(t = {rec['sim_time']:.0f} s, {rec['cpu_time']:.0f} s CPU)", flush=True)
    stats = summary(records)
    (args.output / "fig4_roundoff.json").write_text(json.dumps(
        {"units": "errors and mu_fit dimensionless; sim_time s; cpu_time s",
         "perturbation": PERTURBATION, "summary": stats, "runs": records}, indent=1))
    fig = plot(records, args.output / "fig4_roundoff.png")
    for m in MEASURES:
        s = stats[m]
        print(f"{m:16s} min {s['min']:.4g}  max {s['max']:.4g}  mean {s['mean']:.4g}  "
              f"std {s['std']:.3g}")
    print(f"{stats['within_l2_target']} of {stats['runs']} runs within the 5 % L2 target; "
          f"wrote {args.output / 'fig4_roundoff.json'} and {fig}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
