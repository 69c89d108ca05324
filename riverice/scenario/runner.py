"""Run a scenario into an output folder, resume it from a checkpoint, report failures.

Output folder layout (all files written atomically)::

    <out>/scenario.toml              the resolved scenario (re-run it to reproduce)
    <out>/snapshots/snapshot_<step>.nc   netCDF snapshots (see riverice.io.snapshot)
    <out>/timeseries.nc              ice volumes and boom loads over time
    <out>/checkpoints/checkpoint_<step>.pkl   the newest checkpoints (riverice resume)
    <out>/vtk/                       ParaView files, if output.vtk = true
    <out>/figures/*.png              the standard figures, if output.figures = true
    <out>/summary.txt                what ran, how long, where the files are
    <out>/FAILED.txt                 only if the run failed: the diagnosis

The loop is: ``observer.start`` for every observer, then repeat ``sim.step()``
(its ``max_dt`` bounded by ``time.max_dt``, the boundary treatment's own limit
and the time left), apply ``sim.processes``, check the state, and call every
observer, until ``time.end`` or ``time.max_steps`` is reached or the ice is at
rest (``time.rest_speed``), then ``observer.finish``. Observers never change
the time step, so output and checkpoint settings cannot change the results,
and a run resumed from a checkpoint repeats the uninterrupted run's
arithmetic exactly.
"""

from __future__ import annotations

import inspect
import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from riverice.io.atomic import atomic_write_text, ensure_writable_dir, remove_stale_temporaries
from riverice.io.checkpoint import list_checkpoints, load_checkpoint
from riverice.io.state import sim_dt, sim_step, sim_time
from riverice.observers import (
    CheckpointObserver,
    ProgressObserver,
    SnapshotObserver,
    TimeSeriesObserver,
    finite_state_problem,
    restore_observers,
)
from riverice.plotting import STANDARD_FIGURES
from riverice.scenario.load import RESOLVED_NAME, Scenario


class RunInterrupted(KeyboardInterrupt):
    """A run stopped by the user (Ctrl-C) between two steps, with a checkpoint of the last.

    Attributes
    ----------
    folder : Path
        The run's output folder (``riverice resume`` it).
    step : int
        The last complete step.
    time : float
        Its simulated time, s.
    checkpoint : Path or None
        The checkpoint written of that step (None if writing it failed).
    """

    def __init__(self, folder: Path, step: int, time: float, checkpoint: Path | None) -> None:
        super().__init__(f"interrupted after step {step} (t = {time:.6g} s)")
        self.folder = folder
        self.step = step
        self.time = time
        self.checkpoint = checkpoint


class _InterruptRequest:
    """While active (main thread only), a first Ctrl-C only sets :attr:`requested`.

    The loop then stops after the step in progress, so that no step is cut in half (a
    KeyboardInterrupt inside a compiled kernel surfaces as a SystemError, and inside
    the netCDF library's close it can hang); a second Ctrl-C interrupts at once.
    """

    def __init__(self) -> None:
        self.requested = False
        self._previous: Any = None
        self._active = False

    def _handler(self, signum: int, frame: Any) -> None:
        if self.requested:  # the second Ctrl-C: the user means now
            raise KeyboardInterrupt
        self.requested = True
        import sys

        print("\nriverice: stopping after this step (Ctrl-C again to stop at once) ...",
              file=sys.stderr, flush=True)

    def __enter__(self) -> _InterruptRequest:
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handler)
            self._active = True
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._active:
            import signal

            signal.signal(signal.SIGINT, self._previous)
            self._active = False


class SimulationFailure(RuntimeError):
    """A run stopped by a numerical or physical failure; the message is the diagnosis.

    Attributes
    ----------
    step : int
        Step at which the failure was detected.
    time : float
        Simulated time, s.
    snapshot : Path or None
        The last snapshot written on failure.
    """

    def __init__(self, message: str, step: int, time: float, snapshot: Path | None) -> None:
        super().__init__(message)
        self.step = step
        self.time = time
        self.snapshot = snapshot


@dataclass
class RunResult:
    """What a run produced.

    Attributes
    ----------
    folder : Path
        The output folder.
    simulation : object
        The simulation in its final state.
    steps : int
        Steps taken in total (including those before a resume).
    time : float
        Final simulated time, s.
    wall_time : float
        Wall-clock time of this invocation, s.
    files : dict
        Main outputs by kind.
    resumed_from : int or None
        The checkpoint's step if this invocation resumed a run, else None.
    """

    folder: Path
    simulation: Any
    steps: int
    time: float
    wall_time: float
    files: dict[str, Any] = field(default_factory=dict)
    resumed_from: int | None = None


#: What a run writes into its folder (glob patterns relative to it): what ``overwrite``
#: removes, and what marks a folder as holding a run. Nothing else there is touched.
RUN_OUTPUTS = (RESOLVED_NAME, "summary.txt", "FAILED.txt", "timeseries.nc",
               "snapshots/snapshot_*.nc", "snapshots/failure_*.nc", "checkpoints/checkpoint_*.pkl",
               "vtk/*.vtu", "vtk/*.vtp", "vtk/*.pvd",
               *(f"figures/{name}" for name in STANDARD_FIGURES))


class RunAlreadyFinished(ValueError):
    """``resume`` without a new end or step limit on a run that already reached its own."""


class OutputFolderInUse(ValueError):
    """The output folder already holds a run (``riverice run --overwrite`` replaces it)."""


def existing_outputs(folder: str | Path) -> list[Path]:
    """The files of an earlier run in ``folder`` (:data:`RUN_OUTPUTS`), sorted.

    Parameters
    ----------
    folder : str or Path
        An output folder (it need not exist).

    Returns
    -------
    list of Path
        The run's own files found there; nothing else in the folder is listed.
    """
    folder = Path(folder)
    found: set[Path] = set()
    for pattern in RUN_OUTPUTS:
        found.update(p for p in folder.glob(pattern) if p.is_file())
    return sorted(found)


def _claim_folder(folder: Path, overwrite: bool, check_only: bool = False) -> None:
    """Refuse a folder holding a run, or (``overwrite``) remove that run's files only.

    A folder with nothing but a resolved scenario (a run whose set-up failed) holds no
    results: it is taken over without asking. ``check_only``: refuse, but remove
    nothing (the check before the set-up, which may still fail).
    """
    old = existing_outputs(folder)
    if not old:
        return
    results = [p for p in old if p.name not in (RESOLVED_NAME, "FAILED.txt")]
    if results and not overwrite:
        checkpoints = [p for p in old if p.parent.name == "checkpoints"]
        newest = f", newest checkpoint {checkpoints[-1].name}" if checkpoints else ""
        raise OutputFolderInUse(
            f"output folder {str(folder)!r} already holds a run ({len(old)} files{newest}); "
            f"continue it with `riverice resume '{folder}'`, choose another folder with --out, "
            "or pass "
            "--overwrite to replace it (only the run's own files are removed)")
    if check_only:
        return
    for path in old:
        path.unlink(missing_ok=True)


def default_output_folder(scenario: Scenario) -> Path:
    """``output.directory`` if set, else ``./riverice-output/<scenario.name>``."""
    given = scenario["output"]["directory"]
    return Path(given) if given else Path("riverice-output") / scenario.name


def build_simulation(scenario: Scenario) -> Any:
    """Build the coupled simulation a scenario describes (see :mod:`riverice.scenario.build`)."""
    from riverice.scenario.build import build_simulation as build

    return build(scenario)


def make_observers(
    data: dict[str, Any], folder: Path, progress: bool, stream: Any = None
) -> list[Any]:
    """The standard observers of a run, in their fixed order (checkpoint last)."""
    t, out = data["time"], data["output"]
    observers: list[Any] = [ProgressObserver(t["end"], stream=stream, disable=not progress)]
    if out["snapshots"]:
        observers.append(SnapshotObserver(folder, t["output_interval"], data, vtk=out["vtk"]))
    sample = min(t["output_interval"], t["end"]) / 10.0
    observers.append(
        TimeSeriesObserver(folder / "timeseries.nc", sample, rho_ice=data["ice"]["density"])
    )
    observers.append(
        CheckpointObserver(
            folder / "checkpoints",
            t["checkpoint_interval"],
            scenario=data,
            keep=out["checkpoints_kept"],
        )
    )
    observers[-1].observers = observers
    return observers


def _bank_problem(sim: Any, data: dict[str, Any]) -> str | None:
    geo = data["geometry"]
    if geo.get("left_bank") is not None:
        return None
    y = sim.parcels.position[:, 1]
    width = float(geo["width"])
    outside = (y < 0.0) | (y > width)
    if outside.any():
        k = int(np.argmax(outside))
        return (
            f"parcel {k} (id {int(sim.parcels.ids[k])}) is at y = {y[k]:.4g} m, outside the "
            f"banks y in [0, {width}] m"
        )
    return None


def _likely_cause(sim: Any, data: dict[str, Any], what: str) -> str:
    dt = sim_dt(sim)
    causes = []
    if "NegativeDepthError" in what or "wetting and drying is not supported" in what:
        return ("the water model's depth turned negative (it does not wet and dry): ice "
                "grounded or packed thick where the water is shallow, a stage near the bed, "
                "or a flow the mesh does not resolve; a finer hydraulics.mesh_spacing, a "
                "higher stage, or less ice at the place named may carry it")
    if "AttributeError" in what:
        return ("an object lacks an attribute this version reads: if the run was resumed "
                "from a checkpoint of an older version, rerun it from the start; otherwise a "
                "plug-in's or riverice's own bug (the message names the attribute)")
    if "outside the banks" in what:
        causes.append(
            "parcels leaving through a bank: the time step is too large for the boundary "
            "treatment (speed * dt comparable to the smoothing length) or the boundary "
            'method lets parcels cross (try methods.boundary = "images")'
        )
    else:
        causes.append(
            f"the time step (last dt = {dt:.4g} s) is above the stability limit: lower "
            "time.courant or set time.max_dt"
        )
        causes.append("a parcel with (nearly) no neighbours or a vanishing smoothing length")
    return "; or ".join(causes)


def _fail(
    sim: Any, data: dict[str, Any], folder: Path, what: str, cause: str | None = None
) -> SimulationFailure:
    from riverice.io.snapshot import write_snapshot

    step, t = sim_step(sim), sim_time(sim)
    cause = cause or _likely_cause(sim, data, what)
    message = (
        f"run failed at step {step}, simulated time t = {t:.6g} s: {what}. Likely cause: {cause}."
    )
    snap = None
    try:
        (folder / "snapshots").mkdir(parents=True, exist_ok=True)
        snap = write_snapshot(
            folder / "snapshots" / f"failure_{step:09d}.nc", sim, data, attrs={"error": message}
        )
        message += f" Last state written to {snap}."
    except Exception as exc:  # the diagnosis matters more than the snapshot
        message += f" (Writing the failure snapshot failed too: {exc}.)"
    atomic_write_text(folder / "FAILED.txt", message + "\n")
    return SimulationFailure(message, step, t, snap)


def _at_rest(sim: Any, rest_speed: float) -> bool:
    """Every parcel slower than ``rest_speed`` (m/s)."""
    v = sim.parcels.velocity
    return bool(v.shape[0] == 0 or np.hypot(v[:, 0], v[:, 1]).max() < rest_speed)


def _loop(sim: Any, data: dict[str, Any], folder: Path, observers: list[Any]) -> None:
    for obs in observers:
        getattr(obs, "start", lambda s: None)(sim)
    interrupt = _InterruptRequest()
    try:
        with interrupt:
            _steps(sim, data, folder, observers, interrupt)
    except RunInterrupted:
        raise  # stopped cleanly after a step, checkpointed (_interrupted)
    except KeyboardInterrupt:
        # A second Ctrl-C (or one before the loop): no checkpoint, the state may be
        # half-updated; the last periodic checkpoint is complete and resume continues it.
        for obs in observers:
            if isinstance(obs, ProgressObserver):
                obs.finish(sim)
        raise
    for obs in observers:
        getattr(obs, "finish", lambda s: None)(sim)


def _steps(sim: Any, data: dict[str, Any], folder: Path, observers: list[Any],
           interrupt: _InterruptRequest) -> None:
    """The step loop of :func:`_loop`; stops cleanly after a step when interrupted."""
    end = float(data["time"]["end"])
    max_steps = int(data["time"]["max_steps"])
    max_dt = data["time"].get("max_dt")
    takes_max_dt = "max_dt" in inspect.signature(sim.step).parameters
    rest_speed = float(data["time"].get("rest_speed", 0.0))
    rest_after = float(data["time"].get("rest_after", 0.0))
    boundary_cap = getattr(getattr(sim, "boundary", None), "max_time_step", None)
    walls = getattr(getattr(sim, "channel", None), "walls", None)
    while sim_time(sim) < end * (1.0 - 1e-12) and (max_steps == 0 or sim_step(sim) < max_steps):
        try:
            if takes_max_dt:
                # the last step lands on the end time (as Simulation.run does)
                limit = end - sim_time(sim)
                if max_dt is not None:
                    limit = min(limit, max_dt)
                if callable(boundary_cap) and walls is not None:
                    # e.g. a stiff repulsive wall has its own step limit
                    limit = min(limit, boundary_cap(sim.parcels, walls))
                sim.step(max_dt=limit)
            else:
                sim.step()
            for process in getattr(sim, "processes", ()):
                process(sim)
        except Exception as exc:  # any failure inside a step gets a diagnosis
            if isinstance(exc.__context__, KeyboardInterrupt):
                # Ctrl-C inside a compiled kernel surfaces as a SystemError
                raise KeyboardInterrupt from exc
            raise _fail(sim, data, folder, f"{type(exc).__name__}: {exc}") from exc
        problem = finite_state_problem(sim) or _bank_problem(sim, data)
        if problem is None and not (np.isfinite(sim_time(sim)) and sim_dt(sim) != 0.0):
            problem = f"the simulated time became {sim_time(sim)!r} (dt = {sim_dt(sim)!r} s)"
        if problem:
            raise _fail(sim, data, folder, problem)
        for obs in observers:
            obs(sim)
        finished = (sim_time(sim) >= end * (1.0 - 1e-12)
                    or (max_steps and sim_step(sim) >= max_steps))
        if interrupt.requested and not finished:  # at the last step: finish as usual
            raise _interrupted(sim, folder, observers)
        if rest_speed > 0 and sim_time(sim) > rest_after and _at_rest(sim, rest_speed):
            break


def _interrupted(sim: Any, folder: Path, observers: list[Any]) -> RunInterrupted:
    """Checkpoint the step just completed and describe the interruption."""
    checkpoint = None
    for obs in observers:
        if isinstance(obs, CheckpointObserver):
            checkpoint = obs.save_now(sim)
        if isinstance(obs, ProgressObserver):
            obs.finish(sim)
    return RunInterrupted(folder, sim_step(sim), sim_time(sim), checkpoint)


def run_loop(sim: Any, data: dict[str, Any], folder: str | Path, observers: list[Any]) -> None:
    """Advance ``sim`` as a scenario run does (module docstring), with ``observers``.

    For callers that build their own observers (e.g. a parameter sweep): this
    applies ``sim.processes``, the time limits, the rest criterion and the
    failure diagnosis exactly as :func:`run_scenario` does.

    Raises
    ------
    SimulationFailure
        If the run fails (a last snapshot and ``FAILED.txt`` are written in ``folder``).
    """
    _loop(sim, data, Path(folder), observers)


def _finish(
    sim: Any, data: dict[str, Any], folder: Path, started: float, figures: bool,
    resumed_from: int | None = None,
) -> RunResult:
    files: dict[str, Any] = {
        "scenario": folder / RESOLVED_NAME,
        "snapshots": sorted((folder / "snapshots").glob("snapshot_*.nc")),
        "timeseries": folder / "timeseries.nc",
        "checkpoints": sorted((folder / "checkpoints").glob("checkpoint_*.pkl")),
    }
    if figures and data["output"]["figures"]:
        from riverice.plotting import standard_figures

        files["figures"] = standard_figures(folder)
    result = RunResult(
        folder, sim, sim_step(sim), sim_time(sim), wallclock.perf_counter() - started, files,
        resumed_from,
    )
    atomic_write_text(folder / "summary.txt", summary_text(result, data))
    (folder / "FAILED.txt").unlink(missing_ok=True)  # a failed attempt that a resume got past
    for old in (folder / "snapshots").glob("failure_*.nc"):
        old.unlink(missing_ok=True)
    return result


def run_scenario(
    scenario: Scenario,
    folder: str | Path | None = None,
    *,
    progress: bool = True,
    figures: bool = True,
    build: Callable[[Scenario], Any] | None = None,
    stream: Any = None,
    overwrite: bool = False,
) -> RunResult:
    """Run ``scenario`` and write its outputs into ``folder``.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario (:func:`riverice.scenario.load_scenario`).
    folder : path, optional
        Output folder (default :func:`default_output_folder`).
    progress : bool
        Show the progress bar.
    figures : bool
        Draw the standard figures at the end (if ``output.figures`` is true too).
    build : callable, optional
        ``build(scenario) -> simulation``; default :func:`build_simulation`.
    stream : file-like, optional
        Where the progress bar goes (default stderr).
    overwrite : bool
        If ``folder`` already holds a run, remove that run's files (:data:`RUN_OUTPUTS`;
        nothing else in the folder) instead of refusing.

    Raises
    ------
    PermissionError
        If the output folder cannot be written (checked before anything runs).
    OutputFolderInUse
        If the folder already holds a run and ``overwrite`` is false (before anything
        is written: two runs' files are never mixed).
    SimulationFailure
        If the run fails; a last snapshot and ``FAILED.txt`` are written first.
    """
    started = wallclock.perf_counter()
    folder = ensure_writable_dir(folder if folder is not None else default_output_folder(scenario))
    if not overwrite:
        # refuse before the (possibly long) set-up, removing nothing yet
        _claim_folder(folder, overwrite=False, check_only=True)
    sim = (build or build_simulation)(scenario)  # a scenario that cannot be built writes nothing
    _claim_folder(folder, overwrite)
    scenario.write(folder / RESOLVED_NAME)
    observers = make_observers(scenario.data, folder, progress, stream)
    _loop(sim, scenario.data, folder, observers)
    return _finish(sim, scenario.data, folder, started, figures)


def import_recorded_plugins(folder: Path) -> list[str]:
    """Import the plug-ins (``scenario.plugins``) recorded in a run folder's scenario.toml.

    A folder without that file, or a file that cannot be read, imports nothing (the
    checkpoint then says which module it is missing). Returns the entries imported.

    Raises
    ------
    ScenarioError
        A recorded plug-in that cannot be imported (moved or broken since the run).
    """
    import tomllib

    from riverice.scenario.plugins import import_plugins

    try:
        recorded = tomllib.loads((folder / RESOLVED_NAME).read_text("utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return []
    entries = recorded.get("scenario", {}).get("plugins", [])
    if not isinstance(entries, list) or not entries:
        return []
    return import_plugins(entries, folder, name=f"scenario.plugins in {folder / RESOLVED_NAME}")


def resume_run(
    folder: str | Path,
    *,
    end: float | None = None,
    max_steps: int | None = None,
    progress: bool = True,
    figures: bool = True,
    stream: Any = None,
) -> RunResult:
    """Continue the run in ``folder`` from its newest checkpoint.

    Parameters
    ----------
    folder : path
        An output folder written by :func:`run_scenario`.
    end : float, optional
        New end time, s (default: the scenario's ``time.end``).
    max_steps : int, optional
        New limit on the total step count (default: the scenario's ``time.max_steps``).
    progress : bool
        Show a progress bar (with the time left) on ``stream``.
    figures : bool
        Draw the PNG figures at the end.
    stream : file-like, optional
        Where the progress bar is written (default: standard error).

    Raises
    ------
    FileNotFoundError
        If the folder does not exist or has no checkpoint (nothing is created or
        removed then).
    ValueError
        If every checkpoint is unreadable (an unreadable newest one is skipped for the
        one before it, with a warning), or ``end`` / ``max_steps`` lie before the
        checkpoint (``end`` before its time, ``max_steps`` below its step count; 0 = no
        limit). Values equal to the checkpoint's finish the run again without a step
        (a sweep member killed before its completion marker).
    RunAlreadyFinished
        A ValueError: the run already reached its end time or step limit and neither
        was raised, or one was raised while the other still stops the run at once
        (nothing is written).
    """
    import warnings

    started = wallclock.perf_counter()
    folder = Path(folder).expanduser()
    if not folder.is_dir():
        raise FileNotFoundError(f"run folder {str(folder)!r} does not exist")
    checkpoints = list_checkpoints(folder / "checkpoints") if (folder / "checkpoints").is_dir() \
        else []
    if not checkpoints:
        raise FileNotFoundError(
            f"no checkpoint (checkpoints/checkpoint_*.pkl) in {str(folder)!r}: not the folder "
            "of a `riverice run`, or the run was stopped before its first checkpoint")
    folder = ensure_writable_dir(folder, "run folder", hint="Resume needs to write its "
                                 "outputs there: copy the folder somewhere writable first.")
    for sub in (folder, *(folder / d for d in ("snapshots", "checkpoints", "vtk", "figures"))):
        remove_stale_temporaries(sub, recursive=False)  # left by a run killed while writing
    import_recorded_plugins(folder)  # before the checkpoint: it may hold their objects
    payload = None
    for path in reversed(checkpoints):
        try:
            payload = load_checkpoint(path)
            break
        except ValueError as exc:
            warnings.warn(f"skipping unreadable checkpoint {path.name}: {exc}", stacklevel=2)
    if payload is None:
        raise ValueError(f"no readable checkpoint in {str(folder / 'checkpoints')!r} "
                         f"({len(checkpoints)} found, all unreadable)")
    sim, data = payload["simulation"], payload["scenario"]
    now, steps = sim_time(sim), sim_step(sim)
    before = (float(data["time"]["end"]), int(data["time"]["max_steps"]))  # the run's limits
    if end is not None:
        end = float(end)
        if not (np.isfinite(end) and end >= now * (1.0 - 1e-12)):
            # equal: a run that reached its end (a sweep member killed before its
            # COMPLETE.json) is finished again without a step
            raise ValueError(f"end = {end!r} s; allowed: a finite time not before the "
                             f"checkpoint's t = {now:.6g} s")
        data["time"]["end"] = end
    if max_steps is not None:
        if isinstance(max_steps, bool) or int(max_steps) != max_steps or max_steps < 0 or (
                0 < max_steps < steps):
            raise ValueError(f"max_steps = {max_steps!r}; allowed: 0 (no limit) or an integer "
                             f"not below the checkpoint's {steps} steps")
        data["time"]["max_steps"] = int(max_steps)
    t_end, limit = float(data["time"]["end"]), int(data["time"]["max_steps"])
    at_end = now >= t_end * (1.0 - 1e-12)
    at_limit = bool(limit) and steps >= limit
    # a limit raised above the run's own (the same values, as a sweep member passes them,
    # only finish the run again)
    extending = (end is not None and end > before[0]) or (
        max_steps is not None and before[1] != 0 and (max_steps == 0 or max_steps > before[1]))
    if at_end or at_limit:
        what = " and ".join(w for w, hit in ((f"time.end = {t_end:.6g} s", at_end),
                                              (f"time.max_steps = {limit}", at_limit)) if hit)
        where = f"the run in {str(folder)!r} (step {steps}, t = {now:.6g} s)"
        if end is None and max_steps is None:
            raise RunAlreadyFinished(
                f"{where} already reached its {what}: nothing to resume; pass --end SECONDS "
                "(or --max-steps N) to extend it")
        if extending:  # one limit raised, but the other still stops the run at once
            raise RunAlreadyFinished(
                f"{where} would stop again at once: its {what} is still reached; pass "
                + ("--max-steps N (or 0: no limit)" if at_limit else "--end SECONDS")
                + " as well")
    if end is not None or max_steps is not None:  # the folder's record says what ran
        changed = " and ".join(k for k, v in (("time.end", end), ("time.max_steps", max_steps))
                               if v is not None)
        Scenario(data, source=f"an earlier run, resumed from {path.name} with {changed} "
                 "changed",
                 rerun="Not an exact record: a run of this file from the start may differ "
                 "slightly from the resumed run\n(the first run's last step was shortened to "
                 "land on its own end time, say); riverice resume continues it").write(
                     folder / RESOLVED_NAME)
    observers = make_observers(data, folder, progress, stream)
    restore_observers(observers, payload["observers"])
    _loop(sim, data, folder, observers)
    return _finish(sim, data, folder, started, figures, resumed_from=steps)


def stop_reason(sim: Any, data: dict[str, Any]) -> str:
    """Why a finished run stopped: the end time, the step limit or the ice at rest.

    Parameters
    ----------
    sim : object
        The simulation in its final state.
    data : dict
        The resolved scenario (its ``[time]`` table: ``end`` s, ``max_steps``,
        ``rest_speed`` m/s and ``rest_after`` s).

    Returns
    -------
    str
        One line for the run's summary, e.g. ``"the ice came to rest (every parcel
        slower than 0.0005 m/s) at 14736 s, before the end time 21600 s"``.
    """
    t = data["time"]
    end, now = float(t["end"]), sim_time(sim)
    if now >= end * (1.0 - 1e-12):
        return f"the end time {end:.6g} s was reached"
    max_steps = int(t.get("max_steps", 0))
    if max_steps and sim_step(sim) >= max_steps:
        return f"the step limit time.max_steps = {max_steps} was reached at {now:.6g} s"
    rest_speed = float(t.get("rest_speed", 0.0))
    if rest_speed > 0 and now > float(t.get("rest_after", 0.0)) and _at_rest(sim, rest_speed):
        return (f"the ice came to rest (every parcel slower than {rest_speed:g} m/s) at "
                f"{now:.6g} s, before the end time {end:.6g} s")
    return f"stopped at {now:.6g} s, before the end time {end:.6g} s"


def _boom_lines(sim: Any) -> list[str]:
    """The load on each boom (N/m per bin), and the processes' events (a boom submerged)."""
    channel = getattr(sim, "channel", None)
    booms = list(getattr(channel, "booms", []))
    events = []
    for proc in getattr(sim, "processes", ()):
        booms += [b for b, _ in getattr(proc, "submerged_booms", []) if b not in booms]
        events += list(getattr(proc, "events", []))
    lines = []
    for boom in booms:
        times, loads = boom.load_series()
        if not times.size:
            continue
        peak = np.unravel_index(int(np.argmax(loads)), loads.shape)
        lines.append(f"  boom load       {boom.name!r}: at its last record (t = {times[-1]:.6g} "
                     f"s) the largest bin takes {loads[-1].max() / 1e3:.4g} kN/m (mean over "
                     f"the boom {loads[-1].mean() / 1e3:.4g} kN/m); the most in the run "
                     f"{loads[peak] / 1e3:.4g} kN/m at t = {times[peak[0]]:.6g} s")
    for event in sorted(events, key=lambda e: float(e.get("time", 0.0))):
        load = event.get("load")
        lines.append(f"  event           t = {float(event['time']):.6g} s: {event['what']}"
                     + (f" (load {float(load) / 1e3:.4g} kN/m)" if load is not None else ""))
    return lines


def _ice_warnings(sim: Any, data: dict[str, Any]) -> list[str]:
    """What the final state says about the set-up: grounded ice without bed friction,
    a jam that reaches back to the inflow section (the reach too short for it)."""
    from riverice.forces import grounded as draft_reaches_bed

    p, lines = sim.parcels, []
    forces = getattr(sim, "forces", None)
    hydro = getattr(sim, "hydrodynamics", None)  # (a simulation of another kind may lack it)
    if (p.n and hydro is not None
            and float(getattr(forces, "bed_friction_coefficient", 0.0)) == 0.0):
        depth = np.asarray(hydro.sample(p.position, sim.time).depth, float)
        on_bed = draft_reaches_bed(p.thickness, depth, sim.rho_ice,
                                   float(getattr(forces, "rho_water", 1000.0)))
        if on_bed.any():
            lines.append(f"  note            {int(on_bed.sum())} parcel(s) reach the bed (their "
                         "draft rho_i t / rho is the water depth or more), but "
                         "ice.bed_friction = 0: no bed friction (eq. 37) holds them, and the "
                         "water model does not treat them as grounded (eqs. 12-13)")
    channel = getattr(sim, "channel", None)
    inflow_line = getattr(channel, "inflow", None)
    if (inflow_line is not None and p.n and hydro is not None
            and getattr(sim, "inflow", None) is not None):
        near = np.flatnonzero(inflow_line.project(p.position).distance
                              < 2.0 * p.smoothing_length)
        if near.size:
            water = hydro.sample(p.position[near], sim.time)
            speed = float(np.median(np.hypot(*p.velocity[near].T)))
            current = float(np.median(np.hypot(water.u, water.v)))
            if speed < 0.25 * current:
                lines.append(
                    f"  WARNING         the jam reaches the inflow section: the ice there "
                    f"moves at {speed:.3g} m/s in a {current:.3g} m/s current (median of "
                    f"{near.size} parcel(s) within two smoothing lengths of it), and the "
                    "inflow is pushed into the jam; the reach is too short for it (a longer "
                    "reach, or less ice)")
    return lines


def summary_text(result: RunResult, data: dict[str, Any]) -> str:
    """A short human-readable account of a finished run."""
    sim = result.simulation
    p = sim.parcels
    rho = float(data["ice"]["density"])
    resumed = result.resumed_from
    lines = [
        f"riverice run of scenario {data['scenario']['name']!r} "
        + (f"(resumed from step {resumed}) " if resumed is not None else "") + "finished.",
        f"  simulated time  {result.time:.6g} s in {result.steps} "
        f"step{'' if result.steps == 1 else 's'} "
        f"(last dt {sim_dt(sim):.4g} s)",
        f"  stopped because {stop_reason(sim, data)}",
        f"  wall time       {result.wall_time:.1f} s"
        + (" (this resume only)" if resumed is not None else ""),
        f"  parcels         {p.n}, ice volume in domain {np.sum(p.mass) / rho:.6g} m^3, "
        f"max thickness {np.max(p.thickness, initial=0.0):.4g} m",
    ]
    state = getattr(sim, "state", None)
    mass_out = float(getattr(state, "mass_out", 0.0))
    if mass_out > 0:
        parts = {"through a bank": float(getattr(state, "mass_out_banks", 0.0)),
                 "back through the inflow line": float(getattr(state, "mass_out_upstream",
                                                               0.0))}
        for proc in getattr(sim, "processes", ()):  # entrainment and the like
            removed = float(getattr(proc, "removed_mass", 0.0) or 0.0)
            if removed > 0:
                parts[f"removed by {getattr(proc, 'name', type(proc).__name__)}"] = removed
        at_outflow = mass_out - sum(parts.values())
        parts = {"at the outflow section": at_outflow, **parts}
        shown = ", ".join(f"{m / rho:.6g} {where}" for where, m in parts.items()
                          if m > 1e-9 * mass_out)
        lines.append(f"  ice out         {mass_out / rho:.6g} m^3 left the channel ({shown})")
    lines += _boom_lines(sim)
    lines += _ice_warnings(sim, data)
    crossings = int(getattr(state, "boom_crossings", 0))
    escapes = int(getattr(state, "bank_escapes", 0))
    treatment = type(getattr(sim, "boundary", None)).__name__
    for count, what in ((crossings, "parcels went through a boom {} times, although a boom "
                                    "holds all ice"),
                        (escapes, "{} parcels left the channel through a bank (removed, "
                                  "counted in the ice out)")):
        if count:
            remedy = ("lower time.courant" if treatment == "ImageBoundary"
                      else 'lower time.courant, or use methods.boundary = "images"')
            lines.append(f"  WARNING         {what.format(count)}: the boundary treatment "
                         f"{treatment} let them cross ({remedy})")
    rejected = int(getattr(state, "rejected_steps", 0))
    if rejected:
        lines.append(f"  note            {rejected} step(s) taken again with half the time step "
                     "(unbounded velocities at the first try; options.simulation."
                     "max_step_halvings)")
    lines += [
        f"  output folder   {result.folder.resolve()}",
    ]
    f = result.files
    lines.append(f"    scenario      {f['scenario'].name} (resolved; re-run with riverice run)")
    lines.append(f"    snapshots     snapshots/ ({len(f['snapshots'])} netCDF files)")
    lines.append("    time series   timeseries.nc")
    if f["checkpoints"]:
        lines.append(f"    checkpoints   checkpoints/ (newest {f['checkpoints'][-1].name})")
    if data["output"]["vtk"]:
        lines.append("    ParaView      vtk/parcels.pvd")
    for fig in f.get("figures", []):
        lines.append(f"    figure        figures/{Path(fig).name}")
    return "\n".join(lines) + "\n"
