"""Scenario errors: ValueErrors whose message names the key, the value and what is allowed."""

from __future__ import annotations


class ScenarioError(ValueError):
    """A scenario that cannot be run: bad TOML, unknown key, wrong type or range.

    Attributes
    ----------
    key : str or None
        Dotted key the error is about (``"ice.thickness"``), if any.
    """

    def __init__(self, message: str, key: str | None = None) -> None:
        super().__init__(message)
        self.key = key


class ScenarioFileNotFoundError(ScenarioError, FileNotFoundError):
    """A file named by the scenario (the scenario itself, a bathymetry file) does not exist."""
