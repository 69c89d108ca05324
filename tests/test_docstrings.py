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


def _callable_of(name: str):
    modname, _, attr = name.rpartition(".")
    try:
        owner = importlib.import_module(modname)
    except ModuleNotFoundError:  # a method: modname is module.Class
        mod, _, cls = modname.rpartition(".")
        owner = getattr(importlib.import_module(mod), cls)
    obj = inspect.getattr_static(owner, attr)
    if isinstance(obj, staticmethod | classmethod):
        obj = obj.__func__
    if isinstance(obj, property):
        obj = obj.fget
    return obj if inspect.isfunction(obj) else None


FUNCTIONS = [n for n in OBJECTS if n not in set(_public_modules()) and _callable_of(n)]
"""The public functions, methods and properties (plain Python: numba kernels are not
functions to :mod:`inspect`, their types are the compiled signatures)."""


def test_public_functions_were_found():
    assert "riverice.analytic.jam_thickness_eq48" in FUNCTIONS
    assert "riverice.registry.Registry.get" in FUNCTIONS
    assert "riverice.registry.Registry" not in FUNCTIONS


@pytest.mark.parametrize("name", FUNCTIONS)
def test_public_functions_have_type_hints(name):
    """Every parameter (bar self, cls, *args and **kwargs) and the return are annotated."""
    func = _callable_of(name)
    sig = inspect.signature(func)
    bare = [p.name for p in sig.parameters.values()
            if p.name not in ("self", "cls") and p.annotation is inspect.Parameter.empty
            and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    assert not bare, f"{name}: parameters without a type hint: {', '.join(bare)}"
    assert sig.return_annotation is not inspect.Signature.empty, f"{name}: no return type hint"
