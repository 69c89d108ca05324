"""Plug-in modules named by a scenario (``scenario.plugins``), imported before its methods.

A method from outside riverice (a constitutive law, a kernel, a boundary treatment...)
registers itself when its module is imported (``@LAWS.register("my_law")``). A scenario
run from the command line names those modules in ``scenario.plugins``, so that
``methods.law = "my_law"`` can be looked up, and so that ``riverice resume`` can import
them again before it reads a checkpoint that holds their objects.

Each entry is either

* a ``.py`` file (relative to the scenario file, or absolute), imported as the module
  ``riverice_plugin_<stem>`` (a stable name: a checkpoint pickles its classes by it), or
* an importable module name (``mylab.ice_laws``), imported as usual.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import sys
import threading
import traceback
from collections.abc import Iterable
from pathlib import Path

from riverice.scenario.errors import ScenarioError, ScenarioFileNotFoundError

#: Prefix of the module name a plug-in file is imported under.
FILE_MODULE_PREFIX = "riverice_plugin_"

_MODULE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def is_file_entry(entry: str) -> bool:
    """Whether a plug-in entry names a file (ends in ``.py`` or has a folder in it)."""
    return entry.endswith(".py") or "/" in entry or "\\" in entry


def resolve_entry(entry: str, base_dir: Path | None, name: str = "scenario.plugins") -> str:
    """The entry as it is recorded: a file made absolute (against ``base_dir``), or a module.

    Raises
    ------
    ScenarioFileNotFoundError
        A file entry that does not exist.
    ScenarioError
        An entry that is neither a ``.py`` file nor a dotted module name.
    """
    if not isinstance(entry, str) or not entry.strip():
        raise ScenarioError(f"{name}: entry {entry!r} is not allowed; allowed: a .py file "
                            "(relative to the scenario) or an importable module name", name)
    entry = entry.strip()
    if is_file_entry(entry):
        path = Path(entry).expanduser()
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        if path.suffix != ".py":
            raise ScenarioError(f"{name}: {entry!r} is not a .py file; allowed: a .py file "
                                "or an importable module name", name)
        if not path.is_file():
            raise ScenarioFileNotFoundError(
                f"{name}: plug-in file {entry!r} not found (looked for {path.resolve()})", name)
        return str(path.resolve())
    if not _MODULE_NAME.match(entry):
        raise ScenarioError(f"{name}: {entry!r} is neither a .py file nor a module name "
                            "(letters, digits, underscores and dots)", name)
    return entry


def file_module_name(path: Path) -> str:
    """The module name a plug-in file is imported under: ``riverice_plugin_<stem>``."""
    stem = re.sub(r"\W", "_", path.stem)
    return FILE_MODULE_PREFIX + stem


#: One plug-in file is imported at a time: a module is in ``sys.modules`` before its code
#: has run (and registered its methods), so a second thread must wait, not take it.
_IMPORT_LOCK = threading.RLock()


def _import_file(path: Path, name: str) -> None:
    with _IMPORT_LOCK:
        _import_file_locked(path, name)


def _import_file_locked(path: Path, name: str) -> None:
    module_name = file_module_name(path)
    loaded = sys.modules.get(module_name)
    if loaded is not None:
        origin = getattr(loaded, "__file__", None)
        if origin is not None and Path(origin).resolve() == path:
            return  # imported already (a sweep's members, a resumed run)
        raise ScenarioError(
            f"{name}: plug-in file {str(path)!r} would be imported as {module_name!r}, "
            f"which is already the plug-in {origin!r}; rename one of the two files", name)
    spec = importlib.util.spec_from_file_location(module_name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - a .py file always has one
        raise ScenarioError(f"{name}: cannot import {str(path)!r}", name)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[module_name]
        raise ScenarioError(f"{name}: importing plug-in {str(path)!r} failed: "
                            f"{_where(exc, path)}", name) from exc


def _where(exc: BaseException, path: Path | None = None) -> str:
    """``Type: message (file, line N)`` for the innermost frame of the plug-in's code."""
    if isinstance(exc, SyntaxError):
        return f"{type(exc).__name__}: {exc.msg} ({exc.filename}, line {exc.lineno})"
    frames = traceback.extract_tb(exc.__traceback__)
    own = [f for f in frames if path is None or Path(f.filename).resolve() == path]
    at = f" ({own[-1].filename}, line {own[-1].lineno})" if own else ""
    return f"{type(exc).__name__}: {exc}{at}"


def import_plugins(entries: Iterable[str], base_dir: Path | None = None,
                   name: str = "scenario.plugins") -> list[str]:
    """Import each plug-in and return the entries as recorded (files made absolute).

    Parameters
    ----------
    entries : iterable of str
        ``.py`` files (relative to ``base_dir``) or module names.
    base_dir : Path, optional
        Folder relative file names are resolved against (the scenario file's folder).
    name : str
        The key named in error messages.

    Raises
    ------
    ScenarioError
        An entry that cannot be found or whose import fails (the message names the entry,
        and the exception with the plug-in's file and line).
    """
    resolved = []
    for entry in entries:
        entry = resolve_entry(entry, base_dir, name)
        if is_file_entry(entry):
            _import_file(Path(entry), name)
        else:
            try:
                importlib.import_module(entry)
            except ModuleNotFoundError as exc:
                if exc.name is not None and (entry == exc.name
                                             or entry.startswith(exc.name + ".")):
                    raise ScenarioError(
                        f"{name}: no module named {entry!r} is installed or on PYTHONPATH; "
                        f"allowed: an importable module name, or a .py file (a file of "
                        f"yours is named with its .py: {entry.split('.')[-1]}.py)",
                        name) from None
                raise ScenarioError(f"{name}: importing plug-in {entry!r} failed: "
                                    f"{_where(exc)}", name) from exc
            except Exception as exc:
                raise ScenarioError(f"{name}: importing plug-in {entry!r} failed: "
                                    f"{_where(exc)}", name) from exc
        resolved.append(entry)
    return resolved
