"""``riverice sweep SCENARIO --vary KEY=V1,V2 ... [--scheduler ADDR] [--workers N] [--out DIR]``.

Runs every combination of the ``--vary`` values (cartesian product) on Dask: a
local cluster of ``--workers`` processes by default, or the scheduler at
``--scheduler`` (``tcp://host:8786``). One folder per member under ``--out``; a
summary table ``summary.csv`` and plot ``summary.png``; failed members are
listed with their error.

Every member's scenario is validated before anything runs (a bad key or value
exits with status 1, naming it). Re-running into the same ``--out`` skips the
members already complete, but only those that would run exactly what ran there
before; if a member's outputs were made with other settings the sweep is refused
(status 1, saying what differs) unless ``--overwrite`` replaces them.
"""

from __future__ import annotations

import argparse
import sys

HELP = "Run a parameter sweep of a scenario on Dask (every combination of --vary values)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """SCENARIO, --vary, --set, --member, --scheduler, --workers, --threads, --out, --overwrite."""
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
    parser.add_argument(
        "--design-load", type=float, default=None, metavar="N_PER_M",
        help="with --member static-jam: the boom's design load, N/m; a member is "
        "'retained' if its static boom load is at most this and the jam fits upstream of "
        "the boom (default: none, a 100 %% effective boom: 'retained' then only says the "
        "jam fits; a full run takes its design load from processes.boom_limit)",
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
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the outputs of members that the sweep folder holds from "
                        "a run with other settings (without it such a sweep is refused); "
                        "finished members with the same settings are still skipped")


def _where(args: argparse.Namespace) -> str:
    """Where the members run, as the banner says it."""
    if args.scheduler:
        return f"the Dask scheduler at {args.scheduler}"
    n = 1 if args.workers is None else args.workers
    if args.threads:
        return f"a local cluster of {n} thread(s) in this process"
    return f"a local cluster of {n} worker process(es)"


def run(args: argparse.Namespace) -> int:
    """Check every input, plan, run and summarise the sweep.

    Exit status 0 if every member succeeded, 4 if some failed; bad input (an
    invalid member scenario, ``--workers`` < 1, a sweep folder holding outputs of
    other settings without ``--overwrite``) raises ValueError (status 1) before
    anything is printed, run or written.
    """
    from pathlib import Path

    from riverice.scenario import ScenarioError, load_scenario
    from riverice.scenario.schema import unused_hydraulics_keys
    from riverice.sweep import (
        SweepFolderConflict,
        folder_conflicts,
        parse_vary,
        run_sweep,
        sweep_members,
    )
    from riverice.sweep.members import MEMBER_KINDS

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers}: must be an integer >= 1 "
                         "(the number of workers of the local cluster)")
    if args.design_load is not None:
        if args.member != "static-jam":
            raise ValueError("--design-load is for --member static-jam; a full run takes its "
                             "boom's design load from the scenario (processes.boom_limit)")
        if not args.design_load > 0:
            raise ValueError(f"--design-load {args.design_load!r}: allowed: a load > 0, N/m "
                             "(leave it out for a 100 % effective boom)")
    runs = args.member == "run"  # the static-jam quick look reads the keys its own way
    # (the static-jam quick look reads the current or the discharge, whatever the
    # hydrodynamics); fail early on a bad scenario
    scenario = load_scenario(args.scenario, args.overrides, warn_unused=runs)
    members = sweep_members([parse_vary(v) for v in args.vary])
    read_by_some: dict[str, bool] = {}  # varied [hydraulics] key -> a member's model reads it
    for m in members:  # as each member loads it (riverice.sweep.members), before any runs
        try:
            # (the varied keys are checked just below)
            member_scenario = load_scenario(args.scenario, [*args.overrides, *m.overrides],
                                            warn_unused=False)
        except ScenarioError as exc:
            raise type(exc)(f"sweep member {m.name}: {exc}", exc.key) from None
        method = member_scenario["methods"]["hydrodynamics"]
        varied = [k.split(".", 1)[1] for k, _ in m.parameters
                  if runs and k.startswith("hydraulics.")]
        unused = unused_hydraulics_keys(method, varied)
        for key in varied:
            read_by_some[key] = read_by_some.get(key, False) or key not in unused
    for key in (k for k, read in read_by_some.items() if not read):
        method = scenario["methods"]["hydrodynamics"]
        reader = unused_hydraulics_keys(method, [key]).get(key, "another method")
        raise ScenarioError(
            f"--vary hydraulics.{key}: scenario {scenario.name!r} uses methods."
            f"hydrodynamics = {method!r}, which does not read it (only {reader!r} does), "
            "so every member would be the same run; vary a key it reads, or set "
            f"methods.hydrodynamics={reader} with --set", f"hydraulics.{key}")
    out = Path(args.out) if args.out else Path("riverice-sweep") / scenario.name
    design = {} if args.design_load is None else {"design_load": args.design_load}
    function = MEMBER_KINDS[args.member](args.scenario, args.overrides, **design)
    plan = {"scenario": args.scenario, "vary": args.vary, "overrides": args.overrides,
            "member": args.member}
    conflicts = folder_conflicts(out, members, function, plan)
    if conflicts and not args.overwrite:
        raise SweepFolderConflict(
            out, conflicts,
            "Choose another --out, or pass --overwrite to replace the outputs of these "
            "members (finished members with unchanged settings are kept).")
    print(f"riverice: sweep of {scenario.name!r}: {len(members)} member(s) on {_where(args)} "
          f"into {out}")
    if args.member == "static-jam" and args.design_load is None:
        print("riverice: no --design-load: 'retained' says only that the static jam fits "
              "upstream of the boom (a 100 % effective boom)")
    if conflicts:
        names = ", ".join(c.name for c in conflicts)
        print(f"riverice: --overwrite: replacing the outputs of {len(conflicts)} member(s) made "
              f"with other settings: {names}")

    def progress(res) -> None:
        extra = f": {res.error}" if res.error else ""
        print(f"  {res.status:8s} {res.member.name}{extra}", flush=True)

    result = run_sweep(members, function, out, scheduler=args.scheduler, workers=args.workers,
                       processes=not args.threads, plan=plan, on_result=progress,
                       overwrite=args.overwrite)
    print(f"riverice: summary in {result.summary_csv} and {result.summary_png}")
    if result.failed:
        print(f"riverice: {len(result.failed)} of {len(members)} member(s) failed "
              "(see the summary's error column)", file=sys.stderr)
        return 4
    return 0
