"""The ``frequency`` method of ``wectool run``: a scene's frequency-domain response (its force
or waves, with its PTO) and Zi over the hydro band, written as ``<name>_frequency.h5`` and
``.png``.
"""

from __future__ import annotations

import numpy as np

from wectool.cache import scene_hydro
from wectool.domain.errors import SceneError
from wectool.domain.waves import IrregularWave
from wectool.fast.frequency import FrequencyModel


def run_scene(scene, out, hydro=None) -> list:
    """Frequency-domain answer to a scene: its response (force or waves, with its PTO) and
    Zi over the hydro band; writes ``<name>_frequency.h5`` and ``.png`` into ``out``."""
    from pathlib import Path

    from wectool.domain import plots
    from wectool.domain.atomicio import atomic_h5, atomic_path
    from wectool.domain.signals import MonochromaticForce, MultisineForce
    from wectool.domain.waves import RegularWave

    hydro = hydro if hydro is not None else scene_hydro(scene)
    model = FrequencyModel(scene.device, hydro, pto=scene.pto)
    if isinstance(scene.force, MonochromaticForce):
        res = model.response_to_force(scene.force.amplitude * np.exp(1j * scene.force.phase), scene.force.omega)
    elif isinstance(scene.force, MultisineForce):
        res = model.response_to_multisine(scene.force)
    elif isinstance(scene.waves, RegularWave):
        res = model.response_to_wave(scene.waves.height, scene.waves.period, phase=scene.waves.phase)
    elif isinstance(scene.waves, IrregularWave):
        res = model.response_to_sea(scene.waves)
    else:
        raise SceneError("scene.method", f"'frequency' needs a monochromatic/multisine force or waves "
                         f"(scene test {scene.test!r}); use method = 'cummins' for this scene")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    w = np.linspace(*model.coeffs.band, 400)
    zi = model.impedance(w)
    h5 = out / f"{scene.name}_frequency.h5"
    with atomic_h5(h5) as f:
        f["band/omega"], f["band/Zi"] = w, zi
        for name in ("omega", "force", "z", "v", "f_pto"):
            f[f"response/{name}"] = np.atleast_1d(getattr(res, name))
        f["response"].attrs["power"] = float(np.sum(res.power))
        f["response"].attrs["stable"] = res.stable
        f.attrs["resonance_hz"] = model.resonance() / (2 * np.pi)
        f.attrs["units"] = "omega [rad/s], Zi [N s/m], force/f_pto [N], z [m], v [m/s], power [W]"
    png = out / f"{scene.name}_frequency.png"
    with atomic_path(png) as tmp:
        plots.response_spectrum(w / (2 * np.pi), zi, tmp, title=f"{scene.name}: intrinsic impedance",
                                power=float(np.sum(res.power)))
    print(f"{scene.name}: resonance {model.resonance() / (2 * np.pi):.4f} Hz; "
          + "; ".join(f"{wi / (2 * np.pi):.3f} Hz: |z| = {abs(zz):.4g} m, |v| = {abs(vv):.4g} m/s, "
                      f"|F_pto| = {abs(ff):.4g} N" for wi, zz, vv, ff in
                      list(zip(np.atleast_1d(res.omega), np.atleast_1d(res.z), np.atleast_1d(res.v),
                               np.atleast_1d(res.f_pto)))[:3])
          + f"; mean absorbed power {float(np.sum(res.power)):.4g} W; stable: {res.stable}")
    from wectool.hybrid.validity import report_linear_validity

    amplitude = float(np.sum(np.abs(np.atleast_1d(res.z))))
    report_linear_validity(scene, [-amplitude, amplitude])
    return [h5, png]
