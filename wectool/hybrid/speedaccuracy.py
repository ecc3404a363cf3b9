"""Speed against accuracy: every method's runtime beside its error on the same scene.

Each row is (method, setting, runtime [s], amplitude error [-], 1 - d1 [-]) for one
scene, errors measured against a reference record (the finest SPH run available). The
fast methods are re-run here and timed; SPH rows come from their recorded wall times.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from wectool.domain.metrics import harmonic_fit, index_of_agreement


@dataclass(frozen=True)
class Row:
    method: str
    setting: str
    runtime: float  # [s]
    amplitude_error: float  # |A - A_ref| / A_ref of the heave amplitude
    one_minus_d1: float  # 1 - Willmott's d1 of heave against the reference


def heave_errors(t, z, t_ref, z_ref, frequency):
    """(amplitude error, 1 - d1) of heave z(t) against z_ref(t_ref) at ``frequency`` [Hz]."""
    zi = np.interp(t_ref, t, z)
    a, a_ref = abs(harmonic_fit(t_ref, zi, frequency)), abs(harmonic_fit(t_ref, z_ref, frequency))
    return abs(a - a_ref) / a_ref, 1.0 - index_of_agreement(zi, z_ref)


def best_of(fn, repeat: int = 3, warm: bool = False):
    """(shortest wall time [s] of ``repeat`` calls of ``fn``, its last result); ``warm``
    makes one untimed call first (numba compile, caches)."""
    if warm:
        fn()
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _frequency_domain_z(model, scene, t):
    """Steady heave z(t) [m] of the frequency-domain model for a monochromatic force or a
    regular wave (crest at x = 0 at t = 0, as in the Cummins excitation)."""
    if scene.waves is not None:
        res = model.response_to_wave(scene.waves.height, scene.waves.period)
        f = 1.0 / scene.waves.period
    else:
        w, amp = scene.force.spectrum()
        res = model.response_to_force(amp[0], w[0])
        f = scene.force.frequency
    return np.real(complex(np.ravel(res.z)[0]) * np.exp(1j * 2 * np.pi * f * np.asarray(t)))


def scene_frequency(scene) -> float:
    """The driving frequency [Hz] of a monochromatic-force or regular-wave scene."""
    return 1.0 / scene.waves.period if scene.waves is not None else scene.force.frequency


def fast_rows(scene, hydro, reference: dict, correction=None, t_start: float = 0.0, dt: float = 0.01) -> list[Row]:
    """Frequency-domain and Cummins rows (linear and corrected) for a scene driven by a
    monochromatic force or a regular wave (with the scene's PI PTO, if any).

    ``reference`` holds "time" and "heave" of the reference record (e.g. an SPH run).
    """
    from wectool.fast.cummins import Cummins
    from wectool.fast.frequency import FrequencyModel

    f = scene_frequency(scene)
    t_ref = reference["time"]
    keep = t_ref >= t_start
    t_ref, z_ref = t_ref[keep], reference["heave"][keep]
    forcing = [x for x in (scene.force, scene.waves) if x is not None]
    rows = []
    for label, corr in (("linear", None), ("corrected", correction)):
        if label == "corrected" and corr is None:
            continue
        model = FrequencyModel(scene.device, hydro, pto=scene.pto, correction=corr)
        wall, z = best_of(lambda: _frequency_domain_z(model, scene, t_ref), warm=True)
        rows.append(Row("frequency domain", label, wall, *heave_errors(t_ref, z, t_ref, z_ref, f)))
        drag = getattr(corr, "cd", 0.0) if corr is not None else 0.0
        solver = Cummins(scene.device, hydro, pto=scene.pto, correction=corr, omega_ref=2 * np.pi * f)
        wall, ts = best_of(lambda: solver.run(float(reference["time"][-1]), dt, forcing, ramp_time=scene.run.ramp_time),
                           repeat=2, warm=True)
        rows.append(Row("Cummins", label + (f" (Cd = {drag:.2g})" if drag else ""), wall,
                        *heave_errors(ts.t, ts.z, t_ref, z_ref, f)))
    return rows


def bem_rows(device, omega, depth, panel_sizes, frequency: float, scene=None, reference: dict | None = None,
             t_start: float = 0.0) -> list[Row]:
    """BEM at several panel sizes: runtime and an error. Without a reference record: the
    relative error of Zi at ``frequency`` [Hz] against the finest mesh (a convergence
    measure; 1 - d1 is NaN). With ``scene`` and ``reference`` ("time", "heave"): the errors
    of the frequency-domain heave computed from that mesh's coefficients."""
    from wectool.bem import solve
    from wectool.fast.frequency import FrequencyModel

    results = []
    sizes = sorted(panel_sizes, reverse=True)
    solve(device, omega[:1], depth=depth, panel_size=sizes[0])  # numba compile / load, not timed
    for size in sizes:
        wall, hydro = best_of(lambda: solve(device, omega, depth=depth, panel_size=size), repeat=1)
        results.append((size, wall, hydro, hydro.mesh.get("panels", 0)))
    if reference is not None:
        keep = reference["time"] >= t_start
        t_ref, z_ref = reference["time"][keep], reference["heave"][keep]
        return [Row("BEM", f"{n} panels ({s:g} m)", w,
                    *heave_errors(t_ref, _frequency_domain_z(FrequencyModel(device, h, pto=scene.pto), scene, t_ref),
                             t_ref, z_ref, frequency)) for s, w, h, n in results]
    zi = [complex(FrequencyModel(device, h).impedance(2 * np.pi * frequency)) for _, _, h, _ in results]
    return [Row("BEM", f"{n} panels ({s:g} m)", w, abs(z - zi[-1]) / abs(zi[-1]), math.nan)
            for (s, w, _, n), z in zip(results, zi)]
