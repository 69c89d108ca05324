"""The boom's limiting load: above a design load it submerges and lets the ice pass.

Criterion
    The paper (section 5): "A floating ice boom is designed to submerge when
    the ice load becomes excessive, thereby allowing the ice to pass over the
    boom." Here a boom submerges as soon as the load per unit width it carries
    exceeds ``design_load`` (N/m) in any of its load bins (``measure="max"``) or
    on average across the channel (``measure="mean"``), using the load the
    simulator records for the boom at each step
    (:meth:`riverice.geometry.channel.Boom.record`, N/m).

    The design load is a parameter. For orientation: the paper calls its
    40-50 kN/m "too high for a conventional river ice boom"; conventional
    timber or pontoon booms are designed for loads of the order of a few kN/m
    up to about 10-15 kN/m (Perham, "Ice sheet retention structures", CRREL
    Report 83-30, 1983, is the usual reference). The default 15 kN/m is an
    assumption at the upper end of that range, not a design value.

While submerged (a choice, documented)
    The boom is taken out of the channel's walls (``channel.booms``): the ice
    no longer sees it and drifts over it. It resurfaces ``resurface_time``
    seconds after submerging (default ``inf``: it stays down, the study's
    question being whether it holds at all). A submerged boom keeps its load
    record (:attr:`submerged_booms`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from riverice.processes.base import PROCESSES, Process
from riverice.validation import check_choice, check_positive

MEASURES: tuple[str, ...] = ("max", "mean")
"""Allowed ``measure`` values of :class:`BoomLimit`."""


@PROCESSES.register("boom-limit")
class BoomLimit(Process):
    """Boom submergence above a design load (module docstring).

    Parameters
    ----------
    enabled : bool
        Switch (off = the boom is 100 % effective, as in the paper's base run).
    design_load : float
        Load per unit width at which the boom submerges, N/m.
    measure : {"max", "mean"}
        Largest bin load or the mean across the boom.
    resurface_time : float
        Time after which a submerged boom is put back, s (``inf`` = never).

    Attributes
    ----------
    submerged_booms : list of (Boom, float)
        The booms under water and the time each submerged, s.
    """

    name = "boom-limit"

    def __init__(self, enabled: bool = True, design_load: float = 15e3, measure: str = "max",
                 resurface_time: float = float("inf")) -> None:
        super().__init__(enabled)
        self.design_load = check_positive("design_load", design_load)
        self.measure = check_choice("measure", measure, MEASURES)
        self.resurface_time = float(resurface_time)
        if not self.resurface_time > 0:  # inf allowed: never resurfaces
            raise ValueError(f"resurface_time = {resurface_time!r}; must be > 0 s (inf = never)")
        self.submerged_booms: list[tuple[Any, float]] = []

    def parameters(self) -> dict[str, Any]:
        """Constructor parameters."""
        return {"enabled": self.enabled, "design_load": self.design_load,
                "measure": self.measure, "resurface_time": self.resurface_time}

    @property
    def removed_booms(self) -> list:
        """The booms currently submerged."""
        return [b for b, _ in self.submerged_booms]

    def current_load(self, boom: Any) -> float:
        """The boom's latest recorded load by :attr:`measure`, N/m (0 without a record)."""
        if not boom.load_history:
            return 0.0
        last = np.asarray(boom.load_history[-1], dtype=np.float64)
        return float(last.max() if self.measure == "max" else last.mean())

    def apply(self, sim: Any, dt: float) -> None:
        """Submerge overloaded booms; resurface those whose time is up."""
        now = float(sim.time)
        for boom, since in list(self.submerged_booms):
            if now - since >= self.resurface_time:
                self.submerged_booms.remove((boom, since))
                sim.channel.booms.append(boom)
                self.events.append({"time": now, "what": f"boom {boom.name!r} resurfaced"})
        for boom in list(sim.channel.booms):
            load = self.current_load(boom)
            if load > self.design_load:
                sim.channel.booms.remove(boom)
                self.submerged_booms.append((boom, now))
                self.events.append({"time": now, "what": f"boom {boom.name!r} submerged",
                                    "load": load})
