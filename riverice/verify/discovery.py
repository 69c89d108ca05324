"""Finding the verification cases: the repository's top-level ``verification/`` folder."""

from __future__ import annotations

import importlib.util
import re
import sys
import traceback
from pathlib import Path

from riverice.verify.case import Case, CaseResult

_MARKER = re.compile(r"^(CASE\s*[:=]|def\s+make_case\s*\()", re.MULTILINE)


def default_cases_dir() -> Path:
    """``verification/`` beside the ``riverice`` package (a source checkout or editable install)."""
    import riverice

    return Path(riverice.__file__).resolve().parent.parent / "verification"


def find_cases_dir(cases_dir: Path | str | None = None) -> Path:
    """The folder holding the case scripts.

    Parameters
    ----------
    cases_dir : path, optional
        Explicit folder (``--cases-dir``). Without it: ``verification/`` beside
        the package, then ``./verification``.

    Raises
    ------
    FileNotFoundError
        Naming the folders tried and how to point at the right one.
    """
    if cases_dir is not None:
        path = Path(cases_dir)
        if not path.is_dir():
            raise FileNotFoundError(f"cases_dir = {str(path)!r} is not a directory")
        return path
    tried = [default_cases_dir()]
    if (Path.cwd() / "verification").resolve() != tried[0]:
        tried.append(Path.cwd() / "verification")
    for path in tried:
        if path.is_dir():
            return path
    raise FileNotFoundError(
        "no verification/ folder found (tried "
        + ", ".join(repr(str(p)) for p in tried)
        + "); the cases live in the source repository: run from a checkout or pass --cases-dir"
    )


def _load_error_case(name: str, path: Path, message: str) -> Case:
    def failing(_out: Path, _quick: bool) -> CaseResult:
        return CaseResult(error=message)

    return Case(
        name=name,
        description=f"(could not be loaded from {path.name})",
        function=failing,
        source=path,
    )


def load_cases_from_file(path: Path) -> list[Case]:
    """The cases a script defines: ``CASE`` (a Case or a list of them) or ``make_case()``.

    A script that fails to import, or whose ``CASE``/``make_case`` is not a
    Case, gives one case that reports the error when run (so it shows up in
    the report and fails the run instead of vanishing).
    """
    path = Path(path)
    module_name = f"riverice_verification_cases.{path.stem}"
    try:
        spec = importlib.util.spec_from_file_location(module_name, path)
        if spec is None or spec.loader is None:
            raise ImportError(f"cannot import {path}")
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module
        spec.loader.exec_module(module)
        if hasattr(module, "make_case"):
            found = module.make_case()
        elif hasattr(module, "CASE"):
            found = module.CASE
        else:
            raise AttributeError(f"{path.name} defines neither CASE nor make_case()")
        cases = list(found) if isinstance(found, list | tuple) else [found]
        for c in cases:
            if not isinstance(c, Case):
                raise TypeError(f"{path.name}: expected a riverice.verify.Case, got {c!r}")
            if c.source is None:
                c.source = path
        return cases
    except Exception:
        sys.modules.pop(module_name, None)
        return [_load_error_case(path.stem, path, traceback.format_exc())]


def discover_cases(cases_dir: Path | str | None = None) -> list[Case]:
    """All cases in the cases folder, sorted by name.

    Scripts whose name starts with ``_`` are skipped, and so are scripts that
    do not define ``CASE`` or ``make_case`` at top level (helpers and
    comparison scripts beside the cases), which are not imported at all.

    Raises
    ------
    ValueError
        If two cases share a name.
    FileNotFoundError
        If the folder is not found (see :func:`find_cases_dir`).
    """
    folder = find_cases_dir(cases_dir)
    cases: list[Case] = []
    for path in sorted(folder.glob("*.py")):
        if path.name.startswith("_"):
            continue
        if not _MARKER.search(path.read_text(encoding="utf-8", errors="replace")):
            continue
        cases.extend(load_cases_from_file(path))
    seen: dict[str, Path | None] = {}
    for c in cases:
        if c.name in seen:
            raise ValueError(f"case name {c.name!r} is defined twice ({seen[c.name]}, {c.source})")
        seen[c.name] = c.source
    return sorted(cases, key=lambda c: c.name)


def _key(name: str) -> str:
    return name.lower().replace("-", "_")


def select_cases(cases: list[Case], names: list[str] | None) -> list[Case]:
    """The cases named (``-`` and ``_`` are interchangeable); all if ``names`` is empty.

    Raises
    ------
    ValueError
        For an unknown name, listing the known ones.
    """
    if not names:
        return list(cases)
    by_key = {_key(c.name): c for c in cases}
    chosen = []
    for n in names:
        if _key(n) not in by_key:
            known = ", ".join(c.name for c in cases) or "(none found)"
            raise ValueError(f"unknown verification case {n!r}; known: {known}")
        chosen.append(by_key[_key(n)])
    return chosen
