"""Load scenarios: from a TOML file or a built-in name, with ``--set`` overrides."""

from __future__ import annotations

import copy
import difflib
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from riverice.scenario import toml_writer
from riverice.scenario.errors import ScenarioError, ScenarioFileNotFoundError
from riverice.scenario.plugins import is_file_entry, resolve_entry
from riverice.scenario.validate import validate

#: Name of the resolved scenario file written beside a run's output.
RESOLVED_NAME = "scenario.toml"


def builtin_names() -> list[str]:
    """Names of the built-in scenarios (the TOML files shipped in ``riverice/scenario/builtin``)."""
    folder = resources.files("riverice.scenario") / "builtin"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def builtin_text(name: str) -> str:
    """TOML text of the built-in scenario ``name``.

    Raises
    ------
    ScenarioError
        If there is no such built-in scenario (the message lists them).
    """
    names = builtin_names()
    if name not in names:
        close = difflib.get_close_matches(name, names, n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise ScenarioFileNotFoundError(
            f"no scenario file or built-in scenario named {name!r}.{hint} "
            f"Built-in scenarios: {', '.join(names)}",
            None,
        )
    return (resources.files("riverice.scenario") / "builtin" / f"{name}.toml").read_text("utf-8")


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text; a syntax error becomes a :class:`ScenarioError` naming ``source``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source} is not valid TOML: {exc}") from None


def parse_override(item: str) -> tuple[list[str], Any]:
    """Split ``"ice.thickness=0.3"`` into (``["ice", "thickness"]``, ``0.3``).

    The value is read as a TOML value (``0.3``, ``true``, ``[1, 2]``, ``"text"``);
    anything that is not valid TOML is taken as a plain string, so that
    ``methods.kernel=gaussian`` works without quotes. An alias of
    :data:`~riverice.scenario.schema.KEY_ALIASES` (``flow.discharge``) names its key.
    """
    if "=" not in item:
        raise ScenarioError(f"--set {item!r}: expected KEY=VALUE, e.g. ice.thickness=0.3")
    from riverice.scenario.schema import KEY_ALIASES

    key, text = item.split("=", 1)
    key = KEY_ALIASES.get(key.strip(), key.strip())  # flow.discharge = hydraulics.discharge
    path = [p.strip() for p in key.split(".")]
    if len(path) < 2 or not all(path):
        raise ScenarioError(
            f"--set {item!r}: KEY must be section.key (e.g. ice.thickness), got {key!r}"
        )
    try:
        value = tomllib.loads(f"v = {text.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = text.strip()
    return path, value


def _from_here(name: str) -> str:
    """A file name typed on the command line, made absolute against the current folder."""
    given = Path(name).expanduser()
    return str(given if given.is_absolute() else Path.cwd() / given)


def apply_overrides(raw: dict[str, Any], overrides: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Return a copy of ``raw`` with each ``KEY=VALUE`` override applied (validated later).

    A relative file path given here (a key of type ``path``, e.g.
    ``hydraulics.bathymetry=reach.csv``, or a plug-in file in ``scenario.plugins``) is
    taken relative to the current directory,
    where the user typed it, not to the scenario file's folder.
    """
    from riverice.scenario.schema import SCHEMA

    out = copy.deepcopy(raw)
    for item in overrides:
        path, value = parse_override(item)
        spec = SCHEMA.get(path[0], {}).get(path[-1]) if len(path) == 2 else None
        if spec is not None and spec.kind == "path" and isinstance(value, str) and value:
            value = _from_here(value)
        if spec is not None and spec.kind == "modules" and isinstance(value, list):
            value = [_from_here(v) if isinstance(v, str) and is_file_entry(v) else v
                     for v in value]
        table = out
        for part in path[:-1]:
            nxt = table.setdefault(part, {})
            if not isinstance(nxt, dict):
                raise ScenarioError(f"--set {item!r}: {part!r} is a value, not a table")
            table = nxt
        table[path[-1]] = value
    return out


@dataclass
class Scenario:
    """A validated scenario with every default filled in.

    Attributes
    ----------
    data : dict
        The resolved scenario: section -> key -> value (SI units).
    source : str
        Where it came from: a file path or ``"builtin:<name>"``.
    overrides : list of str
        The ``--set`` overrides applied on top of the source.
    rerun : str
        How to reproduce the run from the written file, for its header (default: a
        plain ``riverice run`` of it reproduces it exactly).
    """

    data: dict[str, Any]
    source: str = ""
    overrides: list[str] = field(default_factory=list)
    rerun: str = "Re-run exactly with: riverice run <this file>"

    @property
    def name(self) -> str:
        """The scenario's name (``scenario.name``)."""
        return str(self.data["scenario"]["name"])

    def __getitem__(self, section: str) -> dict[str, Any]:
        return self.data[section]

    def get(self, dotted: str) -> Any:
        """Value of a dotted key, e.g. ``scenario.get("ice.thickness")``."""
        node: Any = self.data
        for part in dotted.split("."):
            node = node[part]
        return node

    def to_toml(self) -> str:
        """The resolved scenario as TOML text; loading it gives the same scenario."""
        header = (
            "Resolved riverice scenario: every key with its value, defaults filled in.\n"
            f"source: {self.source or '(dictionary)'}\n"
            + (f"overrides: {' '.join(self.overrides)}\n" if self.overrides else "")
            + self.rerun
        )
        return toml_writer.dumps(self.data, header=header)

    def write(self, path: str | Path) -> Path:
        """Write :meth:`to_toml` to ``path`` atomically (temporary file, then rename)."""
        from riverice.io.atomic import atomic_write_text

        return atomic_write_text(Path(path), self.to_toml())


def from_dict(
    raw: dict[str, Any],
    overrides: list[str] | tuple[str, ...] = (),
    base_dir: Path | None = None,
    source: str = "",
    registries: dict[str, Any] | None = None,
    warn_unused: bool = True,
    plugins: list[str] | tuple[str, ...] = (),
) -> Scenario:
    """Validate a scenario given as a dictionary (sections of keys); see :func:`load_scenario`."""
    merged = apply_overrides(raw, overrides)
    if plugins:
        section = merged.setdefault("scenario", {})
        if not isinstance(section, dict):
            raise ScenarioError(f"'scenario' must be a table ([scenario]) of keys, got "
                                f"{section!r}", "scenario")
        own = section.get("plugins", [])
        if not isinstance(own, list):
            raise ScenarioError(f"scenario.plugins = {own!r} is not allowed; allowed: a list "
                                "of .py files (relative to the scenario) or module names",
                                "scenario.plugins")
        extra = [resolve_entry(p, Path.cwd(), name="--plugin") for p in plugins]
        section["plugins"] = [*own, *(p for p in extra if p not in own)]
    return Scenario(validate(merged, base_dir, registries, warn_unused), source,
                    list(overrides))


def load_scenario(
    source: str | Path | None = None,
    overrides: list[str] | tuple[str, ...] = (),
    registries: dict[str, Any] | None = None,
    warn_unused: bool = True,
    plugins: list[str] | tuple[str, ...] = (),
) -> Scenario:
    """Load, override and validate a scenario.

    Parameters
    ----------
    source : str or Path, optional
        A TOML file, or the name of a built-in scenario (see :func:`builtin_names`);
        default ``"default"``. A name that is an existing file is read as a file.
    overrides : sequence of str
        ``KEY=VALUE`` items (``"ice.thickness=0.3"``) applied before validation.
    registries : dict, optional
        Passed to :func:`~riverice.scenario.validate.validate`.
    warn_unused : bool
        Warn about [hydraulics] keys that the scenario's hydrodynamics does not read
        (default True; False for a reader that uses them its own way, such as the
        static-jam sweep member: a flag, because ``warnings.catch_warnings`` is not
        safe in the threads of a sweep).
    plugins : sequence of str
        Plug-ins added to ``scenario.plugins`` (``riverice run --plugin``): ``.py`` files
        relative to the current folder, or module names. They are imported before the
        methods are looked up and recorded in the resolved scenario.

    Raises
    ------
    ScenarioError
        Malformed TOML, an unknown key, a wrong type or range, an unknown method.
    ScenarioFileNotFoundError
        If ``source`` is neither a file nor a built-in name, or a file it names is missing.
    """
    source = "default" if source is None else source
    path = Path(source).expanduser()
    if path.is_file():
        try:
            text = path.read_text("utf-8")
        except UnicodeDecodeError as exc:
            raise ScenarioError(f"scenario file {path} is not UTF-8 text: {exc}") from None
        raw = parse_toml(text, f"scenario file {path}")
        return from_dict(raw, overrides, path.resolve().parent, str(path.resolve()), registries,
                         warn_unused, plugins)
    if path.is_dir() and str(source) not in builtin_names():
        raise ScenarioError(f"{path} is a folder, not a scenario file (a TOML file or a "
                            "built-in name: see `riverice list`)")
    if path.suffix == ".toml" or len(path.parts) > 1:
        raise ScenarioFileNotFoundError(f"scenario file {path} does not exist")
    text = builtin_text(str(source))
    raw = parse_toml(text, f"built-in scenario {source!r}")
    folder = Path(str(resources.files("riverice.scenario") / "builtin"))
    return from_dict(raw, overrides, folder, f"builtin:{source}", registries, warn_unused,
                     plugins)
