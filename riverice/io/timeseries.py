"""Time series of a run: ice volume in, out and in the domain, and boom loads.

:class:`TimeSeries` collects one record per sample (simulated time, step,
time step, parcel count, ice volumes in m^3, and for each boom its total load
in N, its largest load per unit length in N/m and the load distribution
along it in N/m) and writes them as one netCDF file with dimension ``time``
(rewritten atomically each time, so the file on disk is always complete).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

import riverice
from riverice.io.atomic import atomic_write
from riverice.io.reading import load_dataset
from riverice.io.state import boom_loads_of, ice_budget_of, sim_dt, sim_step, sim_time

_ATTRS: dict[str, dict[str, str]] = {
    "step": {"long_name": "time steps taken"},
    "dt": {"units": "s", "long_name": "last ice time step (eq. 36)"},
    "n_parcels": {"long_name": "number of ice parcels in the domain"},
    "ice_volume_domain": {"units": "m3", "long_name": "ice volume in the domain, sum m / rho_i"},
    "ice_volume_in": {"units": "m3", "long_name": "cumulative ice volume that entered"},
    "ice_volume_out": {"units": "m3", "long_name": "cumulative ice volume that left"},
}


class TimeSeries:
    """Collects samples of a running simulation and writes them to netCDF.

    Parameters
    ----------
    rho_ice : float
        Ice density used to turn parcel mass into volume, kg/m^3.
    """

    def __init__(self, rho_ice: float = 917.0) -> None:
        self.rho_ice = float(rho_ice)
        self.records: list[dict[str, Any]] = []

    def sample(self, sim: Any) -> None:
        """Append one record for the current state of ``sim``."""
        rec: dict[str, Any] = {
            "time": sim_time(sim),
            "step": sim_step(sim),
            "dt": sim_dt(sim),
            "n_parcels": int(sim.parcels.n),
        }
        rec.update(ice_budget_of(sim, self.rho_ice))
        rec["booms"] = [
            {"station": b["station"].copy(), "load": b["load"].copy()} for b in boom_loads_of(sim)
        ]
        self.records.append(rec)

    def dataset(self) -> xr.Dataset:
        """The records as an :class:`xarray.Dataset` with dimension ``time``."""
        recs = self.records
        coords = {
            "time": (
                "time",
                np.array([r["time"] for r in recs], float),
                {"units": "s", "standard_name": "time"},
            )
        }
        data: dict[str, Any] = {}
        for name, attrs in _ATTRS.items():
            dtype = np.int64 if name in ("step", "n_parcels") else float
            data[name] = ("time", np.array([r[name] for r in recs], dtype=dtype), attrs)
        n_booms = max((len(r["booms"]) for r in recs), default=0)
        for k in range(n_booms):
            loads = [r["booms"][k] if k < len(r["booms"]) else None for r in recs]
            total, peak = [], []
            for b in loads:
                if b is None or b["load"].size == 0:
                    total.append(np.nan)
                    peak.append(np.nan)
                    continue
                s, q = b["station"], b["load"]
                trapezoid = np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(s))
                total.append(float(trapezoid) if q.size > 1 else float(q[0]))
                peak.append(float(np.max(np.abs(q))))
            data[f"boom{k}_total_load"] = (
                "time",
                np.array(total),
                {"units": "N", "long_name": f"boom {k}: load integrated along the boom"},
            )
            data[f"boom{k}_max_load_per_length"] = (
                "time",
                np.array(peak),
                {"units": "N m-1", "long_name": f"boom {k}: largest load per unit length"},
            )
            sizes = {b["load"].size for b in loads if b is not None}
            if len(sizes) == 1 and sizes.pop() > 1:
                st = next(b["station"] for b in loads if b is not None)
                dist = np.array(
                    [b["load"] if b is not None else np.full(st.size, np.nan) for b in loads]
                )
                coords[f"boom{k}_station"] = (
                    f"boom{k}_station",
                    st,
                    {"units": "m", "long_name": f"boom {k}: distance along the boom"},
                )
                data[f"boom{k}_load"] = (
                    ("time", f"boom{k}_station"),
                    dist,
                    {"units": "N m-1", "long_name": f"boom {k}: load per unit length along it"},
                )
        attrs = {
            "Conventions": "CF-1.8",
            "title": "riverice time series",
            "source": f"riverice {riverice.__version__}",
            "n_booms": n_booms,
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def write(self, path: str | Path) -> Path:
        """Write :meth:`dataset` to ``path`` atomically."""
        ds = self.dataset()
        return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"))


def read_timeseries(path: str | Path) -> xr.Dataset:
    """Open a time-series file and load it into memory."""
    return load_dataset(path, "time series")
