"""The members of a parameter sweep: every combination of the varied values.

A sweep varies some scenario keys, each over a list of values, and runs every
combination (the cartesian product). Each combination is a
:class:`SweepMember` with a stable, file-system-safe name built from its
parameter values, so that its output folder can be found again on a re-run.

>>> members = sweep_members([parse_vary("hydraulics.discharge=566,850"),
...                          parse_vary("hydraulics.manning_ice=0.02,0.06")])
>>> [m.name for m in members][:2]
['discharge=566__manning_ice=0.02', 'discharge=566__manning_ice=0.06']
"""

from __future__ import annotations

import itertools
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from riverice.scenario.schema import KEY_ALIASES  # noqa: F401  (re-exported)

_UNSAFE = re.compile(r"[^A-Za-z0-9._=+-]+")


def canonical_key(key: str) -> str:
    """The scenario key a ``--vary`` key names (resolving :data:`KEY_ALIASES`).

    Raises
    ------
    ValueError
        If ``key`` is not of the form ``section.key``.
    """
    key = key.strip()
    parts = key.split(".")
    if len(parts) < 2 or not all(p.strip() for p in parts):
        raise ValueError(f"vary key = {key!r}; must be section.key, e.g. hydraulics.discharge")
    return KEY_ALIASES.get(key, key)


def parse_value(text: str) -> Any:
    """Read one value as a TOML literal (``566``, ``0.02``, ``true``, ``"x"``); else a string."""
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_vary(item: str) -> tuple[str, list[Any]]:
    """Split ``"KEY=V1,V2,..."`` into ``(canonical key, [values])``.

    Raises
    ------
    ValueError
        Missing ``=``, a malformed key, an empty value or repeated values.
    """
    if "=" not in item:
        raise ValueError(
            f"--vary {item!r}: expected KEY=V1,V2,... e.g. hydraulics.discharge=400,566,850"
        )
    key, text = item.split("=", 1)
    key = canonical_key(key)
    pieces = [p for p in text.split(",")]
    if not pieces or any(not p.strip() for p in pieces):
        raise ValueError(f"--vary {item!r}: every value must be non-empty (got {text!r})")
    values = [parse_value(p) for p in pieces]
    if len({repr(v) for v in values}) != len(values):
        raise ValueError(f"--vary {item!r}: values repeat; give each value once")
    return key, values


def format_value(value: Any) -> str:
    """The text of ``value`` in a member name and a ``--set`` override (TOML-compatible)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return value
    return repr(value) if not isinstance(value, float) else f"{value:g}"


@dataclass(frozen=True)
class SweepMember:
    """One combination of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (row-major over the ``--vary`` options, last fastest).
    parameters : tuple of (str, value)
        Scenario key and value, in the order of the ``--vary`` options.
    """

    index: int
    parameters: tuple[tuple[str, Any], ...]

    @property
    def name(self) -> str:
        """File-system-safe folder name, e.g. ``discharge=566__manning_ice=0.02``.

        Keys are shortened to their last part unless two varied keys share it.
        """
        lasts = [k.split(".")[-1] for k, _ in self.parameters]
        labels = [
            last if lasts.count(last) == 1 else key
            for (key, _), last in zip(self.parameters, lasts, strict=True)
        ]
        text = "__".join(
            f"{label}={format_value(v)}"
            for label, (_, v) in zip(labels, self.parameters, strict=True)
        )
        return _UNSAFE.sub("-", text) or "base"

    @property
    def overrides(self) -> list[str]:
        """The member's ``KEY=VALUE`` scenario overrides."""
        out = []
        for k, v in self.parameters:
            text = f'"{v}"' if isinstance(v, str) else format_value(v)
            out.append(f"{k}={text}")
        return out

    def as_dict(self) -> dict[str, Any]:
        """``{key: value}`` of the parameters."""
        return dict(self.parameters)


def sweep_members(varies: Sequence[tuple[str, Sequence[Any]]]) -> list[SweepMember]:
    """Every combination (cartesian product) of the varied values.

    Parameters
    ----------
    varies : sequence of (key, values)
        As returned by :func:`parse_vary`; no sweep (one member, the unchanged
        scenario) if empty.

    Raises
    ------
    ValueError
        If a key is varied twice or a value list is empty.
    """
    keys = [canonical_key(k) for k, _ in varies]
    for k in keys:
        if keys.count(k) > 1:
            raise ValueError(f"vary key {k!r} is given more than once; list its values once")
    for k, values in varies:
        if len(values) == 0:
            raise ValueError(f"vary key {k!r} has no values; give at least one")
    combos = itertools.product(*[list(v) for _, v in varies])
    members = [
        SweepMember(i, tuple(zip(keys, combo, strict=True))) for i, combo in enumerate(combos)
    ]
    names = [m.name for m in members]
    if len(set(names)) != len(names):  # e.g. 1 and 1.0 format alike
        raise ValueError(f"member names collide: {names}; give distinct values")
    return members
