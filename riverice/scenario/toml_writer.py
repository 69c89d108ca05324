"""A small TOML writer for resolved scenarios (the standard library only reads TOML).

It writes what scenarios contain: tables of strings, booleans, integers,
floats (``repr`` round-trips exactly, ``inf``/``nan`` as TOML spells them),
and (nested) lists of those. Reading the output back with :mod:`tomllib`
gives the same dictionary; a test checks that.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _basic_string(text: str) -> str:
    """A TOML basic string; JSON escapes every control character TOML forbids but DEL."""
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _key(name: str) -> str:
    return name if _BARE_KEY.match(name) else _basic_string(name)


def format_value(value: Any) -> str:
    """One TOML value (no tables), e.g. ``0.2``, ``"gaussian"``, ``[[0.0, 1.0], [2.0, 3.0]]``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _basic_string(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} value {value!r} as TOML")


def dumps(document: dict[str, Any], header: str = "") -> str:
    """Serialise a dictionary of tables (nested dicts become ``[a.b]`` tables) to TOML text."""
    lines: list[str] = []
    if header:
        lines += [f"# {line}".rstrip() for line in header.splitlines()]
        lines.append("")

    def table(path: list[str], body: dict[str, Any]) -> None:
        scalars = {k: v for k, v in body.items() if not isinstance(v, dict) and v is not None}
        subtables = {k: v for k, v in body.items() if isinstance(v, dict)}
        if path and (scalars or not subtables):
            lines.append("[" + ".".join(_key(p) for p in path) + "]")
        for k, v in scalars.items():
            lines.append(f"{_key(k)} = {format_value(v)}")
        if path and (scalars or not subtables):
            lines.append("")
        for k, v in subtables.items():
            table([*path, k], v)

    table([], document)
    return "\n".join(lines).rstrip() + "\n"
