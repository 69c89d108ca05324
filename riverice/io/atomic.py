"""Atomic file writes: write a temporary file in the same folder, then rename it.

A reader (or a run killed mid-write) never sees a half-written file: the
final name either does not exist yet or holds the complete previous or new
content, because :func:`os.replace` is atomic within one file system.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path


def ensure_writable_dir(path: str | Path, what: str = "output folder",
                        hint: str = "Choose another folder with --out DIR.") -> Path:
    """Create ``path`` (and parents) if needed and check that files can be written in it.

    Raises
    ------
    PermissionError
        Naming the folder and the reason, if it cannot be created or written
        (for example because it or a parent is a regular file, or permissions forbid
        it); ``hint`` ends the message.
    """
    path = Path(path).expanduser()
    if path.exists() and not path.is_dir():
        raise PermissionError(f"{what} {str(path)!r} is a file, not a folder. {hint}")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-", delete=True):
            pass
    except OSError as exc:
        raise PermissionError(
            f"{what} {str(path)!r} is not writable: {exc.strerror or exc}. {hint}"
        ) from None
    return path


@contextlib.contextmanager
def atomic_path(final: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``final``; on success rename it to ``final``.

    On an exception the temporary file is removed and ``final`` is untouched.
    """
    final = Path(final)
    fd, tmp = tempfile.mkstemp(dir=final.parent, prefix=f".{final.name}.", suffix=".tmp")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o644)
        os.replace(tmp_path, final)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise


def atomic_write(final: str | Path, writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` and rename the result to ``final`` atomically."""
    with atomic_path(final) as tmp:
        writer(tmp)
    return Path(final)


def atomic_write_text(final: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``final`` atomically."""
    return atomic_write(final, lambda p: p.write_text(text, encoding="utf-8"))


def atomic_write_bytes(final: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``final`` atomically, flushed to disk before the rename."""

    def write(p: Path) -> None:
        with open(p, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())

    return atomic_write(final, write)


def remove_stale_temporaries(folder: str | Path, recursive: bool = True) -> list[Path]:
    """Delete temporary files a killed writer left in ``folder`` (and, if ``recursive``,
    its subfolders).

    Only names made by :func:`atomic_path` (``.<name>.<random>.tmp``) are removed.
    Call it only when no other process writes into the folder (e.g. on resume).
    """
    removed = []
    folder = Path(folder)
    if not folder.is_dir():
        return removed
    for path in (folder.rglob if recursive else folder.glob)(".*.tmp"):
        if path.is_file():
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed
