"""A resumable HDF5 store of sweep results, safe against kills.

Results are kept in memory and the whole file is rewritten atomically (temporary name,
fsync, rename) at most every ``flush_seconds`` and on close, so a killed sweep leaves the
last complete file and a restarted one skips the points already there. Each point is a
row: ``params/<name>[i]`` for its inputs and ``results/<name>[i, ...]`` for its outputs,
``done[i]`` marks finished rows; rows are stored in point order, so an interrupted and
resumed sweep writes the same file as an uninterrupted one.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from wectool.domain.atomicio import atomic_h5
from wectool.domain.errors import SceneError

FORMAT = "wectool-sweep"


class ResultStore:
    def __init__(self, path: str | Path, params: dict, meta: dict | None = None, flush_seconds: float = 2.0,
                 overwrite: bool = False):
        """``params``: name -> 1-D array, one entry per point. ``meta``: JSON-able settings.

        An existing file with the same params and meta is resumed; a different one is
        refused unless ``overwrite``.
        """
        self.path = Path(path)
        self.params = {k: np.asarray(v) for k, v in params.items()}
        sizes = {len(v) for v in self.params.values()}
        if len(sizes) != 1:
            raise SceneError("sweep.params", "every parameter needs one value per point")
        self.n = sizes.pop()
        self.meta = meta or {}
        self.flush_seconds = flush_seconds
        self.done = np.zeros(self.n, dtype=bool)
        self.results: dict[str, np.ndarray] = {}
        self._last_flush = time.monotonic()
        if self.path.exists() and not overwrite:
            self._resume()

    def _resume(self):
        import h5py

        try:
            with h5py.File(self.path, "r") as f:
                same = (f.attrs.get("format") == FORMAT and json.loads(f.attrs["meta"]) == json.loads(json.dumps(self.meta))
                        and set(f["params"]) == set(self.params)
                        and all(np.array_equal(f["params"][k][()], v, equal_nan=True) for k, v in self.params.items()))
                if not same:
                    raise SceneError(str(self.path), "holds a different sweep; choose another output or pass --overwrite")
                self.done = f["done"][()].astype(bool)
                self.results = {k: f["results"][k][()] for k in f["results"]}
        except OSError as exc:
            raise SceneError(str(self.path), f"exists but cannot be read as a sweep file ({exc}); pass --overwrite") from None

    @property
    def missing(self) -> np.ndarray:
        return np.nonzero(~self.done)[0]

    def put(self, i: int, result: dict) -> None:
        """Store the outputs of point ``i`` (name -> scalar or array)."""
        for k, v in result.items():
            v = np.asarray(v)
            if k not in self.results:
                fill = np.nan if np.issubdtype(v.dtype, np.inexact) else 0
                self.results[k] = np.full((self.n,) + v.shape, fill, dtype=v.dtype if v.dtype != bool else bool)
            self.results[k][i] = v
        self.done[i] = True
        if time.monotonic() - self._last_flush >= self.flush_seconds:
            self.flush()

    def flush(self) -> None:
        with atomic_h5(self.path) as f:
            f.attrs["format"] = FORMAT
            f.attrs["meta"] = json.dumps(self.meta, sort_keys=True)
            f["done"] = self.done
            for k, v in self.params.items():
                f[f"params/{k}"] = v
            f.create_group("results")
            for k, v in sorted(self.results.items()):
                f[f"results/{k}"] = v
        self._last_flush = time.monotonic()

    def arrays(self) -> dict:
        return dict(self.results)
