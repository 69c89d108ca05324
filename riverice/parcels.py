"""The ice state: one numpy array per property, one row per ice parcel.

All quantities are SI: metres, seconds, kilograms, pascals. The stress is the
vertically integrated-per-thickness stress of the paper's eq. 5 (N/m^2, so that
``sigma * N * t`` is a force per unit length, N/m).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from riverice.validation import check_finite_array, check_positive_array


def _checked_ids(ids, n: int) -> np.ndarray:
    """``ids`` as int64 after checking that they are ``n`` distinct integers."""
    raw = np.asarray(ids)
    if raw.shape != (n,):
        raise ValueError(f"ids must have shape ({n},), got {raw.shape}")
    if raw.dtype.kind not in "iu":
        whole = raw.dtype.kind == "f" and bool(np.all(np.isfinite(raw) & (raw == np.round(raw))))
        if not whole:
            k = int(np.flatnonzero(~(np.isfinite(raw) & (raw == np.round(raw))))[0]) \
                if raw.dtype.kind == "f" else 0
            raise ValueError(f"ids[{k}] = {raw[k].item()!r} is not an integer; ids must be "
                             "integers")
    out = raw.astype(np.int64)
    uniq, counts = np.unique(out, return_counts=True)
    if (counts > 1).any():
        dup = int(uniq[counts > 1][0])
        raise ValueError(f"ids has {dup} more than once; every parcel needs its own id")
    return out


@dataclass
class Parcels:
    """State of ``n`` SPH ice parcels, structure-of-arrays.

    Attributes
    ----------
    position : ndarray, shape (n, 2)
        Parcel centres r_k at time t^n, m.
    velocity : ndarray, shape (n, 2)
        Parcel velocities V_k at the half step t^(n-1/2) (leapfrog, eq. 35), m/s.
    mass : ndarray, shape (n,)
        Parcel mass m_k, kg (eq. 43: m = dA * rho_i * N * t).
    smoothing_length : ndarray, shape (n,)
        Smoothing length l_k, m (eqs. 41-42).
    density : ndarray, shape (n,)
        Two-dimensional mass density M_k, kg/m^2 (eq. 18).
    concentration : ndarray, shape (n,)
        Area concentration N_k, dimensionless, capped at N_max (section 3.1).
    thickness : ndarray, shape (n,)
        Ice thickness t_k, m (t_io below the cap, M/(rho_i N_max) above it).
    sxx, syy, sxy : ndarray, shape (n,)
        Stress components, Pa (eq. 5 with the corrected eqs. 22-24).
    pressure : ndarray, shape (n,)
        Ice strength P_k of eq. 7, Pa.
    sxx_c, syy_c, sxy_c, pressure_c : ndarray, shape (n,)
        Critical-stoppage memory sigma_ijc and P_c of eq. 50, Pa (NaN = not set).
    prev_speed : ndarray, shape (n,)
        |V| at the previous step, m/s (stoppage condition 2).
    stopped : ndarray of bool, shape (n,)
        Parcel held at rest (speed below 0.5 mm/s after critical stoppage).
    critical : ndarray of bool, shape (n,)
        Parcel in the critical state of eq. 50.
    grounded : ndarray of bool, shape (n,)
        Parcel resting on the bed (section 3.2).
    ids : ndarray of int64, shape (n,)
        Stable identifiers (kept across inflow/outflow).
    initial_density : ndarray, shape (n,)
        M_0 of eq. 42, kg/m^2.
    initial_smoothing_length : ndarray, shape (n,)
        l_0 of eq. 42, m.
    single_layer_thickness : ndarray, shape (n,)
        t_io of section 3.1: the thickness the parcel had as a single layer,
        m; N = M / (rho_i t_io) below the cap. Optional in the constructor
        (default: a copy of ``thickness``).
    """

    position: np.ndarray
    velocity: np.ndarray
    mass: np.ndarray
    smoothing_length: np.ndarray
    density: np.ndarray
    concentration: np.ndarray
    thickness: np.ndarray
    sxx: np.ndarray
    syy: np.ndarray
    sxy: np.ndarray
    pressure: np.ndarray
    sxx_c: np.ndarray
    syy_c: np.ndarray
    sxy_c: np.ndarray
    pressure_c: np.ndarray
    prev_speed: np.ndarray
    stopped: np.ndarray
    critical: np.ndarray
    grounded: np.ndarray
    ids: np.ndarray
    initial_density: np.ndarray
    initial_smoothing_length: np.ndarray
    single_layer_thickness: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.single_layer_thickness is None:
            self.single_layer_thickness = np.array(self.thickness, dtype=np.float64, copy=True)

    @property
    def n(self) -> int:
        """Number of parcels."""
        return int(self.position.shape[0])

    def __len__(self) -> int:
        return self.n

    @classmethod
    def from_arrays(
        cls,
        position: np.ndarray,
        mass: np.ndarray,
        smoothing_length: np.ndarray,
        thickness: np.ndarray,
        concentration: np.ndarray,
        velocity: np.ndarray | None = None,
        ids: np.ndarray | None = None,
    ) -> Parcels:
        """Build parcels from the primary quantities; the rest start at zero/unset.

        The initial mass density is set to ``rho_i N t`` implied by
        ``mass / smoothing_length**2`` until a density pass (eq. 18) replaces it.

        Raises
        ------
        ValueError
            If an array has the wrong shape, a position is not finite, a mass,
            smoothing length or thickness is not > 0, a concentration is outside
            (0, 1], or ``ids`` are not n distinct integers (the message names the
            first bad index and value).
        """
        pos = np.array(position, dtype=np.float64, order="C")  # a copy: never alias the input
        if pos.ndim != 2 or pos.shape[1] != 2:
            raise ValueError(f"position must have shape (n, 2), got {pos.shape}")
        n = pos.shape[0]
        check_finite_array("position", pos)

        def col(name: str, a, positive: bool) -> np.ndarray:
            arr = np.ascontiguousarray(np.broadcast_to(np.asarray(a, np.float64), (n,)))
            arr = arr.copy()
            if positive:
                check_positive_array(name, arr)
            else:
                check_finite_array(name, arr)
            return arr

        m = col("mass", mass, True)
        h = col("smoothing_length", smoothing_length, True)
        t = col("thickness", thickness, True)
        c = col("concentration", concentration, True)
        if (c > 1.0).any():
            k = int(np.flatnonzero(c > 1.0)[0])
            raise ValueError(f"concentration[{k}] = {float(c[k])!r} is outside the allowed "
                             "range (0, 1] (a fraction of the surface)")
        if velocity is None:
            vel = np.zeros((n, 2))
        else:
            vel = np.ascontiguousarray(velocity, dtype=np.float64).copy()
            if vel.shape != (n, 2):
                raise ValueError(f"velocity must have shape ({n}, 2), got {vel.shape}")
            check_finite_array("velocity", vel)
        dens = m / h**2
        nan = np.full(n, np.nan)
        zeros = np.zeros(n)
        return cls(
            position=pos,
            velocity=vel,
            mass=m,
            smoothing_length=h,
            density=dens,
            concentration=c,
            thickness=t,
            sxx=zeros.copy(),
            syy=zeros.copy(),
            sxy=zeros.copy(),
            pressure=zeros.copy(),
            sxx_c=nan.copy(),
            syy_c=nan.copy(),
            sxy_c=nan.copy(),
            pressure_c=nan.copy(),
            prev_speed=np.full(n, np.inf),
            stopped=np.zeros(n, dtype=bool),
            critical=np.zeros(n, dtype=bool),
            grounded=np.zeros(n, dtype=bool),
            ids=np.arange(n, dtype=np.int64) if ids is None else _checked_ids(ids, n),
            initial_density=dens.copy(),
            initial_smoothing_length=h.copy(),
        )

    def array_fields(self) -> list[str]:
        """Names of the per-parcel array attributes."""
        return [f.name for f in fields(self) if f.name != "metadata"]

    def copy(self) -> Parcels:
        """Deep copy of every array."""
        kw = {name: getattr(self, name).copy() for name in self.array_fields()}
        return Parcels(**kw, metadata=dict(self.metadata))

    def select(self, keep: np.ndarray) -> Parcels:
        """Return the parcels where boolean mask or index array ``keep`` selects."""
        kw = {name: getattr(self, name)[keep].copy() for name in self.array_fields()}
        return Parcels(**kw, metadata=dict(self.metadata))

    @staticmethod
    def concatenate(a: Parcels, b: Parcels) -> Parcels:
        """Parcels of ``a`` followed by those of ``b``."""
        kw = {
            name: np.concatenate([getattr(a, name), getattr(b, name)]) for name in a.array_fields()
        }
        return Parcels(**kw, metadata=dict(a.metadata))

    def total_mass(self) -> float:
        """Sum of parcel masses, kg."""
        return float(self.mass.sum())
