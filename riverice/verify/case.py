"""A verification case and what it returns: :class:`Case`, :class:`CaseResult`, :class:`Metric`."""

from __future__ import annotations

import inspect
import math
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from riverice.validation import check_choice

COMPARISONS: tuple[str, ...] = ("<=", ">=")
"""How a metric is held against its tolerance: ``value <= tolerance`` (an error
bound, the usual case) or ``value >= tolerance`` (a lower bound)."""


@dataclass
class Metric:
    """One measured number of a case with its tolerance and the reason for that tolerance.

    Parameters
    ----------
    name : str
        Short name, e.g. ``"relative L2 error of thickness"``.
    value : float
        The measured value (in ``unit``).
    tolerance : float
        The bound it is held to (in ``unit``).
    reason : str
        Why this tolerance: what limits the accuracy, where the number comes from.
    unit : str
        Unit of value and tolerance (``"1"`` for dimensionless, ``"m"``, ...).
    passed : bool or None
        None (default) means: computed from ``comparison``. A non-finite value
        never passes.
    comparison : {"<=", ">="}
        ``value <= tolerance`` (default) or ``value >= tolerance``.
    """

    name: str
    value: float
    tolerance: float
    reason: str
    unit: str = "1"
    passed: bool | None = None
    comparison: str = "<="

    def __post_init__(self) -> None:
        check_choice("comparison", self.comparison, COMPARISONS)
        self.value = float(self.value)
        self.tolerance = float(self.tolerance)
        if self.passed is None:
            if not math.isfinite(self.value):
                self.passed = False
            elif self.comparison == "<=":
                self.passed = self.value <= self.tolerance
            else:
                self.passed = self.value >= self.tolerance
        self.passed = bool(self.passed)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Metric:
        """The metric back from :meth:`to_dict`'s dict (non-finite strings become floats)."""
        return cls(name=d["name"], value=float(d["value"]), tolerance=float(d["tolerance"]),
                   reason=d["reason"], unit=d.get("unit", "1"), passed=d.get("passed"),
                   comparison=d.get("comparison", "<="))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (non-finite numbers become the strings "nan", "inf", "-inf")."""
        return {
            "name": self.name,
            "value": _json_number(self.value),
            "tolerance": _json_number(self.tolerance),
            "comparison": self.comparison,
            "unit": self.unit,
            "passed": self.passed,
            "reason": self.reason,
        }


def _json_number(x: float) -> float | str:
    return x if math.isfinite(x) else str(x)


def _json_ready(value: Any) -> Any:
    """``value`` with every non-finite float (also numpy scalars) turned into its string."""
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    if isinstance(value, bool | int | str) or value is None:
        return value
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    return _json_number(x)


STATUSES: tuple[str, ...] = ("pass", "fail", "xfail", "xpass", "error")
"""Outcomes of a case: ``xfail`` is an expected failure that did fail (documented,
not counted as a failure); ``xpass`` an expected failure that passed (flagged:
the mark is stale); ``error`` a crash or a case without metrics."""


@dataclass
class CaseResult:
    """Everything a case measured.

    Attributes
    ----------
    name : str
        Case name (set by :meth:`Case.run`).
    metrics : list of Metric
        The measured numbers; a case with none is an error (it cannot fail).
    figures : list of Path
        PNG files written by the case (inside its output folder).
    notes : list of str
        Free text for the report (set-up, parameters, observations).
    expected_failure : bool
        The case is known to miss a tolerance; ``xfail_reason`` says why, with
        the measured error.
    xfail_reason : str
        Reason for the expected failure.
    wall_time : float
        Seconds the case took (set by :meth:`Case.run`).
    error : str or None
        Traceback if the case crashed.
    data : dict
        Further JSON-serialisable numbers for the JSON report (SI units; say
        which in the key or in ``notes``).
    """

    name: str = ""
    metrics: list[Metric] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    expected_failure: bool = False
    xfail_reason: str = ""
    wall_time: float = 0.0
    error: str | None = None
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """True if the case ran, has metrics, and every metric passed."""
        return self.error is None and bool(self.metrics) and all(m.passed for m in self.metrics)

    @property
    def status(self) -> str:
        """One of :data:`STATUSES`."""
        if self.error is not None:
            return "error"
        if self.expected_failure:
            return "xpass" if self.passed else "xfail"
        return "pass" if self.passed else "fail"

    @property
    def is_failure(self) -> bool:
        """True for the statuses that make ``riverice verify`` exit non-zero (fail, error)."""
        return self.status in ("fail", "error")

    @classmethod
    def from_dict(cls, d: dict[str, Any], base: Path | None = None) -> CaseResult:
        """The result back from :meth:`to_dict`'s dict; relative figures joined to ``base``.

        Used to rebuild a report from its ``report.json`` (e.g. when only some
        cases are rerun). ``data`` comes back as stored (non-finite numbers as strings).
        """
        figures = [Path(f) if base is None or Path(f).is_absolute() else Path(base) / f
                   for f in d.get("figures", [])]
        return cls(name=d["name"], metrics=[Metric.from_dict(m) for m in d.get("metrics", [])],
                   figures=figures, notes=list(d.get("notes", [])),
                   expected_failure=bool(d.get("expected_failure", False)),
                   xfail_reason=d.get("xfail_reason", ""),
                   wall_time=float(d.get("wall_time_s", 0.0)), error=d.get("error"),
                   data=dict(d.get("data", {})))

    def to_dict(self, relative_to: Path | None = None) -> dict[str, Any]:
        """JSON-ready dict; figure paths relative to ``relative_to`` if given."""

        def rel(p: Path) -> str:
            p = Path(p)
            if relative_to is not None:
                try:
                    return p.resolve().relative_to(Path(relative_to).resolve()).as_posix()
                except ValueError:
                    pass
            return p.as_posix()

        return {
            "name": self.name,
            "status": self.status,
            "passed": self.passed,
            "expected_failure": self.expected_failure,
            "xfail_reason": self.xfail_reason,
            "wall_time_s": self.wall_time,
            "metrics": [m.to_dict() for m in self.metrics],
            "figures": [rel(f) for f in self.figures],
            "notes": list(self.notes),
            "error": self.error,
            "data": _json_ready(self.data),
        }


CaseFunction = Callable[[Path, bool], CaseResult]
"""Signature of a case body: ``function(out_dir, quick) -> CaseResult``."""


@dataclass
class Case:
    """A named verification case.

    Parameters
    ----------
    name : str
        Short name used on the command line (``riverice verify NAME``).
    description : str
        One paragraph: what is compared with what.
    function : callable
        ``function(out_dir: Path, quick: bool) -> CaseResult``; writes its
        figures into ``out_dir``. ``quick`` asks for a cheaper run (coarser,
        shorter) with tolerances stated for that run.
    expected_failure : bool
        Mark the case as a known failure (the reason must give the measured
        error); the case may also set this on its result.
    xfail_reason : str
        Why it is expected to fail.
    source : Path or None
        File the case came from (set by discovery).
    """

    name: str
    description: str
    function: CaseFunction
    expected_failure: bool = False
    xfail_reason: str = ""
    source: Path | None = None

    def __post_init__(self) -> None:
        if not self.name or not isinstance(self.name, str):
            raise ValueError(f"name = {self.name!r}: a case needs a non-empty string name")
        if self.expected_failure and not self.xfail_reason:
            raise ValueError(
                f"xfail_reason = '' for case {self.name!r}: an expected failure must say why"
            )

    @property
    def offers_refinement(self) -> bool:
        """Whether the case body takes ``refine`` (a refinement run beyond its full mode)."""
        try:
            return "refine" in inspect.signature(self.function).parameters
        except (TypeError, ValueError):
            return False

    def run(self, out_dir: Path | str, quick: bool = False, refine: bool = False) -> CaseResult:
        """Run the case into ``out_dir`` (created), time it and catch crashes.

        A crash becomes a result with status ``"error"`` and the traceback, so
        one broken case does not stop the others. ``refine`` is passed to a case
        body that takes it (:attr:`offers_refinement`) and ignored otherwise.
        """
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        try:
            if refine and self.offers_refinement:
                result = self.function(out, quick, refine=True)
            else:
                result = self.function(out, quick)
            if not isinstance(result, CaseResult):
                raise TypeError(
                    f"case {self.name!r} returned {type(result).__name__}, expected CaseResult"
                )
            if not result.metrics and result.error is None:
                result.error = f"case {self.name!r} produced no metrics, so it cannot fail"
        except Exception:
            result = CaseResult(error=traceback.format_exc())
        result.wall_time = time.perf_counter() - start
        result.name = self.name
        if self.expected_failure and not result.expected_failure:
            result.expected_failure = True
            result.xfail_reason = self.xfail_reason
        return result
