"""Scenarios: TOML files that describe a run, validated before anything runs.

>>> from riverice.scenario import load_scenario
>>> s = load_scenario("default", ["ice.thickness=0.3"])  # doctest: +SKIP
>>> s.get("ice.thickness")  # doctest: +SKIP
0.3

See :mod:`riverice.scenario.schema` for every section and key.
"""

from riverice.scenario.errors import ScenarioError, ScenarioFileNotFoundError
from riverice.scenario.load import (
    RESOLVED_NAME,
    Scenario,
    apply_overrides,
    builtin_names,
    builtin_text,
    from_dict,
    load_scenario,
    parse_override,
)
from riverice.scenario.schema import SCHEMA, Key, defaults
from riverice.scenario.validate import validate

__all__ = [
    "RESOLVED_NAME",
    "SCHEMA",
    "Key",
    "Scenario",
    "ScenarioError",
    "ScenarioFileNotFoundError",
    "apply_overrides",
    "builtin_names",
    "builtin_text",
    "defaults",
    "from_dict",
    "load_scenario",
    "parse_override",
    "validate",
]
