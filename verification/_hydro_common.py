"""Shared pieces of the hydrodynamics verification cases: norms, orders, results, plots.

Error norms are relative and weighted by the lumped nodal areas A_i (the discrete
L1/L2 of the P1 fields): ``L1 = sum A|e| / sum A|ref|``, ``L2 = sqrt(sum A e^2 / sum A ref^2)``,
``Linf = max|e| / max|ref|``. The observed order between two levels with mesh sizes
h1 > h2 is ``log(E1/E2) / log(h1/h2)``. Thresholds for comparison are ANUGA's validation
suite: relative L1 <= 1 % on stage/depth and <= 2 % on momentum at the finest level.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: ANUGA-style acceptance thresholds (relative L1) at the finest level.
DEPTH_L1_THRESHOLD = 0.01
DISCHARGE_L1_THRESHOLD = 0.02

REPORT_DIR = Path(__file__).resolve().parent / "report"


def relative_norms(
    error: np.ndarray, reference: np.ndarray, weight: np.ndarray
) -> dict[str, float]:
    """Relative L1, L2 and Linf of ``error`` against ``reference`` with nodal weights."""
    e, r, w = np.abs(error), np.abs(reference), weight
    return {
        "L1": float(np.sum(w * e) / np.sum(w * r)),
        "L2": float(np.sqrt(np.sum(w * e**2) / np.sum(w * r**2))),
        "Linf": float(e.max() / r.max()),
    }


def observed_orders(h: list[float], errors: list[float]) -> list[float]:
    """Observed convergence orders between consecutive levels."""
    return [
        float(np.log(errors[k] / errors[k + 1]) / np.log(h[k] / h[k + 1]))
        for k in range(len(h) - 1)
        if errors[k] > 0 and errors[k + 1] > 0
    ]


@dataclass
class LevelResult:
    """Errors on one mesh level (relative norms; units of the inputs cancel)."""

    h: float
    nodes: int
    steps: int
    depth: dict[str, float]
    discharge: dict[str, float]
    mass_error: float
    extra: dict = field(default_factory=dict)


@dataclass
class HydroCaseResult:
    """Outcome of a verification case over its mesh levels."""

    name: str
    levels: list[LevelResult]
    passed: bool
    criteria: str
    notes: str = ""
    plot: str | None = None
    extra: dict = field(default_factory=dict)

    @property
    def depth_orders(self) -> list[float]:
        """Observed orders of the depth L1 error."""
        return observed_orders([lv.h for lv in self.levels], [lv.depth["L1"] for lv in self.levels])

    @property
    def discharge_orders(self) -> list[float]:
        """Observed orders of the discharge L1 error."""
        return observed_orders(
            [lv.h for lv in self.levels], [lv.discharge["L1"] for lv in self.levels]
        )

    def summary(self) -> str:
        """A readable table of the results."""
        lines = [f"{self.name}: {'PASS' if self.passed else 'FAIL'} ({self.criteria})"]
        lines.append(
            "   h [m]   nodes  steps   depth L1   L2        Linf      | q L1      L2        "
            "Linf      | mass err"
        )
        for lv in self.levels:
            d, q = lv.depth, lv.discharge
            lines.append(
                f"  {lv.h:7.3g} {lv.nodes:6d} {lv.steps:6d}  {d['L1']:.2e} {d['L2']:.2e} "
                f"{d['Linf']:.2e} | {q['L1']:.2e} {q['L2']:.2e} {q['Linf']:.2e} | "
                f"{lv.mass_error:.1e}"
            )
        if len(self.levels) > 1:
            lines.append(
                "  observed order (L1): depth "
                + ", ".join(f"{p:.2f}" for p in self.depth_orders)
                + "; discharge "
                + ", ".join(f"{p:.2f}" for p in self.discharge_orders)
            )
        for k, v in self.extra.items():
            lines.append(f"  {k}: {v}")
        if self.notes:
            lines.append(f"  note: {self.notes}")
        if self.plot:
            lines.append(f"  plot: {self.plot}")
        return "\n".join(lines)


def save_figure(fig, name: str, out_dir=None) -> str:
    """Save a matplotlib figure to ``<out_dir>/<name>.png`` (default ``verification/report``)."""
    folder = REPORT_DIR if out_dir is None else Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return str(path)


def centreline_profile(mesh, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cross-section means of nodal ``values`` against x for a straight x-aligned channel."""
    x = mesh.nodes[:, 0]
    xs, inv = np.unique(np.round(x, 9), return_inverse=True)
    return xs, np.bincount(inv, weights=values) / np.bincount(inv)


def to_case_result(result: HydroCaseResult, extra_metrics=(), order_floor: float | None = None):
    """Convert a :class:`HydroCaseResult` into the runner's ``riverice.verify.CaseResult``.

    Metrics: the finest level's relative L1 errors of depth (<= 1 %) and discharge
    (<= 2 %), optionally the observed depth order between the two coarsest levels
    (>= ``order_floor``), plus ``extra_metrics``.
    """
    from riverice.verify import CaseResult, Metric

    fine = result.levels[-1]
    metrics = [
        Metric(
            f"relative L1 error of depth, finest level (h = {fine.h:g} m)",
            fine.depth["L1"],
            DEPTH_L1_THRESHOLD,
            reason="ANUGA validation threshold on stage (relative L1 <= 1 %)",
        ),
        Metric(
            f"relative L1 error of discharge, finest level (h = {fine.h:g} m)",
            fine.discharge["L1"],
            DISCHARGE_L1_THRESHOLD,
            reason="ANUGA validation threshold on momentum (relative L1 <= 2 %)",
        ),
    ]
    if order_floor is not None and len(result.levels) > 1:
        metrics.append(
            Metric(
                "observed order of the depth L1 error (two coarsest levels)",
                result.depth_orders[0],
                order_floor,
                comparison=">=",
                reason="P1 elements are second order for smooth solutions; the floor allows "
                "for the pre-asymptotic range and the steady-state tolerance",
            )
        )
    metrics.extend(extra_metrics)
    data = {
        "levels": [
            {
                "h_m": lv.h,
                "nodes": lv.nodes,
                "steps": lv.steps,
                "depth": lv.depth,
                "discharge": lv.discharge,
                "mass_error": lv.mass_error,
                **{
                    k: (float(v) if isinstance(v, float | int | bool) else str(v))
                    for k, v in lv.extra.items()
                },
            }
            for lv in result.levels
        ]
    }
    figures = [Path(result.plot)] if result.plot else []
    return CaseResult(
        metrics=metrics, figures=figures, notes=result.summary().splitlines(), data=data
    )


def level_result(
    model,
    h: float,
    depth_ref,
    discharge,
    discharge_ref,
    mass_error: float,
    extra=None,
    scales=None,
) -> LevelResult:
    """The :class:`LevelResult` of a finished ``model`` run on one mesh level.

    Relative norms (:func:`relative_norms`, weighted by the lumped nodal areas) of the
    depth against ``depth_ref`` (m) and of ``discharge`` against ``discharge_ref``
    (m^2/s), relative to the references themselves or to ``scales`` = (depth scale,
    discharge scale) if given; ``h`` the level's mesh size (m), ``mass_error`` its mass
    error.
    """
    area = model.mesh.nodal_area
    depth_scale, discharge_scale = (depth_ref, discharge_ref) if scales is None else scales
    return LevelResult(
        h=h,
        nodes=model.mesh.n_nodes,
        steps=model.steps,
        depth=relative_norms(model.depth - depth_ref, depth_scale, area),
        discharge=relative_norms(discharge - discharge_ref, discharge_scale, area),
        mass_error=mass_error,
        extra={} if extra is None else extra,
    )


def steady_level_result(
    model, h: float, depth_ref, discharge, unit_discharge: float, width: float, steady
) -> LevelResult:
    """:func:`level_result` of a steady-state run against a uniform unit discharge (m^2/s).

    The mass error is |Q_in - Q_out| / Q at the steady state (``width`` in m), and the
    level records whether ``steady`` (a :class:`riverice.hydro.steady.SteadyResult`)
    converged and its residual.
    """
    return level_result(
        model,
        h,
        depth_ref,
        discharge,
        np.full_like(discharge, unit_discharge),
        abs(model.boundary_discharge()["net"]) / (unit_discharge * width),
        {"converged": steady.converged, "residual": steady.residual},
    )


def meets_thresholds(levels: list[LevelResult], steady: bool = True) -> bool:
    """Finest level within the ANUGA thresholds (depth L1 <= 1 %, discharge L1 <= 2 %)
    and, for a steady case (``steady``), every level converged."""
    fine = levels[-1]
    passed = (
        fine.depth["L1"] <= DEPTH_L1_THRESHOLD and fine.discharge["L1"] <= DISCHARGE_L1_THRESHOLD
    )
    if steady:
        passed = passed and all(lv.extra["converged"] for lv in levels)
    return passed


def new_figure(nrows: int = 1, figsize=(7, 3.5), **kwargs):
    """A matplotlib figure and axes drawn off-screen (the Agg backend)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(nrows, 1, figsize=figsize, **kwargs)


def finish_figure(fig, ax, name: str, out_dir, xlabel: str, ylabel: str, title: str) -> str:
    """Label ``ax``, add its legend and save ``fig`` as ``name`` (:func:`save_figure`)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return save_figure(fig, name, out_dir)
