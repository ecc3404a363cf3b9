"""Where the fast models hold: a forcing amplitude x frequency map of their error.

The float is driven in calm water by F cos(2 pi f t) (the Case130 setting) on a grid of
amplitudes F [N] and frequencies f [Hz]. For each point the heave response (first
harmonic, complex) of

    linear      the frequency-domain model, potential flow only;
    corrected   the frequency-domain model with the viscous correction (friction + the
                describing-function damping of the quadratic drag);

is compared with the reference: the Cummins model with the correction's quadratic drag as
a true force -0.5 rho Cd A |v| v, its friction, and nonlinear hydrostatics rho g V(z) - M g
from the hull (steady state over whole periods of the record's second half). The error is
|z_model - z_ref| / |z_ref| (amplitude and phase); above ``threshold`` (10 %) the model has
departed. SPH records, where available, give extra points with the error of each model
against SPH. SPH itself is unreliable where the heave amplitude is below the particle
spacing dp (the motion spans less than one particle; the study's 0.02 m heave equals its
dp), which the map marks from the reference amplitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wectool.domain.errors import InstabilityError, SceneError


@dataclass
class ValidityMap:
    """Errors [-] of the fast models on amplitude [N] x frequency [Hz]; NaN where the
    reference diverged. ``sph`` holds (amplitude, frequency, |z_sph|, err_linear,
    err_corrected) rows of SPH records."""

    amplitude: np.ndarray
    frequency: np.ndarray
    z_ref: np.ndarray  # |z| of the reference [m], shape (amplitudes, frequencies)
    err_linear: np.ndarray
    err_corrected: np.ndarray
    threshold: float = 0.1
    dp: float | None = None
    sph: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))

    @property
    def sph_unreliable(self) -> np.ndarray:
        """True where the heave amplitude is below dp (all False without a dp)."""
        return np.zeros(self.z_ref.shape, bool) if self.dp is None else self.z_ref < self.dp

    def save(self, path):
        from wectool.domain.atomicio import atomic_h5

        with atomic_h5(path) as f:
            for name in ("amplitude", "frequency", "z_ref", "err_linear", "err_corrected", "sph"):
                f[name] = getattr(self, name)
            f.attrs["format"] = "wectool-validity-map"
            f.attrs["threshold"] = self.threshold
            f.attrs["dp"] = math.nan if self.dp is None else self.dp
            f.attrs["units"] = ("amplitude [N], frequency [Hz], z_ref [m], errors [-] = |z - z_ref|/|z_ref|; "
                                "sph rows: amplitude [N], frequency [Hz], |z_sph| [m], err_linear, err_corrected")
        return path


def steady_amplitude(t, z, frequency: float) -> complex:
    """Complex first-harmonic heave [m] over the whole periods of the record's second half."""
    from wectool.domain.metrics import harmonic_fit
    from wectool.hybrid.correction import _window

    keep = _window(np.asarray(t, float), 1.0 / frequency)
    return harmonic_fit(t[keep], z[keep], frequency)


def equilibrium(device) -> float:
    """Static heave [m] where rho g V(z) = M g (a float whose mass differs from its design
    displacement floats a little off z = 0)."""
    from scipy.optimize import brentq

    reach = 0.99 * device.hull.draft
    return float(brentq(device.restoring_force, -reach, min(reach, device.hull.z_top), xtol=1e-12))


def reference_response(device, hydro, correction, amplitude: float, frequency: float, dt: float = 0.01,
                       periods: int = 30, solver=None) -> complex:
    """First-harmonic heave [m] of the nonlinear Cummins model (drag, friction, nonlinear
    hydrostatics) under F cos(2 pi f t), ramped over 3 periods, run for ``periods`` from
    rest at the static equilibrium (no free oscillation to leak into the fit)."""
    from wectool.domain.signals import MonochromaticForce
    from wectool.fast.cummins import Cummins

    solver = solver or Cummins(device, hydro, correction=correction, nonlinear_hydrostatics=True,
                               omega_ref=2 * math.pi * frequency)
    sig = MonochromaticForce(float(amplitude), float(frequency), ramp_time=3.0 / frequency)
    ts = solver.run(periods / frequency, dt, [sig], z0=equilibrium(device))
    return steady_amplitude(ts.t, ts.z, frequency)


def validity_map(device, hydro, correction, amplitudes, frequencies, dp: float | None = None,
                 sph_records=(), threshold: float = 0.1, dt: float = 0.01, periods: int = 30) -> ValidityMap:
    """The map on ``amplitudes`` [N] x ``frequencies`` [Hz] (see the module doc).

    ``correction``: the viscous correction of the reference and the corrected model (a
    ViscousCorrection or wectool.fast.coefficients.Correction); ``sph_records``: dicts with
    "amplitude" [N], "frequency" [Hz], "time" [s] and "heave" [m] of SPH runs.
    """
    from wectool.fast.cummins import Cummins
    from wectool.fast.frequency import FrequencyModel

    amps = np.atleast_1d(np.asarray(amplitudes, float))
    freqs = np.atleast_1d(np.asarray(frequencies, float))
    if amps.ndim != 1 or freqs.ndim != 1 or np.any(amps <= 0) or np.any(freqs <= 0):
        raise SceneError("validity", "amplitudes and frequencies must be 1-D arrays of positive values")
    linear = FrequencyModel(device, hydro)
    corrected = FrequencyModel(device, hydro, correction=correction)
    shape = (len(amps), len(freqs))
    z_ref, e_lin, e_cor = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    # one solver for all points unless b_f depends on frequency (then one per frequency)
    constant_bf = len(np.atleast_1d(getattr(correction, "b_f_coeffs", [0.0]))) == 1
    solver = Cummins(device, hydro, correction=correction, nonlinear_hydrostatics=True, omega_ref=1.0) \
        if constant_bf else None
    for j, f in enumerate(freqs):
        w = 2 * math.pi * f
        zl = np.ravel(linear.response_to_force(amps, w).z)
        zc = np.ravel(corrected.response_to_force(amps, w).z)
        for i, a in enumerate(amps):
            try:
                zr = reference_response(device, hydro, correction, a, f, dt, periods, solver)
            except InstabilityError:
                continue
            z_ref[i, j] = abs(zr)
            e_lin[i, j] = abs(zl[i] - zr) / abs(zr)
            e_cor[i, j] = abs(zc[i] - zr) / abs(zr)
    rows = []
    for rec in sph_records:
        a, f = float(rec["amplitude"]), float(rec["frequency"])
        zs = steady_amplitude(rec["time"], rec["heave"], f)
        zl = complex(np.ravel(linear.response_to_force(a, 2 * math.pi * f).z)[0])
        zc = complex(np.ravel(corrected.response_to_force(a, 2 * math.pi * f).z)[0])
        rows.append((a, f, abs(zs), abs(zl - zs) / abs(zs), abs(zc - zs) / abs(zs)))
    return ValidityMap(amps, freqs, z_ref, e_lin, e_cor, threshold, dp, np.array(rows, float).reshape(-1, 5))


def sph_points(correction) -> list[dict]:
    """SPH records behind a ViscousCorrection (its provenance's monochromatic runs whose
    files still exist), as ``validity_map`` sph_records."""
    from pathlib import Path

    from wectool.tanks.run import read_series

    out = []
    for run in getattr(correction, "provenance", {}).get("runs", []):
        path = Path(run.get("label", ""))
        if len(run.get("omega", [])) == 1 and "force_amplitude" in run and path.is_file():
            s = read_series(path)
            out.append({"amplitude": run["force_amplitude"], "frequency": run["omega"][0] / (2 * math.pi),
                        "time": s["time"], "heave": s["heave"]})
    return out


def scene_validity(scene, correction, amplitudes, frequencies, out, dp: float | None = None):
    """The map for a scene's device (BEM from the scene's [bem] band at the tank depth,
    cached), with the SPH points of the correction; writes <name>_validity.h5 and .png."""
    from pathlib import Path

    from wectool.cache import scene_hydro
    from wectool.domain import plots
    from wectool.tanks.presets import RADIATION_DEPTH

    depth = RADIATION_DEPTH if math.isinf(scene.depth) else scene.depth
    b = scene.bem
    lo, hi = float(np.min(frequencies)), float(np.max(frequencies))
    if lo < b.f_min or hi > b.f_max:
        raise SceneError("validity.frequencies", f"[{lo:g}, {hi:g}] Hz leaves the [bem] band [{b.f_min:g}, {b.f_max:g}] Hz")
    hydro = scene_hydro(scene, depth=depth)
    vmap = validity_map(scene.device, hydro, correction, amplitudes, frequencies, dp=dp,
                        sph_records=sph_points(correction))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h5 = vmap.save(out / f"{scene.name}_validity.h5")
    png = plots.validity_map(vmap, out / f"{scene.name}_validity.png",
                             f"{scene.device.name}, depth {depth:g} m: Cd = {getattr(correction, 'cd', 0.0):.3g}")
    return vmap, [h5, png]


def linear_heave_range(device, tol: float = 0.01, step: float = 0.002) -> tuple[float, float]:
    """Heave offsets (z_lo, z_hi) [m] around the design draft over which the waterplane area
    stays within ``tol`` of its design value: where the linear (constant-stiffness) model
    holds. The WaveBot's vertical wall gives (-0.2, 0.16): deck awash below, cone above."""
    a0 = device.hull.waterplane_area(0.0)
    limits = []
    for sign in (-1.0, 1.0):
        z = 0.0
        while abs(z) < device.hull.draft + 1.0:
            nxt = z + sign * step
            if abs(device.hull.waterplane_area(nxt) / a0 - 1.0) > tol:  # 0 out of the water
                break
            z = nxt
        limits.append(z)
    return limits[0], limits[1]


def linear_validity_warning(device, heave) -> str | None:
    """A warning when a linear-model heave record (or amplitude) [m] leaves
    :func:`linear_heave_range`; None while it stays inside."""
    z = np.atleast_1d(np.asarray(heave, float))
    lo, hi = linear_heave_range(device)
    if z.min() >= lo and z.max() <= hi:
        return None
    return (f"warning: the heave reaches [{z.min():.3g}, {z.max():.3g}] m, outside [{lo:.3g}, {hi:.3g}] m "
            "where the waterplane area is constant; the linear model is past its validity there "
            "(use SPH, or wectool.fast.cummins.Cummins with nonlinear_hydrostatics=True)")


def report_linear_validity(scene, heave) -> None:
    """Print :func:`linear_validity_warning` for a scene's linear-model heave, if any."""
    warning = linear_validity_warning(scene.device, heave)
    if warning:
        print(f"{scene.name}: {warning}")
