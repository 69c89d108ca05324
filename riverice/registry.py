"""Name-to-class registries for the method families.

Every family (kernels, neighbour searches, constitutive laws, boundary
treatments, hydrodynamic models, integrators) keeps one :class:`Registry`, so
that a scenario, a test or a tutorial can say ``kernel = "gaussian"`` and get
the class without importing it by path.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from typing import Any, Generic, TypeVar

T = TypeVar("T")


class Registry(Generic[T]):
    """A mapping from short method names to the classes that implement them.

    Parameters
    ----------
    family : str
        Human-readable family name used in error messages, e.g. ``"kernel"``.

    Examples
    --------
    >>> reg = Registry("kernel")
    >>> @reg.register("box")
    ... class Box:
    ...     pass
    >>> reg.get("box") is Box
    True
    """

    def __init__(self, family: str) -> None:
        self.family = family
        self._classes: dict[str, type[T]] = {}

    def register(self, name: str) -> Callable[[type[T]], type[T]]:
        """Return a class decorator that registers the class under ``name``.

        A name taken by another class is refused, except by a new definition of the
        same class (same module and qualified name: a notebook cell run again), which
        replaces the old one.
        """
        key = name.lower()

        def decorator(cls: type[T]) -> type[T]:
            old = self._classes.get(key)
            redefined = old is not None and (old.__module__, old.__qualname__) == (
                cls.__module__, cls.__qualname__)
            if old is not None and old is not cls and not redefined:
                raise ValueError(
                    f"{self.family} name {name!r} is already registered to "
                    f"{self._classes[key].__qualname__}"
                )
            self._classes[key] = cls
            cls.registry_name = key  # type: ignore[attr-defined]
            return cls

        return decorator

    def get(self, name: str) -> type[T]:
        """Return the class registered under ``name`` (case-insensitive).

        Raises
        ------
        ValueError
            If ``name`` is unknown; the message lists the known names and the
            closest match.
        """
        if not isinstance(name, str):
            raise TypeError(f"{self.family} name must be a string, got {name!r}")
        key = name.lower()
        if key not in self._classes:
            known = ", ".join(sorted(self._classes)) or "(none registered)"
            close = difflib.get_close_matches(key, list(self._classes), n=1)
            hint = f" Did you mean {close[0]!r}?" if close else ""
            raise ValueError(f"unknown {self.family} {name!r}; known: {known}.{hint}")
        return self._classes[key]

    def create(self, name: str, **params: Any) -> T:
        """Instantiate the class registered under ``name`` with ``params``."""
        return self.get(name)(**params)

    def available(self) -> list[str]:
        """Return the registered names, sorted."""
        return sorted(self._classes)

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name.lower() in self._classes

    def __repr__(self) -> str:
        return f"Registry({self.family!r}, {self.available()})"
