"""System identification of the heave impedance from force and velocity records.

Complex amplitudes of exp(+i*omega*t); Zi = F_hat / v_hat [N s/m] for a force F applied to
the float and its heave velocity v (Bacelli, Coe et al. 2017). A multisine of period T is
analysed by FFT over a whole number of periods, where every harmonic n/T falls exactly on a
bin (no leakage); a monochromatic run by least squares at its frequency.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter

from wectool.domain.errors import SceneError
from wectool.domain.metrics import harmonic_fit, index_of_agreement

__all__ = ["impedance_fft", "impedance_lsq", "smooth_spectrum", "index_of_agreement"]


def _uniform_dt(t) -> float:
    t = np.asarray(t, float)
    dt = np.diff(t)
    if len(t) < 4 or np.any(np.abs(dt - dt[0]) > 1e-6 * dt[0]):
        raise SceneError("record.t", "needs a uniformly sampled record of at least 4 samples")
    return float(dt[0])


def impedance_fft(t, force, velocity, period: float, band=None, n_periods: int | None = None,
                  threshold: float = 1e-3):
    """(f [Hz], Zi [N s/m]) at the harmonics of a periodic force of ``period`` [s].

    Uses the last ``n_periods`` whole periods of the record (default: as many as fit);
    keeps the bins inside ``band`` = (f_min, f_max) [Hz] if given, else those whose force
    amplitude exceeds ``threshold`` times the largest.
    """
    dt = _uniform_dt(t)
    per = int(round(period / dt))
    if abs(per * dt - period) > 1e-6 * period:
        raise SceneError("record.dt", f"the period {period:g} s is not a whole number of samples dt = {dt:g} s")
    n_avail = len(t) // per
    n_periods = n_avail if n_periods is None else int(n_periods)
    if n_periods < 1 or n_periods > n_avail:
        raise SceneError("n_periods", f"{n_periods}; the record holds {n_avail} whole periods of {period:g} s")
    m = n_periods * per
    fh = np.fft.rfft(np.asarray(force, float)[-m:])
    vh = np.fft.rfft(np.asarray(velocity, float)[-m:])
    freq = np.fft.rfftfreq(m, dt)
    on_harmonic = (np.arange(len(freq)) % n_periods) == 0
    if band is not None:
        keep = on_harmonic & (freq >= band[0] - 1e-9) & (freq <= band[1] + 1e-9)
    else:
        keep = on_harmonic & (np.abs(fh) > threshold * np.abs(fh[1:]).max()) & (freq > 0)
    return freq[keep], fh[keep] / vh[keep]


def impedance_lsq(t, force, velocity, frequency: float) -> complex:
    """Zi [N s/m] at ``frequency`` [Hz] from a monochromatic record, by least squares."""
    return harmonic_fit(t, force, frequency) / harmonic_fit(t, velocity, frequency)


def smooth_spectrum(values, window: int = 11, order: int = 2):
    """Savitzky-Golay smoothing (scipy.signal.savgol_filter) of a real or complex spectrum;
    the window is shrunk to the longest odd length the data allow."""
    y = np.asarray(values)
    window = min(int(window), len(y) if len(y) % 2 else len(y) - 1)
    if window <= order:
        return y.copy()
    if np.iscomplexobj(y):
        return savgol_filter(y.real, window, order) + 1j * savgol_filter(y.imag, window, order)
    return savgol_filter(y, window, order)
