"""Ready-made member functions: what one sweep member runs.

* :class:`ScenarioMember` runs the scenario (with the member's overrides) through
  :func:`riverice.scenario.runner.run_scenario` into the member folder and reads
  the standard metrics off the final simulation.
* :class:`StaticJamMember` is the quick look: the conventional one-dimensional
  static jam with bank friction (eqs. 48-49, Pariset & Hausser) for the
  scenario's width, mean current and ice supply, and the boom load it implies
  (:func:`riverice.processes.static_jam.static_boom_load`). It is the kind of
  model by which, the paper says, retention "was considered to be marginally
  possible" before the dynamic study; it runs in milliseconds, so it also serves
  the sweep engine's tests as a real, fast member.

Both are picklable objects (module-level classes) so that Dask worker
processes can run them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from riverice.sweep.plan import SweepMember


def _load(source: str | Path, base: Sequence[str], member: SweepMember, quiet: bool = False):
    """The member's scenario; ``quiet``: without the warning about [hydraulics] keys that
    its hydrodynamics does not read (the static-jam quick look reads them its own way)."""
    from riverice.scenario import load_scenario

    return load_scenario(source, [*base, *member.overrides], warn_unused=not quiet)


def member_depth(data: dict[str, Any], width: float) -> tuple[float, str]:
    """The water depth the static jam is put in, m, and where it comes from.

    ``hydraulics.depth`` for the prescribed current, or when the scenario sets it (to
    another value than its default); for
    the finite-element model without it, Manning's normal depth of the discharge on the
    bed slope (``(n_b q / sqrt(S))^(3/5)``, q = Q / B), else on a flat bed the downstream
    stage over the bed. (The default depth, 10 m, under a finite-element reach of a few
    metres made the current a quarter of the true one.)
    """
    from riverice.scenario.schema import SCHEMA

    hyd = data["hydraulics"]
    depth = float(hyd["depth"])
    given = depth != SCHEMA["hydraulics"]["depth"].default
    if data["methods"]["hydrodynamics"] != "finite-element" or given or hyd["bathymetry"]:
        return depth, "hydraulics.depth"
    if hyd["bed_slope"] > 0 and hyd["discharge"] > 0:
        q = float(hyd["discharge"]) / width
        normal = (float(hyd["manning_bed"]) * q / math.sqrt(float(hyd["bed_slope"]))) ** 0.6
        return normal, "Manning's normal depth of hydraulics.discharge on hydraulics.bed_slope"
    stage = hyd.get("downstream_stage")
    if stage is not None and stage > hyd["bed_elevation"]:
        return float(stage) - float(hyd["bed_elevation"]), \
            "hydraulics.downstream_stage - hydraulics.bed_elevation"
    return depth, "hydraulics.depth"


def _initial_ice_per_width(data: dict[str, Any], width: float) -> float:
    """The initial cover's ice volume per unit width, m^3/m (the parcels a run starts with)."""
    from riverice.scenario.build import build_channel, build_parcels

    if not data["ice"]["initial_cover"]:
        return 0.0
    parcels = build_parcels(data, build_channel(data))
    return float(np.sum(parcels.mass)) / float(data["ice"]["density"]) / width


class StaticJamMember:
    """One member = the static jam of eqs. 48-49 for the member's scenario.

    Parameters
    ----------
    source : str or Path
        Scenario file or built-in name.
    overrides : sequence of str
        ``KEY=VALUE`` overrides applied to every member before its own.

    Notes
    -----
    From the validated scenario: width B (``geometry.width``, or for a scenario
    with bank polylines the water-surface area over the mean bank length); mean current
    ``V = discharge / (B h)`` when ``hydraulics.discharge > 0`` (h from
    :func:`member_depth`, written to ``static_jam.txt`` with its source), else
    ``hydraulics.current_u``; the ice volume per unit width brought to the boom in
    ``time.end``: the initial cover's parcels over B plus ``inflow_discharge * end / B``;
    C_w, phi and N_max from ``ice``. The result: toe thickness and length
    (:func:`riverice.analytic.jam_length_eq48`),
    the boom load per unit width ``1/2 K_p (1 - s) rho_i g N_max t_toe^2``
    (static jam theory, no bank friction on the last element), ``retained`` when
    that load is at most ``design_load`` (N/m; infinite = 100 % effective boom)
    and the jam fits upstream of the boom. Written to ``static_jam.txt``.
    """

    def __init__(self, source: str | Path, overrides: Sequence[str] = (),
                 design_load: float = math.inf) -> None:
        self.source = str(source)
        self.overrides = list(overrides)
        self.design_load = float(design_load)

    def __repr__(self) -> str:
        return (f"StaticJamMember(source={self.source!r}, overrides={self.overrides!r}, "
                f"design_load={self.design_load!r})")

    def settings(self, member: SweepMember) -> dict[str, Any]:
        """What ``member`` runs: the design load and the member's resolved scenario.

        A sweep re-run skips a finished member only if these are unchanged
        (:func:`riverice.sweep.engine.folder_conflicts`).

        Raises
        ------
        ScenarioError
            If the member's scenario is invalid (the error names the key).
        """
        sc = _load(self.source, self.overrides, member, quiet=True)
        return {"member": "static-jam", "design_load": self.design_load, "scenario": sc.data}

    def __call__(self, member: SweepMember, folder: Path) -> dict[str, Any]:
        """Run the member (see the class notes); return its metrics (SI units)."""
        from riverice.analytic import jam_length_eq48
        from riverice.processes.static_jam import static_boom_load

        sc = _load(self.source, self.overrides, member, quiet=True)
        geo, hyd, ice, t = sc["geometry"], sc["hydraulics"], sc["ice"], sc["time"]
        width = float(geo["width"])  # resolved: the banks' mean width when they are given
        depth, depth_from = member_depth(sc.data, width)
        if hyd["discharge"] > 0:
            velocity = float(hyd["discharge"]) / (width * depth)
        else:
            velocity = float(hyd["current_u"])
        booms = geo["booms"] or [[[geo["length"], 0.0]]]
        boom_x = float(np.min(np.asarray(booms[0], dtype=float)[:, 0]))
        initial = _initial_ice_per_width(sc.data, width)
        supplied = ice["inflow_discharge"] * t["end"] / width
        per_width = initial + supplied
        if per_width <= 0:
            raise ValueError("the scenario brings no ice to the boom (no cover, no inflow)")
        length, toe = jam_length_eq48(
            per_width, width=width, v_water=velocity, c_w=ice["drag_coefficient"],
            concentration=ice["max_concentration"], friction_angle_deg=ice["friction_angle"],
            rho_ice=ice["density"])
        load = static_boom_load(toe, friction_angle_deg=ice["friction_angle"],
                                max_concentration=ice["max_concentration"],
                                rho_ice=ice["density"])
        retained = bool(load <= self.design_load and length <= boom_x)
        metrics = {
            "max_boom_load": load,
            "max_thickness": toe,
            "stage_rise": float("nan"),  # a static jam model has no hydraulics here
            "retained": retained,
            "jam_length": length,
            "mean_velocity": velocity,
            "depth": depth,
            "ice_per_width": per_width,
        }
        lines = [f"{k} = {v!r}" for k, v in metrics.items()] + [f"depth from: {depth_from}"]
        (Path(folder) / "static_jam.txt").write_text(
            "Static jam, eqs. 48-49 (SI units)\n" + "\n".join(lines) + "\n", "utf-8")
        return metrics


class ScenarioMember:
    """One member = a full run of the scenario into the member folder.

    Parameters
    ----------
    source : str or Path
        Scenario file or built-in name.
    overrides : sequence of str
        ``KEY=VALUE`` overrides applied to every member before its own.
    metrics : callable, optional
        ``metrics(simulation, scenario) -> dict``; default
        :func:`riverice.sweep.metrics.simulation_metrics`.
    """

    def __init__(self, source: str | Path, overrides: Sequence[str] = (), metrics=None) -> None:
        self.source = str(source)
        self.overrides = list(overrides)
        self.metrics = metrics

    def __repr__(self) -> str:
        return f"ScenarioMember(source={self.source!r}, overrides={self.overrides!r})"

    def settings(self, member: SweepMember) -> dict[str, Any]:
        """What ``member`` runs: the member's resolved scenario and the metrics function.

        A sweep re-run skips (or continues) a member only if these are unchanged
        (:func:`riverice.sweep.engine.folder_conflicts`).

        Raises
        ------
        ScenarioError
            If the member's scenario is invalid (the error names the key).
        """
        sc = _load(self.source, self.overrides, member)
        return {"member": "run", "metrics": self._metrics_name(), "scenario": sc.data}

    def _metrics_name(self) -> str | None:
        fn = self.metrics
        if fn is None:
            return None
        return f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"

    def settings_in(self, member: SweepMember, folder: Path) -> dict[str, Any] | None:
        """The settings of the run in ``folder``, read from its resolved ``scenario.toml``.

        For member folders without a sweep record (made by an older version); the
        metrics function is taken to be this one's. None if the folder has no
        readable resolved scenario.
        """
        from riverice.scenario import ScenarioError, load_scenario
        from riverice.scenario.load import RESOLVED_NAME

        path = Path(folder) / RESOLVED_NAME
        if not path.is_file():
            return None
        try:
            data = load_scenario(path).data
        except (ScenarioError, OSError):
            return None
        return {"member": "run", "metrics": self._metrics_name(), "scenario": data}

    def __call__(self, member: SweepMember, folder: Path) -> dict[str, Any]:
        """Run the member; return its metrics (SI units).

        The run is :func:`riverice.scenario.runner.run_scenario` (snapshots,
        time series, checkpoints, figures, the scenario's ``[processes]``, the
        failure diagnosis with ``FAILED.txt``) with a
        :class:`~riverice.sweep.metrics.RunMetrics` appended to the
        simulation's processes, so it sees the state after every step and its
        state is part of every checkpoint. A member folder that already holds
        a checkpoint (a member killed or failed part-way) is continued from the
        newest one with :func:`riverice.scenario.runner.resume_run` to the
        member's ``time.end``; the metrics then say from which step
        (``resumed_from_step``, 0 for a fresh run).
        """
        from riverice.io.checkpoint import latest_checkpoint
        from riverice.scenario.runner import build_simulation, resume_run, run_scenario
        from riverice.sweep.metrics import RunMetrics, simulation_metrics

        sc = _load(self.source, self.overrides, member)
        folder = Path(folder)
        resumed_from = 0
        checkpoints = folder / "checkpoints"
        if checkpoints.is_dir() and any(checkpoints.glob("checkpoint_*.pkl")):
            # checkpoint_<step>.pkl (riverice.io.checkpoint)
            resumed_from = int(latest_checkpoint(checkpoints).stem.rsplit("_", 1)[-1])
            result = resume_run(folder, end=sc["time"]["end"],
                                max_steps=sc["time"]["max_steps"], progress=False)
            sim = result.simulation
            recorder = next(p for p in sim.processes if isinstance(p, RunMetrics))
        else:
            recorder = RunMetrics()

            def build(scenario):
                sim = build_simulation(scenario)
                recorder.start(sim)
                procs = getattr(sim, "processes", None)
                if procs is None:
                    sim.processes = procs = []
                procs.append(recorder)
                return sim

            # the sweep has checked that the folder's settings match this member's (a
            # failed attempt's files, without a checkpoint, are replaced)
            result = run_scenario(sc, folder, progress=False, build=build, overwrite=True)
            sim = result.simulation
        fn = self.metrics or simulation_metrics
        metrics = dict(fn(sim, sc, recorder))
        metrics["resumed_from_step"] = resumed_from
        return metrics


#: ``riverice sweep --member`` choices: name -> class taking (source, overrides).
MEMBER_KINDS: dict[str, type] = {
    "run": ScenarioMember,
    "static-jam": StaticJamMember,
}
