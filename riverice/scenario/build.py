"""Turn a validated scenario into a coupled :class:`riverice.simulation.Simulation`."""

from __future__ import annotations

from typing import Any

from riverice.scenario.load import Scenario


def build_simulation(scenario: Scenario) -> Any:
    """Build the simulation ``scenario`` describes.

    Raises
    ------
    RuntimeError
        If the coupled simulator is not available in this installation.
    """
    try:
        from riverice.simulation import Simulation  # noqa: F401
    except ImportError as exc:
        raise RuntimeError(
            "the coupled Simulation (riverice.simulation) is not available yet: " f"{exc}"
        ) from None
    raise NotImplementedError("wiring of the scenario to Simulation is not written yet")
