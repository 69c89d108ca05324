"""Run the members of a sweep on Dask, one output folder each, skipping finished ones.

Layout of a sweep folder::

    <out>/sweep.json                 the plan: varied keys, members, member function
    <out>/<member name>/             one folder per member (the member function writes here)
    <out>/<member name>/COMPLETE.json  completion marker with the member's metrics (atomic)
    <out>/<member name>/FAILED.json    the error of a failed member (removed on success)
    <out>/summary.csv, summary.png   the summary table and plot (see riverice.sweep.summary)

A member counts as complete only when ``COMPLETE.json`` exists; it is written
atomically (temporary file + rename) after the member function returned, so a
member killed half-way is re-run next time and a finished one is never run twice.
Failed members are retried on a re-run.

The members run on a ``dask.distributed`` cluster: a :class:`LocalCluster` with
``workers`` single-threaded worker processes by default, or the scheduler at
``scheduler`` (``tcp://host:8786``) for a real cluster. The member function must
then be importable on the workers (a module-level function).
"""

from __future__ import annotations

import json
import math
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

#: The metrics every summary row shows (SI units), in column order.
STANDARD_METRICS: tuple[tuple[str, str], ...] = (
    ("max_boom_load", "maximum boom load per unit width, N/m"),
    ("max_thickness", "maximum ice thickness, m"),
    ("stage_rise", "upstream water-stage rise over the ice-free stage, m"),
    ("retained", "all ice held by the boom (true/false)"),
)

MemberFunction = Callable[[SweepMember, Path], Mapping[str, Any]]
"""``fn(member, folder) -> metrics``: runs one member, writing its outputs in ``folder``."""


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


def run_member(function: MemberFunction, member: SweepMember, folder: str | Path) -> MemberResult:
    """Run one member in ``folder`` (what each Dask task does); never raises.

    Skips a member whose completion marker exists. On success writes the
    marker atomically; on an exception writes ``FAILED.json`` with the error
    and its traceback and returns a ``"failed"`` result.
    """
    folder = Path(folder)
    done = read_marker(folder)
    if done is not None:
        return done
    folder.mkdir(parents=True, exist_ok=True)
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


def _function_name(function: Callable) -> str:
    return f"{getattr(function, '__module__', '?')}.{getattr(function, '__qualname__', function)}"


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

    Returns
    -------
    SweepResult
    """
    if workers is not None and int(workers) < 1:
        raise ValueError(f"workers = {workers!r}; must be an integer >= 1")
    out = ensure_writable_dir(out, "sweep folder")
    atomic_write_text(
        out / "sweep.json",
        json.dumps(
            _jsonable(
                {
                    "function": _function_name(function),
                    "members": [{"name": m.name, "parameters": m.parameters} for m in members],
                    **dict(plan or {}),
                }
            ),
            indent=2,
        ),
    )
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
                client.submit(run_member, function, m, str(out / m.name), pure=False,
                              key=f"riverice-sweep-{m.index}-{m.name}"): m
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
