"""Opening the netCDF outputs again, with errors that say which file and why."""

from __future__ import annotations

from pathlib import Path

import xarray as xr


def load_dataset(path: str | Path, what: str) -> xr.Dataset:
    """Open ``path`` with xarray, load it into memory and close the file.

    Parameters
    ----------
    path : str or Path
        A netCDF file written by riverice.
    what : str
        What the file should be (``"snapshot"``, ``"time series"``), for the messages.

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        If the file is not a netCDF file xarray can read.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no {what} file at {str(path)!r}")
    try:
        with xr.open_dataset(path) as ds:
            return ds.load()
    except (ValueError, OSError) as exc:
        detail = str(exc).split(". ")[0]  # xarray's first sentence; the rest is install advice
        raise ValueError(f"{str(path)!r} is not a readable riverice {what} (netCDF) file: "
                         f"{detail}") from None
