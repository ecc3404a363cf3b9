"""A content-addressed disk cache for BEM results.

The key is a SHA-256 of everything the coefficients depend on: the hull geometry arrays,
the frequencies, depth, DOFs, headings, mesh options, the wectool version and the BEM
solver version. The cache
lives in ``$WECTOOL_CACHE`` (default ``~/.cache/wectool``); entries are HydroData files
written atomically, so parallel workers can share one cache.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np


def cache_dir() -> Path:
    return Path(os.environ.get("WECTOOL_CACHE", Path.home() / ".cache" / "wectool"))


def bem_key(device, omega, depth=math.inf, dofs=("heave",), headings=(0.0,), **mesh_options) -> str:
    from . import __version__
    from .bem import SOLVER_VERSION

    h = hashlib.sha256()
    hull = device.hull
    for name in ("profile", "vertices", "faces"):
        arr = getattr(hull, name, None)
        if arr is not None:
            h.update(name.encode())
            h.update(np.ascontiguousarray(arr).tobytes())
    h.update(np.ascontiguousarray(np.asarray(omega, dtype=float)).tobytes())
    h.update(np.ascontiguousarray(np.asarray(headings, dtype=float)).tobytes())
    h.update(json.dumps({"depth": str(depth), "dofs": list(dofs), "rho": device.rho, "g": device.g,
                         "mesh": mesh_options, "version": __version__,
                         "solver": SOLVER_VERSION}, sort_keys=True, default=str).encode())
    return h.hexdigest()[:32]


def cached_bem(device, omega, depth=math.inf, dofs=("heave",), headings=(0.0,), cache: Path | None | bool = None,
               **mesh_options):
    """``wectool.bem.solve`` through the disk cache; ``cache=False`` bypasses it."""
    from .bem import solve
    from .hydro import HydroData

    if cache is False:
        return solve(device, omega, depth=depth, dofs=dofs, headings=headings, **mesh_options)
    folder = Path(cache) if cache not in (None, True) else cache_dir() / "bem"
    path = folder / f"{bem_key(device, omega, depth, dofs, headings, **mesh_options)}.h5"
    if path.is_file():
        try:
            return HydroData.load(path)
        except Exception:  # a corrupt cache entry is recomputed
            path.unlink(missing_ok=True)
    hydro = solve(device, omega, depth=depth, dofs=dofs, headings=headings, **mesh_options)
    folder.mkdir(parents=True, exist_ok=True)
    hydro.save(path)
    return hydro
