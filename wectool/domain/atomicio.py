"""Atomic output files: write under a temporary name, fsync, then rename into place.

A killed writer leaves either the previous file or the complete new one, never a half
written file under the final name.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path


def move_into_place(tmp: str | Path, path: str | Path) -> Path:
    """fsync the finished file ``tmp`` and rename it to ``path`` (atomic on one file system)."""
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return Path(path)


@contextmanager
def atomic_path(path: str | Path):
    """``with atomic_path(path) as tmp:`` write a file at ``tmp`` (a hidden name beside
    ``path`` with the same suffix, so format-by-extension writers work); it appears at
    ``path`` only once the block has finished without error."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        move_into_place(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def remove_stale(path: str | Path) -> None:
    """Delete the temporaries of ``path`` left by writers that were killed (their process
    is gone)."""
    path = Path(path)
    for tmp in path.parent.glob(f".{path.stem}.*.tmp{path.suffix}"):
        pid = tmp.name[len(path.stem) + 2:].split(".")[0]
        if pid.isdigit() and not _alive(int(pid)):
            tmp.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextmanager
def atomic_h5(path: str | Path):
    """``with atomic_h5(path) as f:`` yields an open h5py.File that appears at ``path``
    only once the block has finished without error."""
    import h5py

    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            yield f
