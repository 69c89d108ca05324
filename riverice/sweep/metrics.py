"""The standard metrics of one run, gathered while it runs (an observer).

:class:`RunMetrics` is called after every step (``obs(sim)``, the
:meth:`riverice.simulation.Simulation.run` observer protocol) and keeps

* ``max_boom_load``: the largest load per unit width in any bin of any boom, N/m
  (the booms' own records, :class:`riverice.geometry.channel.Boom`);
* ``max_thickness``: the largest parcel thickness seen, m;
* ``stage_rise``: water-surface elevation at the upstream probe, averaged over the
  last tenth of the run (in time), minus its value at the start (ice-free initial
  state), m; the average, because the inflow's rows of new parcels make waves of a
  decimetre that one sample at the end would report as a rise;
* ``retained``: no ice passed the boom line (no parcel went from upstream to
  downstream of the first boom, and no ice was let through by a process).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np


def upstream_probe(sim: Any, inset: float = 0.05) -> np.ndarray:
    """A point on the channel centre a fraction ``inset`` of the reach inside the inflow, m."""
    ch = sim.channel
    left, right = ch.left_bank, ch.right_bank
    a = 0.5 * (left.point_at(np.array([inset * left.length]))
               + right.point_at(np.array([inset * right.length])))
    return np.asarray(a, dtype=np.float64).reshape(1, 2)


class RunMetrics:
    """Observer collecting the sweep's standard metrics of a run (see module).

    Parameters
    ----------
    probe : array_like (2,), optional
        Where the upstream stage is sampled, m (default :func:`upstream_probe`).
    """

    def __init__(self, probe=None) -> None:
        self.probe = None if probe is None else np.asarray(probe, np.float64).reshape(1, 2)
        self.initial_stage = float("nan")
        self.final_stage = float("nan")
        self._stages: list[tuple[float, float]] = []  # (t, eta) after each step
        self.max_thickness = 0.0
        self.passed_volume = 0.0
        self._started = False
        self._side: np.ndarray | None = None
        self._ids: np.ndarray | None = None

    def _stage(self, sim: Any) -> float:
        sample = sim.hydrodynamics.sample(self.probe, sim.time)
        return float(np.asarray(sample.eta).ravel()[0])

    def _boom_side(self, sim: Any) -> tuple[np.ndarray, np.ndarray]:
        p = sim.parcels
        if not sim.channel.booms or p.n == 0:
            return p.ids.copy(), np.zeros(p.n)
        proj = sim.channel.booms[0].line.project(p.position)
        return p.ids.copy(), np.sign(proj.signed_distance)

    def start(self, sim: Any) -> None:
        """Record the initial stage and which side of the boom each parcel is on."""
        if self.probe is None:
            self.probe = upstream_probe(sim)
        self.initial_stage = self._stage(sim)
        self._ids, self._side = self._boom_side(sim)
        self._upstream_sign = None
        if sim.channel.booms:
            inflow_mid = 0.5 * (sim.channel.inflow.vertices[0] + sim.channel.inflow.vertices[-1])
            s = sim.channel.booms[0].line.project(inflow_mid.reshape(1, 2)).signed_distance
            self._upstream_sign = float(np.sign(s[0]))
        self._started = True
        self(sim)

    def __call__(self, sim: Any) -> None:
        """Update the metrics after a step."""
        if not self._started:
            self.start(sim)
            return
        p = sim.parcels
        if p.n:
            self.max_thickness = max(self.max_thickness, float(np.max(p.thickness)))
        ids, side = self._boom_side(sim)
        if self._upstream_sign is not None and self._ids is not None and ids.size:
            common, a, b = np.intersect1d(self._ids, ids, return_indices=True)
            crossed = (self._side[a] == self._upstream_sign) & (side[b] == -self._upstream_sign)
            if crossed.any():
                k = b[crossed]
                self.passed_volume += float(np.sum(p.mass[k])) / sim.rho_ice
        self._ids, self._side = ids, side
        self.final_stage = self._stage(sim)
        if not hasattr(self, "_stages"):  # a recorder pickled by an older version
            self._stages = []
        self._stages.append((float(sim.time), self.final_stage))

    def late_stage(self, fraction: float = 0.1) -> float:
        """Time average of the probe's stage over the last ``fraction`` of the run, m."""
        stages = getattr(self, "_stages", [])  # (an older pickled recorder has none)
        if len(stages) < 2:
            return self.final_stage
        t, eta = np.array(stages).T
        start = t[-1] - fraction * (t[-1] - t[0])
        late = t >= start
        if late.sum() < 2:
            return float(eta[-1])
        tl, el = t[late], eta[late]
        return float(np.sum(0.5 * (el[1:] + el[:-1]) * np.diff(tl)) / (tl[-1] - tl[0]))

    def notify(self, sim: Any) -> None:
        """Observer protocol alias of ``__call__``."""
        self(sim)

    @staticmethod
    def max_boom_load(sim: Any, extra_booms: Iterable[Any] = ()) -> float:
        """Largest recorded load per unit width of any boom bin, N/m (0 without records).

        ``extra_booms``: booms no longer in the channel (e.g. submerged by
        :class:`riverice.processes.BoomLimit`) whose records count too.
        """
        best = 0.0
        for boom in [*sim.channel.booms, *extra_booms]:
            _, loads = boom.load_series()
            if loads.size:
                best = max(best, float(np.max(loads)))
        return best

    def result(self, sim: Any, passed_by_processes: float = 0.0,
               extra_booms: Iterable[Any] = ()) -> dict[str, Any]:
        """The metrics dictionary (SI units).

        ``passed_by_processes``: ice volume (m^3) let through or removed at the
        boom by processes (entrainment, a submerged boom).
        """
        passed = self.passed_volume + float(passed_by_processes)
        return {
            "max_boom_load": self.max_boom_load(sim, extra_booms),
            "max_thickness": self.max_thickness,
            "stage_rise": self.late_stage() - self.initial_stage,
            "retained": bool(passed <= 0.0),
            "passed_ice_volume": passed,
        }


def simulation_metrics(sim: Any, scenario: Any, recorder: RunMetrics) -> dict[str, Any]:
    """Metrics of a finished scenario run (see :class:`RunMetrics`).

    Ice removed by the processes in ``sim.processes`` (entrainment, erosion)
    counts as passed; booms a :class:`~riverice.processes.BoomLimit` submerged
    keep their load records.
    """
    procs = [p for p in getattr(sim, "processes", ()) if p is not recorder]
    passed = sum(getattr(p, "removed_mass", 0.0) for p in procs) / sim.rho_ice
    extra = [b for p in procs for b in getattr(p, "removed_booms", ())]
    return recorder.result(sim, passed_by_processes=passed, extra_booms=extra)
