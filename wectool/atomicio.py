"""Atomic output files: write under a temporary name, fsync, then rename into place.

A killed writer leaves either the previous file or the complete new one, never a half
written file under the final name.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_h5(path: str | Path):
    """``with atomic_h5(path) as f:`` yields an open h5py.File that appears at ``path``
    only once the block has finished without error."""
    import h5py

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with h5py.File(tmp, "w") as f:
            yield f
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
