"""The ``cummins`` method of ``wectool run``: the scene's Cummins run (its force and/or waves,
its PTO in closed loop, its initial heave), written as ``<name>_cummins.h5`` and ``.png``;
run.dt must resolve the fastest forcing.
"""

from __future__ import annotations

import numpy as np

from wectool.domain.errors import SceneError
from wectool.domain.waves import IrregularWave, RegularWave
from wectool.fast.cummins import Cummins

STEPS_PER_PERIOD = 20  # RK4 damps an oscillation by (w dt)^6/144 per step: 7e-6 at 20 steps/period


def check_time_step(scene) -> None:
    """run.dt must resolve the scene's fastest forcing (regular wave, monochromatic or
    multisine force: its highest frequency; irregular sea: its peak period) with
    STEPS_PER_PERIOD steps per period."""
    from wectool.domain.signals import MonochromaticForce, MultisineForce

    freqs = []
    if isinstance(scene.force, MonochromaticForce):
        freqs.append(("force.frequency", scene.force.frequency))
    elif isinstance(scene.force, MultisineForce):
        freqs.append(("force.f_max", scene.force.f_max))
    if isinstance(scene.waves, RegularWave):
        freqs.append(("waves.period", 1.0 / scene.waves.period))
    elif isinstance(scene.waves, IrregularWave):
        freqs.append(("waves.tp", 1.0 / scene.waves.tp))
    for name, f in freqs:
        if scene.run.dt * f * STEPS_PER_PERIOD > 1.0 + 1e-9:
            raise SceneError("run.dt", f"{scene.run.dt:g} s gives {1.0 / (f * scene.run.dt):.1f} steps per period of "
                             f"the {f:g} Hz forcing ({name}); allowed dt <= {1.0 / (f * STEPS_PER_PERIOD):.3g} s")


def run_scene(scene, out, hydro=None) -> list:
    """Cummins run of a scene (its force and/or waves, its PTO in closed loop, initial heave);
    writes ``<name>_cummins.h5`` and ``.png`` into ``out``."""
    from pathlib import Path

    from wectool.cache import scene_hydro
    from wectool.domain import plots
    from wectool.domain.atomicio import atomic_path

    r = scene.run
    check_time_step(scene)
    hydro = hydro if hydro is not None else scene_hydro(scene)
    solver = Cummins(scene.device, hydro, pto=scene.pto)
    forcing = [f for f in (scene.force, scene.waves) if f is not None]
    ts = solver.run(r.duration, r.dt, forcing, z0=r.initial_heave, ramp_time=r.ramp_time)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h5 = ts.save(out / f"{scene.name}_cummins.h5")
    png = out / f"{scene.name}_cummins.png"
    with atomic_path(png) as tmp:
        plots.time_series(ts, tmp, title=f"{scene.name}: Cummins, state-space radiation order {solver.rad.order}")
    pto = (f", max |F_pto| = {np.max(np.abs(ts.f_pto)):.4g} N, mean absorbed power over the second half "
           f"{ts.mean_power(r.duration / 2):.4g} W") if scene.pto is not None else ""
    print(f"{scene.name}: {len(ts.t) - 1} steps of {r.dt:g} s; max |z| = {np.max(np.abs(ts.z)):.4g} m{pto}")
    from wectool.hybrid.validity import report_linear_validity

    report_linear_validity(scene, ts.z)
    return [h5, png]
