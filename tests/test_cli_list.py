"""``riverice list``: every method family, and the methods a scenario file cannot select."""

from __future__ import annotations

import copy

import pytest

from riverice.cli import main

#: The family lines of ``riverice list``, by the scenario's [methods] key.
LABELS = {"kernel": "kernels", "neighbour_search": "neighbour searches",
          "law": "constitutive laws", "boundary": "boundary treatments",
          "hydrodynamics": "hydrodynamics", "integrator": "integrators"}


def _family_lines(out: str) -> dict[str, str]:
    lines = [line for line in out.splitlines() if not line.startswith(" ") and ": " in line]
    return dict(line.split(": ", 1) for line in lines)


def test_list_shows_every_family_including_the_integrators(capsys):
    from riverice.integrators import INTEGRATORS
    from riverice.scenario.schema import METHOD_FAMILIES
    from riverice.scenario.validate import default_registries

    assert main(["list"]) == 0
    shown = _family_lines(capsys.readouterr().out)
    assert shown["integrators"] == ", ".join(INTEGRATORS.available())
    assert "leapfrog-implicit" in shown["integrators"] and "leapfrog-rk4" in shown["integrators"]
    registries = default_registries()
    assert set(METHOD_FAMILIES) == set(LABELS)
    for key in METHOD_FAMILIES:  # every family a scenario's [methods] table chooses from
        names = shown[LABELS[key]].split(", ")
        assert [n.split(" (")[0] for n in names] == registries[key].available(), key


def test_list_marks_the_methods_a_scenario_file_cannot_select(capsys):
    assert main(["list"]) == 0
    hydro = _family_lines(capsys.readouterr().out)["hydrodynamics"].split(", ")
    assert "function (Python API only)" in hydro
    assert "uniform" in hydro and "finite-element" in hydro  # selectable: no note


def test_families_without_notes_are_plain_names():
    """What the docs' methods table uses: registered names only."""
    from riverice.cli.list import families

    assert "function" in families()["hydrodynamics"]
    assert "function (Python API only)" in families(notes=True)["hydrodynamics"]


def test_notes_agree_with_what_the_scenario_builder_refuses():
    """Each registered water model is marked if and only if a scenario cannot build it."""
    from riverice.cli.list import FAMILY_LABELS, NOT_IN_SCENARIOS, families
    from riverice.hydro import HYDRODYNAMICS
    from riverice.scenario import ScenarioError, load_scenario
    from riverice.scenario.build import build_hydrodynamics

    for key, name in NOT_IN_SCENARIOS:
        assert name in families()[FAMILY_LABELS[key]], (key, name)  # no stale entry
    data = load_scenario("backwater").data  # a finite-element scenario: every model builds
    for name in HYDRODYNAMICS.available():
        trial = copy.deepcopy(data)
        trial["methods"]["hydrodynamics"] = name
        if ("hydrodynamics", name) in NOT_IN_SCENARIOS:
            with pytest.raises(ScenarioError, match="cannot be described by a scenario file"):
                build_hydrodynamics(trial)
        else:
            build_hydrodynamics(trial)
