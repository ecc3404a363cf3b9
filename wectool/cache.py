"""Content-addressed disk caches for BEM results and SPH runs.

BEM: the key is a SHA-256 of everything the coefficients depend on: the hull geometry
arrays, the frequencies, depth, DOFs, headings, mesh options, the wectool version and the
BEM solver version; entries are HydroData files written atomically, so parallel workers
can share one cache.

SPH: the key hashes the resolved scene dict (less where its output goes and the tables
that do not change the run), the hull geometry and the force's spectrum, the resolved
[sph] settings, the wectool version and the source of wectool.sph and wectool.tanks (so an
edited solver or tank never reuses an old run). A run is written into a temporary folder
that is renamed into place only when it finished, so a crashed run is never reused.

``scene_hydro`` gives a scene its HydroData: a file (``--hydro``, or the scene's ``[bem] file``),
or the BEM through the cache.

The caches live in ``$WECTOOL_CACHE`` (default ``~/.cache/wectool``), in bem/ and sph/.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import warnings
from pathlib import Path

import numpy as np

from wectool.domain.errors import SceneError


def cache_dir() -> Path:
    return Path(os.environ.get("WECTOOL_CACHE", Path.home() / ".cache" / "wectool"))


def bem_key(device, omega, depth=math.inf, dofs=("heave",), headings=(0.0,), **mesh_options) -> str:
    from wectool import __version__
    from wectool.bem import SOLVER_VERSION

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
    from wectool.bem import solve
    from wectool.domain.hydro import HydroData

    if cache is False:
        return solve(device, omega, depth=depth, dofs=dofs, headings=headings, **mesh_options)
    folder = Path(cache) if cache not in (None, True) else cache_dir() / "bem"
    path = folder / f"{bem_key(device, omega, depth, dofs, headings, **mesh_options)}.h5"
    if path.is_file():
        try:
            return HydroData.load(path)
        except (ValueError, KeyError) as exc:  # SceneError (unreadable HDF5, bad values), missing field, bad JSON
            warnings.warn(f"BEM cache entry {path} cannot be used ({type(exc).__name__}: {exc}); "
                          "deleting it and solving again", stacklevel=2)
            path.unlink(missing_ok=True)
    hydro = solve(device, omega, depth=depth, dofs=dofs, headings=headings, **mesh_options)
    folder.mkdir(parents=True, exist_ok=True)
    hydro.save(path)
    return hydro


# scene tables and keys that do not change an SPH run
_NOT_IN_SPH_KEY = {"study": None, "correction": None, "run": ("output",), "scene": ("description",)}


def _sph_code_hash() -> str:
    """Hash of the SPH engine's and the tank builders' source: an edited solver or tank never
    reuses an old run."""
    h = hashlib.sha256()
    root = Path(__file__).parent
    for f in sorted([*(root / "sph").glob("*.py"), *(root / "tanks").glob("*.py")]):
        h.update(f"{f.parent.name}/{f.name}".encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def sph_key(scene) -> str:
    """Cache key of an SPH run of ``scene`` (see the module doc)."""
    from dataclasses import asdict

    from wectool import __version__
    from wectool.tanks.options import options

    raw = {}
    for table, value in scene.raw.items():
        drop = _NOT_IN_SPH_KEY.get(table, ())
        if drop is None:
            continue
        raw[table] = {k: v for k, v in value.items() if k not in drop} if isinstance(value, dict) else value
    h = hashlib.sha256()
    h.update(json.dumps({"scene": raw, "sph": asdict(options(scene)), "version": __version__,
                         "code": _sph_code_hash()}, sort_keys=True, default=str).encode())
    for name in ("profile", "vertices", "faces"):
        arr = getattr(scene.device.hull, name, None)
        if arr is not None:
            h.update(np.ascontiguousarray(arr).tobytes())
    if scene.force is not None and hasattr(scene.force, "spectrum"):
        for arr in scene.force.spectrum():
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()[:32]


def cached_sph(scene, hydro=None, cache: Path | None = None, progress: bool = True) -> tuple[Path, bool]:
    """``wectool.runners.sph.run_scene`` through the disk cache: (the run's HDF5, reused?)."""
    import shutil

    from wectool.tanks.run import run_tank

    folder = (Path(cache) if cache is not None else cache_dir() / "sph") / sph_key(scene)
    h5 = folder / f"{scene.name}_sph.h5"
    if h5.is_file():
        return h5, True
    tmp = folder.with_name(f"{folder.name}.tmp{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        run = run_tank(scene, tmp, progress=progress)
        if run.failure is not None:
            raise run.failure
        folder.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.replace(tmp, folder)
        except OSError:  # another process finished the same run first: keep its copy
            if not h5.is_file():
                raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return h5, False


def scene_hydro(scene, hydro_file=None, depth=None):
    """HydroData for a scene: ``hydro_file`` (``--hydro``) if given, as it is; else the
    scene's ``[bem] file`` over the device's DOFs; else the BEM through the disk cache over
    the scene's [bem] band, at ``depth`` (default the scene's; a step whose tank has another
    depth, such as the SPH correction of a deep-water scene, passes its own, which a
    coefficient file must match)."""
    from wectool.domain.hydro import HydroData

    if hydro_file is not None:
        return HydroData.load(hydro_file)
    depth = scene.depth if depth is None else depth
    dev, path = scene.device, scene.bem.file
    if path is None:
        return cached_bem(dev, scene.bem.omega, depth=depth, **scene.bem.mesh_options(dev.hull))
    hd = HydroData.read(path, dev.rho, dev.g, scene.depth)
    if not (hd.depth == depth or math.isclose(hd.depth, depth, rel_tol=1e-9)):
        raise SceneError(f"bem.file {path}", f"the coefficients are for water depth {hd.depth:g} m; this step needs "
                         f"them at {depth:g} m (for the SPH tank of a deep-water scene, give coefficients at the "
                         "tank's depth and set [tank] depth to it)")
    return hd.select_dofs(dev.dofs)
