"""Checkpoints: the complete state of a run, written atomically, to resume it bit for bit.

A checkpoint is a pickle (protocol 5, written with cloudpickle so that
functions created at run time are included) of a dictionary holding the simulation
object itself (so every array, counter and model state — parcels, water
levels, leapfrog levels, inflow accumulators — comes back exactly), the
observers' state (next output times, time-series records), the resolved
scenario and a format version. It is written to a temporary file, flushed to
disk and renamed, so a run killed at any moment leaves either the previous
checkpoint or the new one, never half of one.

Security: unpickling runs code named in the file. Resume only from output
folders you (or someone you trust) wrote.
"""

from __future__ import annotations

import io
import pickle
import sys
from pathlib import Path
from typing import Any

import cloudpickle

import riverice
from riverice.io.atomic import atomic_write_bytes
from riverice.io.state import sim_step, sim_time

FORMAT_VERSION = 1
CHECKPOINT_GLOB = "checkpoint_*.pkl"


def _rebuild_triangulation(x, y, triangles, mask):
    from matplotlib.tri import Triangulation

    return Triangulation(x, y, triangles, mask)


def _rebuild_trifinder(triangulation):
    return triangulation.get_trifinder()


class _CheckpointPickler(cloudpickle.CloudPickler):
    """cloudpickle, plus objects wrapping C++ state that no pickler can store.

    cloudpickle stores functions made at run time (a model's boundary-condition
    lambdas, a user's current function) by value. matplotlib's ``Triangulation``
    and ``TrapezoidMapTriFinder`` (used by the finite-element model to locate
    points in its mesh) are stored by their defining data and rebuilt on load;
    the rebuilt finder is deterministic.
    """

    def reducer_override(self, obj):
        tri_module = sys.modules.get("matplotlib.tri")
        if tri_module is not None:
            if isinstance(obj, tri_module.TrapezoidMapTriFinder):
                return _rebuild_trifinder, (obj._triangulation,)
            if isinstance(obj, tri_module.Triangulation):
                return _rebuild_triangulation, (obj.x, obj.y, obj.triangles, obj.mask)
        return super().reducer_override(obj)


def dumps(payload: object) -> bytes:
    """Pickle ``payload`` (protocol 5) with :class:`_CheckpointPickler`."""
    buffer = io.BytesIO()
    _CheckpointPickler(buffer, protocol=5).dump(payload)
    return buffer.getvalue()


def checkpoint_name(step: int) -> str:
    """File name of the checkpoint taken after ``step`` steps."""
    return f"checkpoint_{step:09d}.pkl"


def save_checkpoint(
    folder: str | Path,
    sim: Any,
    observers_state: dict[str, Any] | None = None,
    scenario: dict[str, Any] | None = None,
    keep: int = 2,
) -> Path:
    """Write a checkpoint of ``sim`` into ``folder``; keep only the newest ``keep``.

    Returns
    -------
    Path
        The checkpoint file.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT_VERSION,
        "riverice_version": riverice.__version__,
        "time": sim_time(sim),
        "step": sim_step(sim),
        "simulation": sim,
        "observers": observers_state or {},
        "scenario": scenario,
    }
    data = dumps(payload)
    path = atomic_write_bytes(folder / checkpoint_name(sim_step(sim)), data)
    for old in list_checkpoints(folder)[:-keep]:
        old.unlink(missing_ok=True)
    return path


def list_checkpoints(folder: str | Path) -> list[Path]:
    """Checkpoint files in ``folder``, oldest first."""
    return sorted(Path(folder).glob(CHECKPOINT_GLOB))


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """Read a checkpoint written by :func:`save_checkpoint`.

    Raises
    ------
    ValueError
        If the file is not a riverice checkpoint or has an unknown format version.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            payload = pickle.load(fh)
    except OSError:
        raise  # missing or unreadable file: the caller's FileNotFoundError/PermissionError
    except ModuleNotFoundError as exc:  # it holds an object of a module not imported here
        hint = (" (a plug-in of the run: import it first, or name it in the run's "
                "scenario.plugins)" if exc.name and not exc.name.startswith("riverice.")
                else "")
        raise ValueError(f"{path} needs the module {exc.name!r}, which cannot be imported "
                         f"here{hint}") from None
    except Exception as exc:  # noqa: BLE001 - any other byte stream is simply not a checkpoint
        raise ValueError(f"{path} is not a readable riverice checkpoint "
                         f"({type(exc).__name__}: {exc})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT_VERSION:
        raise ValueError(
            f"{path} is not a riverice checkpoint of format {FORMAT_VERSION} "
            f"(found {payload.get('format') if isinstance(payload, dict) else type(payload)})"
        )
    return payload


def latest_checkpoint(folder: str | Path) -> Path:
    """The newest checkpoint in ``folder``.

    Raises
    ------
    FileNotFoundError
        If there is none.
    """
    found = list_checkpoints(folder)
    if not found:
        raise FileNotFoundError(f"no checkpoint ({CHECKPOINT_GLOB}) in {str(folder)!r}")
    return found[-1]
