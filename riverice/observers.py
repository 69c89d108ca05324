"""Observers: what happens around the steps of a run (progress, snapshots, checkpoints, metrics).

An observer is any callable ``observer(sim)``, called after every step; it may
also define ``start(sim)`` (before the first step of a run or of a resumed
run) and ``finish(sim)`` (after the last). User callbacks are plain functions.
Observers that must survive a restart define ``state()`` and
``restore(state)``; the checkpoint stores their state so that a resumed run
writes exactly what the uninterrupted run would have written.

Output times are multiples ``k * interval`` of simulated time; an observer
fires at the first step that reaches the next one (the observers never
change the time step, so they cannot change the results).
"""

from __future__ import annotations

import math
import sys
import time as wallclock
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from riverice.io.state import hydro_of, mesh_of, node_fields_of, sim_dt, sim_step, sim_time


class Observer:
    """Base class with do-nothing hooks; subclasses override what they need."""

    def start(self, sim: Any) -> None:
        """Called once before the first step (also after a resume)."""

    def __call__(self, sim: Any) -> None:
        """Called after every step."""

    def finish(self, sim: Any) -> None:
        """Called once after the last step."""

    def state(self) -> dict[str, Any]:
        """What a checkpoint must store to resume this observer exactly."""
        return {}

    def restore(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state`."""


class IntervalObserver(Observer):
    """An observer acting at simulated times ``0, interval, 2 interval, ...`` and at the end.

    Parameters
    ----------
    interval : float
        Simulated time between actions, s (> 0).
    """

    def __init__(self, interval: float) -> None:
        if not interval > 0:
            raise ValueError(f"interval = {interval!r} s is outside the allowed range (0, inf)")
        self.interval = float(interval)
        self.next_index = 0
        self.last_step = -1

    def due(self, sim: Any) -> bool:
        """Whether the simulated time has reached the next output time."""
        target = self.next_index * self.interval
        return sim_time(sim) >= target - 1e-9 * self.interval

    def act(self, sim: Any) -> None:
        """Do the observer's job (write a file, record a sample)."""
        raise NotImplementedError

    def _fire(self, sim: Any) -> None:
        if sim_step(sim) != self.last_step:
            self.act(sim)
            self.last_step = sim_step(sim)
        self._advance_schedule(sim_time(sim))

    def _advance_schedule(self, t: float) -> None:
        """Move ``next_index`` to the first output time after ``t`` (no loop over huge t)."""
        if math.isfinite(t):
            self.next_index = max(self.next_index, math.floor(t / self.interval + 1e-9) + 1)

    def start(self, sim: Any) -> None:
        """Act at the start if an output time is due (t = 0 on a fresh run)."""
        if self.due(sim):
            self._fire(sim)

    def __call__(self, sim: Any) -> None:
        if self.due(sim):
            self._fire(sim)

    def finish(self, sim: Any) -> None:
        """Act on the final state (once)."""
        if sim_step(sim) != self.last_step:
            self._fire(sim)

    def state(self) -> dict[str, Any]:
        return {"next_index": self.next_index, "last_step": self.last_step}

    def restore(self, state: dict[str, Any]) -> None:
        self.next_index = int(state["next_index"])
        self.last_step = int(state["last_step"])


class ProgressObserver(Observer):
    """A tqdm progress bar over simulated time, with wall time, dt, step and parcel count.

    The estimate of the time left is the wall time per simulated second measured
    from the end of the run's first step (which carries numba's compilation on a
    cold cache, tens of seconds) to now, times the simulated time left; until a
    second step has finished it reads ``eta ?``.

    Parameters
    ----------
    end_time : float
        Simulated time at which the run stops, s.
    stream : file-like, optional
        Where the bar is drawn (default ``sys.stderr``).
    disable : bool
        No bar (for tests and batch jobs).
    """

    def __init__(self, end_time: float, stream: Any = None, disable: bool = False) -> None:
        self.end_time = float(end_time)
        self.stream = stream
        self.disable = disable
        self._bar: Any = None
        self._shown = 0.0
        self._last_refresh = 0.0
        self._warm: tuple[float, float, int] | None = None  # (wall, sim time, step) after step 1
        self._start_step = 0

    def start(self, sim: Any) -> None:
        from tqdm.auto import tqdm

        self._shown = sim_time(sim)
        self._bar = tqdm(
            total=self.end_time,
            initial=self._shown,
            unit="s sim",
            unit_scale=False,
            file=self.stream or sys.stderr,
            disable=self.disable,
            dynamic_ncols=True,
            bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} s simulated [{elapsed} wall"
            "{postfix}]",
        )
        self._warm = None
        self._start_step = sim_step(sim)
        self._update(sim, force=True)

    def remaining(self, sim: Any, now: float) -> float | None:
        """Wall time left, s, from the pace since the first step.

        Parameters
        ----------
        sim : simulation
            The running simulation (its ``time`` and step count).
        now : float
            The wall clock, s (``time.monotonic``).

        Returns
        -------
        float or None
            Seconds of wall time left; None until a step after the first has finished.
        """
        step, t = sim_step(sim), sim_time(sim)
        if self._warm is None:
            if step > getattr(self, "_start_step", 0):
                self._warm = (now, t, step)
            return None
        wall0, t0, step0 = self._warm
        if step <= step0 or t <= t0:
            return None
        return max(self.end_time - t, 0.0) * (now - wall0) / (t - t0)

    def _update(self, sim: Any, force: bool = False) -> None:
        if self._bar is None:
            return
        now = wallclock.monotonic()
        if not force and now - self._last_refresh < 0.2:
            return
        self._last_refresh = now
        t = min(sim_time(sim), self.end_time)
        left = self.remaining(sim, now)
        eta = "?" if left is None else self._bar.format_interval(left)
        self._bar.set_postfix_str(
            f"eta {eta}, step {sim_step(sim)}, dt {sim_dt(sim):.3g} s, {sim.parcels.n} parcels",
            refresh=False,
        )
        self._bar.update(t - self._shown)
        self._shown = t

    def __call__(self, sim: Any) -> None:
        self._update(sim)

    def finish(self, sim: Any) -> None:
        self._update(sim, force=True)
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __getstate__(self) -> dict[str, Any]:
        d = dict(self.__dict__)
        d["_bar"] = None
        d["stream"] = None
        return d


class SnapshotObserver(IntervalObserver):
    """Writes a netCDF snapshot (and optionally VTK files) every ``interval`` seconds.

    Parameters
    ----------
    folder : Path
        The run's output folder; snapshots go to ``folder/snapshots``, VTK to ``folder/vtk``.
    interval : float
        Simulated time between snapshots, s.
    scenario : dict, optional
        Resolved scenario data (channel outline for the profiles).
    vtk : bool
        Also write ``.vtp`` (parcels) and ``.vtu`` (mesh) files and ``.pvd`` collections.
    """

    def __init__(
        self,
        folder: str | Path,
        interval: float,
        scenario: dict[str, Any] | None = None,
        vtk: bool = False,
    ) -> None:
        super().__init__(interval)
        self.folder = Path(folder)
        self.scenario = scenario
        self.vtk = vtk
        self.written: list[tuple[float, str]] = []

    def act(self, sim: Any) -> None:
        from riverice.io.snapshot import write_snapshot

        snaps = self.folder / "snapshots"
        snaps.mkdir(parents=True, exist_ok=True)
        name = f"snapshot_{sim_step(sim):09d}.nc"
        write_snapshot(snaps / name, sim, self.scenario)
        self.written.append((sim_time(sim), name))
        if self.vtk:
            self._write_vtk(sim)

    def _write_vtk(self, sim: Any) -> None:
        from riverice.io.vtk import write_pvd, write_vtp, write_vtu

        folder = self.folder / "vtk"
        folder.mkdir(parents=True, exist_ok=True)
        p, step = sim.parcels, sim_step(sim)
        fields = {
            "velocity": p.velocity,
            "mass": p.mass,
            "thickness": p.thickness,
            "concentration": p.concentration,
            "smoothing_length": p.smoothing_length,
            "sxx": p.sxx,
            "syy": p.syy,
            "sxy": p.sxy,
            "pressure": p.pressure,
            "stopped": p.stopped,
            "grounded": p.grounded,
            "id": p.ids,
        }
        write_vtp(folder / f"parcels_{step:09d}.vtp", p.position, fields)
        entries = [(t, f"parcels_{n[9:18]}.vtp") for t, n in self.written]
        write_pvd(folder / "parcels.pvd", entries)
        hydro = hydro_of(sim)
        mesh = mesh_of(hydro)
        if mesh is not None:
            node = node_fields_of(hydro, mesh.nodes.shape[0])
            write_vtu(folder / f"mesh_{step:09d}.vtu", mesh.nodes, mesh.triangles, node)
            write_pvd(folder / "mesh.pvd", [(t, f"mesh_{n[9:18]}.vtu") for t, n in self.written])

    def state(self) -> dict[str, Any]:
        return {**super().state(), "written": list(self.written)}

    def restore(self, state: dict[str, Any]) -> None:
        super().restore(state)
        self.written = [tuple(w) for w in state["written"]]


class TimeSeriesObserver(IntervalObserver):
    """Samples ice volumes and boom loads every ``interval`` s; writes ``timeseries.nc``.

    The file is rewritten (atomically) every ``write_every`` samples and at the end.
    """

    def __init__(
        self, path: str | Path, interval: float, rho_ice: float = 917.0, write_every: int = 20
    ) -> None:
        from riverice.io.timeseries import TimeSeries

        super().__init__(interval)
        self.path = Path(path)
        self.series = TimeSeries(rho_ice)
        self.write_every = int(write_every)

    def act(self, sim: Any) -> None:
        self.series.sample(sim)
        if len(self.series.records) % self.write_every == 0:
            self.write()

    def write(self) -> None:
        """Write the samples so far."""
        if self.series.records:
            self.series.write(self.path)

    def finish(self, sim: Any) -> None:
        super().finish(sim)
        self.write()

    def state(self) -> dict[str, Any]:
        return {**super().state(), "records": list(self.series.records)}

    def restore(self, state: dict[str, Any]) -> None:
        super().restore(state)
        self.series.records = list(state["records"])


class CheckpointObserver(IntervalObserver):
    """Writes a checkpoint every ``interval`` s of simulated time (and at the end).

    Parameters
    ----------
    folder : Path
        Where checkpoints go (``<run>/checkpoints``).
    interval : float
        Simulated time between checkpoints, s.
    observers : list
        The run's observers, whose :meth:`Observer.state` is stored alongside.
    scenario : dict, optional
        Resolved scenario data, stored in the checkpoint.
    keep : int
        Number of checkpoints kept.
    """

    def __init__(
        self,
        folder: str | Path,
        interval: float,
        observers: Iterable[Any] = (),
        scenario: dict[str, Any] | None = None,
        keep: int = 2,
    ) -> None:
        super().__init__(interval)
        self.folder = Path(folder)
        self.observers = list(observers)
        self.scenario = scenario
        self.keep = int(keep)

    def start(self, sim: Any) -> None:
        """No checkpoint of the initial state (the scenario reproduces it)."""
        self._advance_schedule(sim_time(sim))
        self.last_step = sim_step(sim)

    def act(self, sim: Any) -> None:
        # Advance our own schedule first so the stored state is the post-checkpoint one.
        self._advance_schedule(sim_time(sim))
        self.last_step = sim_step(sim)
        self._save(sim)

    def save_now(self, sim: Any) -> Path:
        """Write a checkpoint of the current (complete) step outside the schedule.

        The schedule is left as it is, so a run resumed from this checkpoint writes its
        periodic checkpoints and outputs at the same times as an uninterrupted run.
        Returns the checkpoint's path.
        """
        return self._save(sim)

    def _save(self, sim: Any) -> Path:
        from riverice.io.checkpoint import save_checkpoint

        states = {str(k): o.state() for k, o in enumerate(self.observers) if hasattr(o, "state")}
        return save_checkpoint(self.folder, sim, states, self.scenario, keep=self.keep)


def observers_state(observers: Iterable[Any]) -> dict[str, Any]:
    """State of each observer, keyed by its position in the list."""
    return {str(k): o.state() for k, o in enumerate(observers) if hasattr(o, "state")}


def restore_observers(observers: list[Any], states: dict[str, Any]) -> None:
    """Restore what :func:`observers_state` returned (observers in the same order)."""
    for k, o in enumerate(observers):
        if str(k) in states and hasattr(o, "restore"):
            o.restore(states[str(k)])


def callback(function: Callable[[Any], None]) -> Observer:
    """Wrap a plain function ``f(sim)`` as an observer called after every step."""

    class _Callback(Observer):
        def __call__(self, sim: Any) -> None:
            function(sim)

    return _Callback()


def finite_state_problem(sim: Any) -> str | None:
    """Describe the first non-finite parcel quantity of ``sim``, or ``None`` if all are finite."""
    p = sim.parcels
    for name in (
        "position",
        "velocity",
        "mass",
        "thickness",
        "concentration",
        "smoothing_length",
        "sxx",
        "syy",
        "sxy",
        "pressure",
    ):
        arr = np.asarray(getattr(p, name))
        bad = ~np.isfinite(arr)
        if bad.any():
            k = int(np.argwhere(bad)[0][0])
            return (
                f"parcel {k} (id {int(p.ids[k])}) has {name} = "
                f"{np.array2string(arr[k], precision=4)}"
            )
    return None
