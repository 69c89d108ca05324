"""Run the members of a sweep on Dask, one output folder each, skipping finished ones.

Layout of a sweep folder::

    <out>/sweep.json                 the plan: varied keys, members, member function
    <out>/<member name>/             one folder per member (the member function writes here)
    <out>/<member name>/MEMBER.json  what the member runs (its settings), written before it runs
    <out>/<member name>/COMPLETE.json  completion marker with the member's metrics (atomic)
    <out>/<member name>/FAILED.json    the error of a failed member (removed on success)
    <out>/summary.csv, summary.png   the summary table and plot (see riverice.sweep.summary)

A member counts as complete only when ``COMPLETE.json`` exists; it is written
atomically (temporary file + rename) after the member function returned, so a
member killed half-way is re-run next time and a finished one is never run twice.
Failed members are retried on a re-run.

A re-run into a folder that already holds a sweep first checks that every member
with outputs there would run exactly what ran before (:func:`folder_conflicts`:
the member function's ``settings``, stored in ``MEMBER.json``; for folders of
older versions what the member's outputs say, else the ``sweep.json`` plan). If
not, :func:`run_sweep` refuses before writing anything
(:class:`SweepFolderConflict`), unless ``overwrite`` is given, which replaces the
outputs of the members that differ.

The members run on a ``dask.distributed`` cluster: a :class:`LocalCluster` with
``workers`` single-threaded worker processes by default, or the scheduler at
``scheduler`` (``tcp://host:8786``) for a real cluster. The member function must
then be importable on the workers (a module-level function).
"""

from __future__ import annotations

import json
import math
import re
import shutil
import time as wallclock
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from riverice.io.atomic import atomic_write_text, ensure_writable_dir
from riverice.sweep.plan import SweepMember

#: File names of the markers inside a member folder.
COMPLETE_MARKER = "COMPLETE.json"
FAILED_MARKER = "FAILED.json"
#: File name of the record of what a member runs (:func:`member_settings`), in its folder.
MEMBER_RECORD = "MEMBER.json"
#: File name of the sweep's plan in the sweep folder.
PLAN_FILE = "sweep.json"

#: The metrics every summary row shows (SI units), in column order.
STANDARD_METRICS: tuple[tuple[str, str], ...] = (
    ("max_boom_load", "maximum boom load per unit width, N/m"),
    ("max_thickness", "maximum ice thickness, m"),
    ("stage_rise", "upstream water-stage rise over the ice-free stage, m"),
    ("retained", "all ice held by the boom (true/false)"),
)

MemberFunction = Callable[[SweepMember, Path], Mapping[str, Any]]
"""``fn(member, folder) -> metrics``: runs one member, writing its outputs in ``folder``.

It may also have a method ``settings(member) -> dict`` saying what the member runs
(e.g. its resolved scenario); a re-run then skips a finished member only if its
settings are unchanged (see :func:`folder_conflicts`).
"""


@dataclass
class MemberResult:
    """The outcome of one member.

    Attributes
    ----------
    member : SweepMember
        Which combination.
    status : str
        ``"complete"`` (ran now), ``"skipped"`` (complete before this run) or ``"failed"``.
    metrics : dict
        What the member function returned (``{}`` if it failed).
    error : str
        ``"ExceptionType: message"`` of a failure, else ``""``.
    wall_time : float
        Wall time of the member function, s (of the original run if skipped).
    """

    member: SweepMember
    status: str
    metrics: dict[str, Any] = field(default_factory=dict)
    error: str = ""
    wall_time: float = float("nan")

    @property
    def ok(self) -> bool:
        """True unless the member failed."""
        return self.status != "failed"


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalar
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    return str(value)


def _unjson(value: Any) -> Any:
    if value in ("nan", "inf", "-inf"):
        return float(value)
    return value


def read_marker(folder: Path) -> MemberResult | None:
    """The result stored in ``folder``'s completion marker, or None if not complete."""
    path = Path(folder) / COMPLETE_MARKER
    if not path.is_file():
        return None
    data = json.loads(path.read_text("utf-8"))
    member = SweepMember(int(data["index"]), tuple((k, v) for k, v in data["parameters"]))
    metrics = {k: _unjson(v) for k, v in data["metrics"].items()}
    return MemberResult(member, "skipped", metrics, "", float(_unjson(data["wall_time"])))


def run_member(
    function: MemberFunction, member: SweepMember, folder: str | Path, settings: Any = None
) -> MemberResult:
    """Run one member in ``folder`` (what each Dask task does); never raises.

    Skips a member whose completion marker exists. Otherwise writes ``settings``
    (if not None; see :func:`member_settings`) to ``MEMBER.json``, runs the
    member, and on success writes the marker atomically; on an exception writes
    ``FAILED.json`` with the error and its traceback and returns a ``"failed"`` result.
    """
    folder = Path(folder)
    done = read_marker(folder)
    if done is not None:
        return done
    folder.mkdir(parents=True, exist_ok=True)
    if settings is not None:
        record = {"index": member.index, "name": member.name,
                  "parameters": _jsonable(member.parameters), "settings": _jsonable(settings)}
        atomic_write_text(folder / MEMBER_RECORD, json.dumps(record, indent=2))
    started = wallclock.perf_counter()
    try:
        metrics = dict(function(member, folder))
    except Exception as exc:  # a member's failure is data, not a crash of the sweep
        wall = wallclock.perf_counter() - started
        error = f"{type(exc).__name__}: {exc}"
        atomic_write_text(
            folder / FAILED_MARKER,
            json.dumps(
                {
                    "index": member.index,
                    "parameters": _jsonable(member.parameters),
                    "error": error,
                    "traceback": traceback.format_exc(),
                    "wall_time": wall,
                },
                indent=2,
            ),
        )
        return MemberResult(member, "failed", {}, error, wall)
    wall = wallclock.perf_counter() - started
    record = {
        "index": member.index,
        "parameters": _jsonable(member.parameters),
        "metrics": _jsonable(metrics),
        "wall_time": wall,
    }
    atomic_write_text(folder / COMPLETE_MARKER, json.dumps(record, indent=2))
    (folder / FAILED_MARKER).unlink(missing_ok=True)
    return MemberResult(member, "complete", metrics, "", wall)


#: ``<module.Class object at 0x7f...>``: the default repr of an object; its address
#: differs from run to run, so names are compared without it.
_ADDRESS = re.compile(r"<([^<>]*?) object at 0x[0-9a-fA-F]+>")


def _function_name(function: Callable) -> str:
    """``module.qualname`` of a function, ``module.repr`` of a callable object (no address)."""
    name = f"{getattr(function, '__module__', '?')}.{getattr(function, '__qualname__', function)}"
    return _ADDRESS.sub(r"<\1 object>", name)


def member_settings(function: MemberFunction, member: SweepMember) -> Any:
    """What ``member`` runs, from ``function.settings(member)``, as plain JSON data.

    Parameters
    ----------
    function : callable
        The member function; its optional method ``settings(member)`` describes the run
        (for :class:`~riverice.sweep.members.ScenarioMember`: the resolved scenario).
    member : SweepMember
        Which combination.

    Returns
    -------
    dict or None
        None if the function has no ``settings`` method or it raised (an invalid
        scenario, for example: the member then fails with that error when it runs).
    """
    settings = getattr(function, "settings", None)
    if not callable(settings):
        return None
    try:
        value = settings(member)
    except Exception:  # the member reports the same error as its failure when it runs
        return None
    return json.loads(json.dumps(_jsonable(value)))


def recorded_settings(function: MemberFunction, member: SweepMember, folder: str | Path) -> Any:
    """What the outputs in a member's ``folder`` were made with, as plain JSON data.

    The settings stored in the folder's ``MEMBER.json``; for a folder without one (made
    by an older version), what the member function's optional method
    ``settings_in(member, folder)`` reads from the member's own outputs (for
    :class:`~riverice.sweep.members.ScenarioMember`: the resolved ``scenario.toml``).

    Parameters
    ----------
    function : callable
        The member function.
    member : SweepMember
        Which combination.
    folder : path
        The member's folder.

    Returns
    -------
    dict or None
        None if nothing in the folder says.
    """
    folder = Path(folder)
    record = _read_json(folder / MEMBER_RECORD)
    if isinstance(record, dict) and record.get("settings") is not None:
        return record["settings"]
    recover = getattr(function, "settings_in", None)
    if not callable(recover):
        return None
    try:
        value = recover(member, folder)
    except Exception:  # an unreadable record is no record
        return None
    return None if value is None else json.loads(json.dumps(_jsonable(value)))


@dataclass(frozen=True)
class MemberConflict:
    """A member whose folder holds outputs made with other settings than the sweep's.

    Attributes
    ----------
    name : str
        The member (its folder name).
    differences : tuple of str
        ``"key: old -> new"`` for each setting that differs.
    """

    name: str
    differences: tuple[str, ...]


def describe_conflicts(
    folder: str | Path, conflicts: Sequence[MemberConflict], hint: str | None = None
) -> str:
    """The message of a :class:`SweepFolderConflict`: the folder, the members, what differs.

    Parameters
    ----------
    folder : path
        The sweep folder.
    conflicts : sequence of MemberConflict
        From :func:`folder_conflicts`; members with the same differences are listed
        together (at most 5 names and 6 differences each, then a count).
    hint : str, optional
        Ends the message; default: how to resolve it with :func:`run_sweep`.

    Returns
    -------
    str
    """
    if hint is None:
        hint = ("Choose another sweep folder, or pass overwrite=True to replace the "
                "outputs of these members.")
    groups: dict[tuple[str, ...], list[str]] = {}
    for c in conflicts:
        groups.setdefault(c.differences, []).append(c.name)
    parts = []
    for diffs, names in groups.items():
        shown = ", ".join(names[:5]) + (f" and {len(names) - 5} more" if len(names) > 5 else "")
        what = "; ".join(diffs[:6])
        if len(diffs) > 6:
            what += f"; and {len(diffs) - 6} more difference(s)"
        parts.append(f"{shown} ({what})")
    return (
        f"sweep folder {str(folder)!r} already holds outputs of {len(conflicts)} member(s) "
        f"made with other settings than this sweep's: {'; '.join(parts)}. Nothing was run "
        f"or written. {hint}"
    )


class SweepFolderConflict(ValueError):
    """The sweep folder holds members' outputs made with other settings (see :func:`run_sweep`).

    Attributes
    ----------
    folder : Path
        The sweep folder.
    conflicts : list of MemberConflict
        The members that differ and how.
    """

    def __init__(self, folder: str | Path, conflicts: Sequence[MemberConflict],
                 hint: str | None = None) -> None:
        self.folder = Path(folder)
        self.conflicts = list(conflicts)
        super().__init__(describe_conflicts(folder, self.conflicts, hint))


#: ``sweep.json`` entries that may change between runs of the same settings (a sweep
#: extended by more values keeps its finished members).
_PLAN_FREE = ("members", "vary")


def _plan_record(function: MemberFunction, members: Sequence[SweepMember],
                 plan: Mapping[str, Any] | None) -> dict[str, Any]:
    return json.loads(json.dumps(_jsonable({
        "function": _function_name(function),
        "members": [{"name": m.name, "parameters": m.parameters} for m in members],
        **dict(plan or {}),
    })))


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text("utf-8"))
    except (OSError, ValueError):  # missing, unreadable or not JSON: no record
        return None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict) and value:
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix or "settings": value}


def _new_key_at_default(key: str, value: Any) -> bool:
    """Whether dotted ``key`` ends in a scenario ``section.key`` whose default ``value`` is."""
    from riverice.scenario.schema import SCHEMA

    parts = key.split(".")
    if len(parts) < 2 or parts[-2] not in SCHEMA or parts[-1] not in SCHEMA[parts[-2]]:
        return False
    default = SCHEMA[parts[-2]][parts[-1]].default
    return value == default or (isinstance(default, list) and list(value or []) == default)


def _differences(old: Any, new: Any) -> tuple[str, ...]:
    """``"key: old -> new"`` for each dotted key whose value differs (new's order first)."""
    a, b = _flatten(old), _flatten(new)
    out = []
    for key in [*b, *(k for k in a if k not in b)]:
        if key not in a and _new_key_at_default(key, b[key]):
            continue  # a key a later version added, at its default: the same run
        if key not in a:
            out.append(f"{key}: (not set) -> {_short(b[key])}")
        elif key not in b:
            out.append(f"{key}: {_short(a[key])} -> (not set)")
        elif a[key] != b[key]:
            out.append(f"{key}: {_short(a[key])} -> {_short(b[key])}")
    return tuple(out)


def _has_outputs(folder: Path) -> bool:
    """True if ``folder`` holds anything but a failure marker (outputs, a checkpoint)."""
    return folder.is_dir() and any(p.name != FAILED_MARKER for p in folder.iterdir())


def _conflicts(out: Path, members: Sequence[SweepMember], function: MemberFunction,
               plan: Mapping[str, Any] | None, settings: Mapping[int, Any]) -> list[MemberConflict]:
    if not out.is_dir():
        return []
    stored = _read_json(out / PLAN_FILE)
    stored = stored if isinstance(stored, dict) else None
    if stored is not None and isinstance(stored.get("function"), str):  # of an older version
        stored["function"] = _ADDRESS.sub(r"<\1 object>", stored["function"])
    new_plan = _plan_record(function, members, plan)
    found = []
    for m in members:
        folder = out / m.name
        if not _has_outputs(folder):
            continue
        old = recorded_settings(function, m, folder)
        new = settings.get(m.index)
        if old is not None and new is not None:
            diffs = _differences(old, new)
        elif stored is not None:  # a folder of an older version: compare the plans
            diffs = _differences({k: v for k, v in stored.items() if k not in _PLAN_FREE},
                                 {k: v for k, v in new_plan.items() if k not in _PLAN_FREE})
        else:
            diffs = (f"no {MEMBER_RECORD} or {PLAN_FILE} says what its outputs were made with",)
        if diffs:
            found.append(MemberConflict(m.name, diffs))
    return found


def folder_conflicts(
    out: str | Path,
    members: Sequence[SweepMember],
    function: MemberFunction,
    plan: Mapping[str, Any] | None = None,
) -> list[MemberConflict]:
    """The members whose folders in ``out`` hold outputs made with other settings.

    A member folder holding anything but ``FAILED.json`` is compared with what the
    member would run now: :func:`recorded_settings` with :func:`member_settings`;
    where either is missing (a folder of an older version that the member
    function cannot read, a member function without ``settings``), the stored ``sweep.json``
    (member function and ``plan``, except the member list and ``vary``) with this
    sweep's; with neither record, the member conflicts. Reads only.

    Parameters
    ----------
    out : path
        The sweep folder.
    members, function, plan
        As for :func:`run_sweep`.

    Returns
    -------
    list of MemberConflict
        Empty if every member may be skipped (finished) or continued as it is.
    """
    settings = {m.index: member_settings(function, m) for m in members}
    return _conflicts(Path(out).expanduser(), members, function, plan, settings)


@dataclass
class SweepResult:
    """All members' outcomes and where the summary went.

    Attributes
    ----------
    folder : Path
        The sweep folder.
    results : list of MemberResult
        In member order.
    summary_csv, summary_png : Path or None
        The summary files (None if not written).
    """

    folder: Path
    results: list[MemberResult]
    summary_csv: Path | None = None
    summary_png: Path | None = None

    @property
    def failed(self) -> list[MemberResult]:
        """The failed members."""
        return [r for r in self.results if r.status == "failed"]


def _client(scheduler: str | None, workers: int | None, processes: bool):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    n = 1 if workers is None else int(workers)
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=processes,
        dashboard_address=None,
        silence_logs=40,
    )
    return Client(cluster), cluster


def run_sweep(
    members: Sequence[SweepMember],
    function: MemberFunction,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    processes: bool = True,
    summary: bool = True,
    plan: Mapping[str, Any] | None = None,
    on_result: Callable[[MemberResult], None] | None = None,
    overwrite: bool = False,
) -> SweepResult:
    """Run every member (on Dask) into ``out/<member name>`` and write the summary.

    Parameters
    ----------
    members : sequence of SweepMember
        From :func:`riverice.sweep.sweep_members`.
    function : callable
        ``function(member, folder) -> metrics`` (see :data:`MemberFunction`);
        module-level, so that worker processes can import it.
    out : path
        Sweep folder (created; must be writable).
    scheduler : str, optional
        Address of a running Dask scheduler; default: a local cluster.
    workers : int, optional
        Worker processes of the local cluster (default 1); ignored with ``scheduler``.
    processes : bool
        Local cluster with worker processes (True) or threads in this process.
    summary : bool
        Write ``summary.csv`` and ``summary.png``.
    plan : mapping, optional
        Extra facts stored in ``sweep.json`` (e.g. the scenario and ``--vary`` items).
    on_result : callable, optional
        Called with each :class:`MemberResult` as it arrives (progress output).
    overwrite : bool
        Replace (delete, then run again) the folders of members that hold outputs made
        with other settings (:func:`folder_conflicts`) instead of refusing.

    Returns
    -------
    SweepResult

    Raises
    ------
    ValueError
        If ``workers`` < 1.
    SweepFolderConflict
        If ``out`` holds outputs of members made with other settings and ``overwrite``
        is false; raised before anything is run or written (``sweep.json`` included).
    PermissionError
        If ``out`` cannot be written.
    """
    if workers is not None and int(workers) < 1:
        raise ValueError(f"workers = {workers!r}; must be an integer >= 1")
    out = Path(out).expanduser()
    settings = {m.index: member_settings(function, m) for m in members}
    conflicts = _conflicts(out, members, function, plan, settings)
    if conflicts and not overwrite:
        raise SweepFolderConflict(out, conflicts)
    out = ensure_writable_dir(out, "sweep folder")
    for c in conflicts:  # overwrite: these members run again from an empty folder
        shutil.rmtree(out / c.name)
    atomic_write_text(out / PLAN_FILE,
                      json.dumps(_plan_record(function, members, plan), indent=2))
    results: dict[int, MemberResult] = {}
    todo = []
    for m in members:
        done = read_marker(out / m.name)
        if done is not None:
            results[m.index] = done
            if on_result:
                on_result(done)
        else:
            todo.append(m)
    if todo:
        from dask.distributed import as_completed

        client, cluster = _client(scheduler, workers, processes)
        try:
            futures = {
                client.submit(run_member, function, m, str(out / m.name), settings[m.index],
                              pure=False, key=f"riverice-sweep-{m.index}-{m.name}"): m
                for m in todo
            }
            for fut in as_completed(list(futures)):
                m = futures[fut]
                try:
                    res = fut.result()
                except Exception as exc:  # worker died, unpicklable function, ...
                    res = MemberResult(m, "failed", {}, f"{type(exc).__name__}: {exc}")
                results[m.index] = res
                if on_result:
                    on_result(res)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    ordered = [results[m.index] for m in members]
    result = SweepResult(out, ordered)
    if summary:
        from riverice.sweep.summary import write_summary

        result.summary_csv, result.summary_png = write_summary(ordered, out)
    return result
