"""Parameter sweeps: run every combination of scenario values on Dask.

>>> from riverice.sweep import parse_vary, sweep_members, run_sweep, StaticJamMember
>>> members = sweep_members([parse_vary("hydraulics.discharge=566,850")])
>>> result = run_sweep(members, StaticJamMember("missouri"), "out")  # doctest: +SKIP

* :mod:`riverice.sweep.plan` -- ``--vary`` parsing, members (cartesian product), names;
* :mod:`riverice.sweep.engine` -- running members on a Dask cluster, completion markers,
  skip-on-rerun (only of members whose settings are unchanged), failures kept as data;
* :mod:`riverice.sweep.summary` -- the summary table (CSV) and plot (PNG);
* :mod:`riverice.sweep.members` -- ready-made member functions;
* :mod:`riverice.sweep.metrics` -- the standard metrics observer.
"""

from riverice.sweep.engine import (
    COMPLETE_MARKER,
    FAILED_MARKER,
    MEMBER_RECORD,
    STANDARD_METRICS,
    MemberConflict,
    MemberResult,
    SweepFolderConflict,
    SweepResult,
    folder_conflicts,
    member_settings,
    read_marker,
    run_member,
    run_sweep,
)
from riverice.sweep.members import ScenarioMember, StaticJamMember
from riverice.sweep.metrics import RunMetrics
from riverice.sweep.plan import (
    KEY_ALIASES,
    SweepMember,
    canonical_key,
    parse_vary,
    sweep_members,
)
from riverice.sweep.summary import summary_rows, write_summary

__all__ = [
    "COMPLETE_MARKER",
    "FAILED_MARKER",
    "KEY_ALIASES",
    "MEMBER_RECORD",
    "STANDARD_METRICS",
    "MemberConflict",
    "MemberResult",
    "RunMetrics",
    "ScenarioMember",
    "StaticJamMember",
    "SweepFolderConflict",
    "SweepMember",
    "SweepResult",
    "canonical_key",
    "folder_conflicts",
    "member_settings",
    "parse_vary",
    "read_marker",
    "run_member",
    "run_sweep",
    "summary_rows",
    "sweep_members",
    "write_summary",
]
