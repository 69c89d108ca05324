"""Outputs of a run: netCDF snapshots and time series, VTK, checkpoints (all written atomically)."""

from riverice.io.atomic import atomic_write, atomic_write_bytes, atomic_write_text
from riverice.io.checkpoint import latest_checkpoint, load_checkpoint, save_checkpoint
from riverice.io.snapshot import read_snapshot, snapshot_dataset, snapshot_files, write_snapshot
from riverice.io.timeseries import TimeSeries, read_timeseries

__all__ = [
    "TimeSeries",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "latest_checkpoint",
    "load_checkpoint",
    "read_snapshot",
    "read_timeseries",
    "save_checkpoint",
    "snapshot_dataset",
    "snapshot_files",
    "write_snapshot",
]
