"""``wectool correct SCENE``: the SPH runs a viscous correction needs, then the fit.

The scene is a forced-radiation scene (e.g. examples/case130_radiation.toml). Its
[correction] table (all optional) lists the runs:

    amplitudes  = [N, ...]    monochromatic force amplitudes   [the scene's amplitude]
    frequencies = [Hz, ...]   monochromatic force frequencies  [the scene's frequency]
    rms         = [N, ...]    multisine rms values             [the scene's rms]
    degree      = 0           polynomial degree of b_f(omega)
    output      = "correction.h5"   (relative to the output folder)

A monochromatic scene runs every amplitude x frequency, a multisine scene every rms; each
run is the scene with [force] changed and run through the SPH cache
(:func:`wectool.cache.cached_sph`), so an identical run is never repeated. The BEM
impedance (the scene's [bem] band, at the tank's depth) is subtracted and the friction +
drag fit of :func:`wectool.hybrid.correction.correction_from_runs` is written as HDF5.
"""

from __future__ import annotations

import copy
import itertools
import math
import time
from pathlib import Path

from wectool.domain.errors import SceneError

KEYS = ("amplitudes", "frequencies", "rms", "degree", "output")


def _values(table: dict, key: str, default: float, low: float, high: float) -> list[float]:
    from wectool.domain.errors import check_range

    values = table.get(key, [default])
    if not isinstance(values, list) or not values:
        raise SceneError(f"correction.{key}", f"{values!r}; expected a non-empty list of numbers")
    return [check_range(f"correction.{key}", v, low, high, low_open=True) for v in values]


def correction_scenes(scene) -> list:
    """The SPH scenes that the [correction] table of ``scene`` asks for."""
    from wectool.domain.signals import MonochromaticForce, MultisineForce
    from wectool.scene import check_table, scene_from_dict

    table = check_table("correction", scene.raw.get("correction", {}), KEYS)
    if scene.test != "forced_radiation":
        raise SceneError("scene.test", f"{scene.test!r}; a correction is fitted to forced_radiation runs")
    f = scene.force
    if isinstance(f, MonochromaticForce):
        if "rms" in table:
            raise SceneError("correction.rms", "is for a multisine scene; this one is monochromatic")
        amps = _values(table, "amplitudes", f.amplitude, 0.0, 1e7)
        freqs = _values(table, "frequencies", f.frequency, 0.0, 50.0)
        lo, hi = scene.bem.f_min, scene.bem.f_max
        for fr in freqs:
            if not lo <= fr <= hi:
                raise SceneError("correction.frequencies", f"{fr:g} Hz lies outside the [bem] band [{lo:g}, {hi:g}] Hz")
        changes = [({"amplitude": a, "frequency": fr}, f"{a:g}N_{fr:g}Hz") for fr, a in itertools.product(freqs, amps)]
    elif isinstance(f, MultisineForce):
        for key in ("amplitudes", "frequencies"):
            if key in table:
                raise SceneError(f"correction.{key}", "is for a monochromatic scene; this one is a multisine")
        changes = [({"rms": r}, f"{r:g}Nrms") for r in _values(table, "rms", f.rms, 0.0, 1e7)]
    else:
        raise SceneError("force.signal", "a correction needs a monochromatic or multisine force")
    scenes = []
    for change, tag in changes:
        raw = copy.deepcopy(scene.raw)
        raw["force"].update(change)
        raw["scene"].update({"method": "sph", "name": f"{scene.name}_{tag}"})
        base = scene.path.parent if scene.path else Path(".")
        scenes.append(scene_from_dict(raw, base=base, path=scene.path))
    return scenes


def run_correction(scene, out=None, progress: bool = True):
    """Run (or reuse) the SPH cases of ``scene`` and write the fitted correction; returns
    (the correction, its path)."""
    from wectool.cache import cached_sph, scene_hydro
    from wectool.fast.frequency import FrequencyModel
    from wectool.hybrid.correction import correction_from_runs
    from wectool.tanks.options import options
    from wectool.tanks.presets import RADIATION_DEPTH
    from wectool.tanks.run import read_series

    table = scene.raw.get("correction", {})
    runs = correction_scenes(scene)
    depth = RADIATION_DEPTH if math.isinf(scene.depth) else scene.depth
    out = Path(out if out is not None else scene.run.output)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    b = scene.bem
    print(f"[BEM] {scene.device.name}: {b.n_freq} frequencies {b.f_min:g}-{b.f_max:g} Hz, "
          f"{b.mesh_label(scene.device.hull)}, depth {depth:g} m", flush=True)
    hydro = scene_hydro(scene, depth=depth)
    records = []
    for i, run in enumerate(runs, 1):
        opts = options(run)
        print(f"[{i}/{len(runs)}] {run.name}: SPH dp = {opts.dp:g} m, {opts.duration:g} s  "
              f"(t = {time.perf_counter() - t0:.0f} s)", flush=True)
        h5, reused = cached_sph(run, progress=progress)
        print(f"      {'reused cached run' if reused else 'ran and cached'} {h5}", flush=True)
        s = read_series(h5)
        records.append({"time": s["time"], "force": s["signal_force"], "velocity": s["heave_velocity"],
                        "signal": run.force, "label": str(h5), "dp": opts.dp})
    hs = scene.device.hydrostatics()
    corr = correction_from_runs(records, FrequencyModel(scene.device, hydro).impedance, hs.waterplane_area,
                                rho=scene.device.rho, degree=int(table.get("degree", 0)),
                                provenance={"scene": str(scene.path or scene.name), "depth": depth,
                                            "bem_mesh": b.mesh_label(scene.device.hull)})
    path = corr.save(out / str(table.get("output", "correction.h5")))
    print(f"correction: b_f = {corr.b_f(2 * math.pi * runs[0].force.spectrum()[0][0]):.1f} N s/m, Cd = {corr.cd:.3g}, "
          f"residual rms {corr.residual_rms:.3g} N s/m{'; ' + corr.notes if corr.notes else ''}")
    print(f"wrote {path}  (total {time.perf_counter() - t0:.0f} s)")
    return corr, path
