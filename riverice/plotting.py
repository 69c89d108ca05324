"""The standard figures of a run, drawn from its output folder (PNG, matplotlib Agg).

* ``thickness.png`` — parcels coloured by ice thickness t, m (last snapshot);
* ``concentration.png`` — parcels coloured by concentration N;
* ``velocity.png`` — parcel velocity arrows coloured by speed, m/s;
* ``profile.png`` — along the channel: water-surface elevation (when a water
  model was sampled) and width-averaged ice volume per unit area N t, m, for
  a few snapshot times;
* ``boom_load.png`` — total boom load (N) and largest load per unit length
  (N/m) against time, for each boom.

Each function takes datasets (as read by :mod:`riverice.io`) and returns a
matplotlib Figure; :func:`standard_figures` writes them all.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

#: the files :func:`standard_figures` writes into ``<folder>/figures`` (and the only
#: ones there that ``riverice run --overwrite`` removes)
STANDARD_FIGURES = ("thickness.png", "concentration.png", "velocity.png", "profile.png",
                    "boom_load.png", "ice_volume.png")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _booms(scenario: dict[str, Any] | None) -> list[np.ndarray]:
    if not scenario:
        return []
    return [np.asarray(b, float) for b in scenario.get("geometry", {}).get("booms", [])]


def _banks(scenario: dict[str, Any] | None) -> list[np.ndarray]:
    if not scenario:
        return []
    geo = scenario["geometry"]
    if geo.get("left_bank") is not None:
        return [np.asarray(geo["left_bank"], float), np.asarray(geo["right_bank"], float)]
    length, width = geo["length"], geo["width"]
    return [np.array([[0.0, 0.0], [length, 0.0]]), np.array([[0.0, width], [length, width]])]


def _map_figsize(scenario: dict[str, Any] | None) -> tuple[float, float]:
    """Figure size (in) that fits the channel's aspect ratio, with room for the colour bar."""
    banks = _banks(scenario)
    if not banks:
        return (10.0, 4.0)
    pts = np.vstack(banks)
    span = np.ptp(pts, axis=0)
    aspect = float(span[1] / span[0]) if span[0] > 0 else 1.0
    return (10.0, float(np.clip(8.0 * aspect + 1.6, 2.6, 9.0)))


def _map_axes(ax: Any, scenario: dict[str, Any] | None) -> None:
    for bank in _banks(scenario):
        ax.plot(bank[:, 0], bank[:, 1], color="0.3", lw=1.5)
    for boom in _booms(scenario):
        ax.plot(boom[:, 0], boom[:, 1], color="tab:red", lw=2.5, label="boom")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _marker_size(ax: Any, fig: Any, ds: Any) -> float:
    """Scatter marker area (pt^2) so that a marker spans about one smoothing length."""
    l_mean = float(np.nanmean(ds["smoothing_length"].values)) if ds.sizes["parcel"] else 1.0
    x0, x1 = ax.get_xlim()
    width_pt = fig.get_size_inches()[0] * 72 * ax.get_position().width
    diam = max(l_mean / max(x1 - x0, 1e-12) * width_pt, 1.0)
    return diam**2


def parcel_map(
    snapshot: Any,
    variable: str,
    scenario: dict[str, Any] | None = None,
    label: str | None = None,
    cmap: str = "viridis",
) -> Any:
    """Parcels of one snapshot coloured by ``variable``."""
    plt = _pyplot()
    ds = snapshot.isel(time=0) if "time" in snapshot.dims else snapshot
    fig, ax = plt.subplots(figsize=_map_figsize(scenario), constrained_layout=True)
    _map_axes(ax, scenario)
    ax.autoscale_view()
    x, y, c = ds["x"].values, ds["y"].values, ds[variable].values
    sc = ax.scatter(x, y, c=c, s=_marker_size(ax, fig, ds), cmap=cmap, linewidths=0)
    units = ds[variable].attrs.get("units", "")
    fig.colorbar(sc, ax=ax, label=label or f"{variable} ({units})", shrink=0.9)
    t = float(snapshot["time"].values.ravel()[0])
    ax.set_title(f"{ds[variable].attrs.get('long_name', variable)}, t = {t:.0f} s")
    return fig


def velocity_map(snapshot: Any, scenario: dict[str, Any] | None = None) -> Any:
    """Parcel velocity arrows coloured by speed, m/s."""
    plt = _pyplot()
    ds = snapshot.isel(time=0) if "time" in snapshot.dims else snapshot
    fig, ax = plt.subplots(figsize=_map_figsize(scenario), constrained_layout=True)
    _map_axes(ax, scenario)
    u, v = ds["u"].values, ds["v"].values
    speed = np.hypot(u, v)
    q = ax.quiver(
        ds["x"].values,
        ds["y"].values,
        u,
        v,
        speed,
        cmap="plasma",
        angles="xy",
        scale_units="xy",
        scale=max(float(np.nanmax(speed, initial=0.0)), 1e-9)
        / max(
            float(np.nanmean(ds["smoothing_length"].values)) if ds.sizes["parcel"] else 1.0, 1e-9
        ),
    )
    fig.colorbar(q, ax=ax, label="speed (m/s)", shrink=0.9)
    t = float(snapshot["time"].values.ravel()[0])
    ax.set_title(f"ice velocity, t = {t:.0f} s")
    return fig


def profile_figure(snapshots: list[Any]) -> Any:
    """Along-channel profiles of water surface and width-averaged ice volume per area."""
    plt = _pyplot()
    has_eta = any("profile_eta" in s for s in snapshots)
    fig, axes = plt.subplots(
        2 if has_eta else 1,
        1,
        figsize=(9, 6 if has_eta else 3.5),
        sharex=True,
        constrained_layout=True,
        squeeze=False,
    )
    axes = axes[:, 0]
    pick = (
        snapshots
        if len(snapshots) <= 5
        else [snapshots[int(round(k))] for k in np.linspace(0, len(snapshots) - 1, 5)]
    )
    colours = plt.cm.viridis(np.linspace(0, 1, max(len(pick), 1)))
    for s, colour in zip(pick, colours, strict=True):
        t = float(s["time"].values.ravel()[0])
        # along the channel (older snapshots: along x)
        x = s["profile_s"].values if "profile_s" in s else s["profile_x"].values
        ax_ice = axes[-1]
        ax_ice.plot(
            s["ice_profile_s"].values if "ice_profile_s" in s else s["ice_profile_x"].values,
            s["ice_profile_volume_per_area"].values.ravel(),
            color=colour,
            label=f"t = {t:.0f} s",
        )
        if has_eta and "profile_eta" in s:
            axes[0].plot(x, s["profile_eta"].values.ravel(), color=colour)
    if has_eta:
        axes[0].set_ylabel("water surface eta (m)")
        axes[0].set_title("water-surface profile on the centreline")
        etas = [s["profile_eta"].values for s in snapshots if "profile_eta" in s]
        if np.ptp(np.concatenate([e.ravel() for e in etas])) == 0:
            axes[0].text(0.5, 0.7, "a level surface at every time (the hydrodynamics "
                         "prescribe no slope)", transform=axes[0].transAxes, ha="center",
                         va="center", color="0.3")
    axes[-1].set_ylabel("ice volume per area N t (m)")
    axes[-1].set_xlabel("distance along the channel from the inflow section (m)")
    axes[-1].legend(fontsize="small")
    return fig


def boom_load_figure(timeseries: Any) -> Any:
    """Boom load against time: total (N) and largest per unit length (N/m)."""
    plt = _pyplot()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True, constrained_layout=True)
    t = timeseries["time"].values
    n = int(timeseries.attrs.get("n_booms", 0))
    for k in range(n):
        a1.plot(t, timeseries[f"boom{k}_total_load"].values, label=f"boom {k}")
        a2.plot(t, timeseries[f"boom{k}_max_load_per_length"].values, label=f"boom {k}")
    if n == 0:
        a1.text(0.5, 0.5, "no boom in this run", transform=a1.transAxes, ha="center")
    a1.set_ylabel("total load (N)")
    a2.set_ylabel("max load per length (N/m)")
    a2.set_xlabel("simulated time (s)")
    a1.set_title("boom load")
    if n:
        a1.legend(fontsize="small")
    return fig


def ice_budget_figure(timeseries: Any) -> Any:
    """Ice volume in the domain, and cumulative in/out, m^3, against time."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 3.5), constrained_layout=True)
    t = timeseries["time"].values
    for name, label in (
        ("ice_volume_domain", "in the domain"),
        ("ice_volume_in", "entered"),
        ("ice_volume_out", "left"),
    ):
        ax.plot(t, timeseries[name].values, label=label)
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("ice volume (m$^3$)")
    ax.legend(fontsize="small")
    ax.set_title("ice volume budget")
    return fig


def save_figure(fig: Any, path: str | Path, dpi: int = 110, tight: bool = True) -> Path:
    """Write a matplotlib figure as PNG (atomically: a kill leaves no half file) and close it.

    ``tight`` lays the figure out first (``fig.tight_layout()``). Returns the path.
    """
    from riverice.io.atomic import atomic_path

    path = Path(path)
    if tight:
        fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    _pyplot().close(fig)
    return path


def standard_figures(folder: str | Path, dpi: int = 110) -> list[Path]:
    """Draw every standard figure of an output folder into ``<folder>/figures``.

    The maps and the profile need snapshots, the boom-load and ice-volume figures the
    time series; what is missing is skipped with a warning saying which figures.

    Raises
    ------
    FileNotFoundError
        If the folder does not exist, or holds neither snapshots nor a time series.
    """
    import tomllib
    import warnings

    from riverice.io.snapshot import read_snapshot, snapshot_files
    from riverice.io.timeseries import read_timeseries

    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"folder {str(folder)!r} does not exist")
    files = snapshot_files(folder)
    has_series = (folder / "timeseries.nc").is_file()
    if not files and not has_series:
        raise FileNotFoundError(f"no snapshots (snapshots/snapshot_*.nc) and no timeseries.nc "
                                f"in {str(folder)!r}: nothing to draw")
    scenario = None
    if (folder / "scenario.toml").is_file():
        scenario = tomllib.loads((folder / "scenario.toml").read_text("utf-8"))
    out = folder / "figures"
    out.mkdir(parents=True, exist_ok=True)
    figures = {}
    if files:
        snaps = [read_snapshot(f) for f in files]
        last = snaps[-1]
        figures["thickness.png"] = parcel_map(last, "thickness", scenario, "ice thickness t (m)")
        figures["concentration.png"] = parcel_map(
            last, "concentration", scenario, "concentration N", cmap="Blues"
        )
        figures["velocity.png"] = velocity_map(last, scenario)
        figures["profile.png"] = profile_figure(snaps)
    else:
        warnings.warn(f"no snapshots in {str(folder)!r} (output.snapshots = false?): no "
                      "thickness, concentration, velocity or profile figure", stacklevel=2)
    if has_series:
        ts = read_timeseries(folder / "timeseries.nc")
        figures["boom_load.png"] = boom_load_figure(ts)
        figures["ice_volume.png"] = ice_budget_figure(ts)
    else:
        warnings.warn(f"no timeseries.nc in {str(folder)!r}: no boom-load or ice-volume "
                      "figure", stacklevel=2)
    return [save_figure(fig, out / name, dpi, tight=False) for name, fig in figures.items()]
