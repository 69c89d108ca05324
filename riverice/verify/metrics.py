"""Error norms and convergence orders that verification cases report."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def relative_l2_error(computed: ArrayLike, reference: ArrayLike,
                      weights: ArrayLike | None = None) -> float:
    """``||computed - reference||_2 / ||reference||_2`` (optionally weighted, e.g. by dx).

    Raises
    ------
    ValueError
        If the shapes differ or the reference has zero norm.
    """
    a = np.asarray(computed, dtype=np.float64)
    b = np.asarray(reference, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"computed has shape {a.shape} but reference has shape {b.shape}")
    w = np.ones_like(b) if weights is None else np.broadcast_to(np.asarray(weights, float), b.shape)
    den = math.sqrt(float(np.sum(w * b * b)))
    if den == 0.0:
        raise ValueError("reference has zero norm: a relative error is undefined")
    return math.sqrt(float(np.sum(w * (a - b) ** 2))) / den


def relative_linf_error(computed: ArrayLike, reference: ArrayLike) -> float:
    """``max |computed - reference| / max |reference|``.

    Raises
    ------
    ValueError
        If the shapes differ or the reference is zero everywhere.
    """
    a = np.asarray(computed, dtype=np.float64)
    b = np.asarray(reference, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"computed has shape {a.shape} but reference has shape {b.shape}")
    den = float(np.max(np.abs(b))) if b.size else 0.0
    if den == 0.0:
        raise ValueError("reference is zero everywhere: a relative error is undefined")
    return float(np.max(np.abs(a - b))) / den


def observed_order(error_coarse: float, error_fine: float, refinement: float = 2.0) -> float:
    """Observed convergence order ``log(e_coarse / e_fine) / log(refinement)``.

    NaN if either error is not positive (e.g. exactly zero), so that a metric
    built on it fails rather than passes by accident.
    """
    if not (error_coarse > 0 and error_fine > 0) or refinement <= 1:
        return math.nan
    return math.log(error_coarse / error_fine) / math.log(refinement)
