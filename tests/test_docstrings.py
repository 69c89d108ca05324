"""Every public module, class, function and method of riverice has a numpydoc docstring.

The check uses :func:`numpydoc.validate.validate` on every public object and enforces
the codes in :data:`ENFORCED`:

* GL08 -- the object has a docstring (a method that overrides a documented base-class
  method without its own docstring inherits it, as autodoc shows it; that is accepted);
* SS01, SS03 -- it starts with a one-line summary that ends with a period (SS02, "starts
  with a capital letter", is not enforced: summaries here often start with the symbol
  they define, e.g. ``q_i = V Delta H (1 - N), m^2/s (eq. 8)``);
* GL06, GL07 -- numpydoc sections are known ones and in the standard order;
* PR02, PR10 -- the Parameters section documents no parameter the signature lacks,
  and writes ``name : type`` with a space before the colon.

Public means: a module whose dotted path has no component starting with ``_``, and,
in it, every class and function defined there whose name does not start with ``_``,
plus the public methods and properties those classes define themselves.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

import riverice

ENFORCED = {"GL08", "SS01", "SS03", "GL06", "GL07", "PR02", "PR10"}


def _public_modules() -> list[str]:
    names = ["riverice"]
    for info in pkgutil.walk_packages(riverice.__path__, prefix="riverice."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def _own_doc(obj) -> str | None:
    if isinstance(obj, property):
        return obj.fget.__doc__ if obj.fget else None
    return getattr(obj, "__doc__", None)


def _public_objects() -> list[str]:
    """Dotted names of every public object to validate."""
    found = []
    for modname in _public_modules():
        module = importlib.import_module(modname)
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != modname:
                continue
            if inspect.isclass(obj):
                found.append(f"{modname}.{name}")
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if isinstance(member, staticmethod | classmethod):
                        member = member.__func__
                    if not (inspect.isfunction(member) or isinstance(member, property)):
                        continue
                    if not _own_doc(member) and inspect.getdoc(getattr(obj, attr)):
                        continue  # inherits the documented base-class docstring
                    found.append(f"{modname}.{name}.{attr}")
            elif inspect.isfunction(obj):
                found.append(f"{modname}.{name}")
    return found


OBJECTS = _public_objects()


def test_public_objects_were_found():
    assert "riverice.registry.Registry" in OBJECTS
    assert "riverice.registry.Registry.get" in OBJECTS


@pytest.mark.parametrize("name", _public_modules())
def test_module_docstring(name):
    """numpydoc cannot validate modules; check GL08, SS01 and SS03 by hand."""
    doc = inspect.getdoc(importlib.import_module(name)) or ""
    assert doc.strip(), f"GL08: module {name} has no docstring"
    summary = doc.strip().splitlines()[0].strip()
    assert summary.endswith("."), f"SS03: summary of module {name} does not end with a period"


@pytest.mark.parametrize("name", [n for n in OBJECTS if n not in set(_public_modules())])
def test_numpydoc_docstring(name):
    from numpydoc.validate import validate

    result = validate(name)
    errors = [f"{code}: {message}" for code, message in result["errors"] if code in ENFORCED]
    assert not errors, f"{name} ({result.get('file')}:{result.get('file_line')}): " + "; ".join(
        errors
    )
