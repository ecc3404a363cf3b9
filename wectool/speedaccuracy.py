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

from .metrics import harmonic_fit, index_of_agreement


@dataclass(frozen=True)
class Row:
    method: str
    setting: str
    runtime: float  # [s]
    amplitude_error: float  # |A - A_ref| / A_ref of the heave amplitude
    one_minus_d1: float  # 1 - Willmott's d1 of heave against the reference

    def as_tuple(self):
        return (self.method, self.setting, self.runtime, self.amplitude_error, self.one_minus_d1)


def _errors(t, z, t_ref, z_ref, frequency):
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


def fast_rows(scene, hydro, reference: dict, correction=None, t_start: float = 0.0) -> list[Row]:
    """Frequency-domain and Cummins rows (linear and corrected) for a monochromatic scene.

    ``reference`` holds "time" and "heave" of the reference record (e.g. an SPH run).
    """
    from .model import FrequencyModel
    from .timedomain import Cummins

    f = scene.force.frequency
    t_ref = reference["time"]
    keep = t_ref >= t_start
    t_ref, z_ref = t_ref[keep], reference["heave"][keep]
    rows = []
    for label, corr in (("linear", None), ("corrected", correction)):
        if label == "corrected" and corr is None:
            continue
        model = FrequencyModel(scene.device, hydro, correction=corr)
        wall, res = best_of(lambda: model.response_to_force(scene.force.amplitude, scene.force.omega), warm=True)
        z = np.real(complex(np.ravel(res.z)[0]) * np.exp(1j * 2 * np.pi * f * t_ref))
        rows.append(Row("frequency domain", label, wall, *_errors(t_ref, z, t_ref, z_ref, f)))
        drag = getattr(corr, "cd", 0.0) if corr is not None else 0.0
        solver = Cummins(scene.device, hydro, correction=corr)
        wall, ts = best_of(lambda: solver.run(float(reference["time"][-1]), 0.01, [scene.force]), repeat=2, warm=True)
        rows.append(Row("Cummins", label + (f" (Cd = {drag:.2g})" if drag else ""), wall,
                        *_errors(ts.t, ts.z, t_ref, z_ref, f)))
    return rows


def bem_rows(device, omega, depth, panel_sizes, frequency: float) -> list[Row]:
    """BEM at several panel sizes: runtime and the relative error of Zi at ``frequency`` [Hz]
    against the finest mesh (a convergence measure: no time record, so 1 - d1 is NaN)."""
    from .bem import solve
    from .model import FrequencyModel

    results = []
    for size in sorted(panel_sizes, reverse=True):
        wall, hydro = best_of(lambda: solve(device, omega, depth=depth, panel_size=size), repeat=1, warm=True)
        zi = complex(FrequencyModel(device, hydro).impedance(2 * np.pi * frequency))
        results.append((size, wall, zi, hydro.mesh.get("panels", 0)))
    ref = results[-1][2]
    return [Row("BEM", f"{n} panels ({s:g} m)", w, abs(z - ref) / abs(ref), math.nan) for s, w, z, n in results]
