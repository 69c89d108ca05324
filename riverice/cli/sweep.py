"""``riverice sweep SCENARIO --vary KEY=V1,V2 ... [--scheduler ADDR] [--workers N] [--out DIR]``.

Runs every combination of the ``--vary`` values (cartesian product) on Dask: a
local cluster of ``--workers`` processes by default, or the scheduler at
``--scheduler`` (``tcp://host:8786``). One folder per member under ``--out``; a
summary table ``summary.csv`` and plot ``summary.png``; failed members are
listed with their error; re-running skips the members already complete.
"""

from __future__ import annotations

import argparse
import sys

HELP = "Run a parameter sweep of a scenario on Dask (every combination of --vary values)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """SCENARIO, --vary, --set, --member, --scheduler, --workers, --threads, --out."""
    from riverice.sweep.members import MEMBER_KINDS

    parser.add_argument("scenario", help="built-in scenario name or path to a TOML file")
    parser.add_argument(
        "--vary", action="append", default=[], metavar="KEY=V1,V2,...",
        help="a scenario key and its values, e.g. --vary hydraulics.discharge=400,566,850 "
        "(repeatable; aliases: flow.discharge, ice.manning)",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
        help="override a scenario key for every member (repeatable)",
    )
    parser.add_argument(
        "--member", choices=sorted(MEMBER_KINDS), default="run",
        help="what each member runs: 'run' = the full simulation, 'static-jam' = the 1-D "
        "static jam quick look (default: %(default)s)",
    )
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="Dask scheduler address (default: a local cluster)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="worker processes of the local cluster (default 1)")
    parser.add_argument("--threads", action="store_true",
                        help="local cluster of threads in this process instead of worker "
                        "processes (quick looks; members must release the GIL to overlap)")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="sweep folder (default: ./riverice-sweep/<scenario name>)")


def run(args: argparse.Namespace) -> int:
    """Plan, run and summarise the sweep; exit 0 if every member succeeded, 4 otherwise."""
    from pathlib import Path

    from riverice.scenario import load_scenario
    from riverice.sweep import parse_vary, run_sweep, sweep_members
    from riverice.sweep.members import MEMBER_KINDS

    scenario = load_scenario(args.scenario, args.overrides)  # fail early on a bad scenario
    members = sweep_members([parse_vary(v) for v in args.vary])
    out = Path(args.out) if args.out else Path("riverice-sweep") / scenario.name
    function = MEMBER_KINDS[args.member](args.scenario, args.overrides)
    where = args.scheduler or f"a local cluster of {args.workers or 1} worker(s)"
    print(f"riverice: sweep of {scenario.name!r}: {len(members)} member(s) on {where} into {out}")

    def progress(res) -> None:
        extra = f": {res.error}" if res.error else ""
        print(f"  {res.status:8s} {res.member.name}{extra}", flush=True)

    result = run_sweep(members, function, out, scheduler=args.scheduler, workers=args.workers,
                       processes=not args.threads,
                       plan={"scenario": args.scenario, "vary": args.vary,
                             "overrides": args.overrides, "member": args.member},
                       on_result=progress)
    print(f"riverice: summary in {result.summary_csv} and {result.summary_png}")
    if result.failed:
        print(f"riverice: {len(result.failed)} of {len(members)} member(s) failed "
              "(see the summary's error column)", file=sys.stderr)
        return 4
    return 0
