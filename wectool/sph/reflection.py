"""Incident and reflected waves from elevation records at known positions.

At one frequency the record at probe p (position x_p) has the complex amplitude
Z_p = A_I*exp(-i*k*x_p) + A_R*exp(+i*k*x_p) (waves travelling in +x and -x, complex
amplitudes of exp(+i*omega*t)). Two probes give Goda & Suzuki (1976) exactly:

    A_I = (Z_1*exp(i*k*D) - Z_2)/(2i*sin(k*D)),
    A_R = (Z_2 - Z_1*exp(-i*k*D))/(2i*sin(k*D))

(x_1 = 0, x_2 = D; singular where k*D is a multiple of pi, best near D = L/4), and three or more give the least-squares estimate of Mansard & Funke (1980), which tolerates
noise and the singular spacings of a single pair. The reflection coefficient is
Kr = |A_R|/|A_I|. Regular waves: Z_p from a least-squares harmonic fit over the window;
irregular waves: per FFT bin, with Kr = sqrt(sum|A_R|^2/sum|A_I|^2) over a band.
"""

from __future__ import annotations

import math

import numpy as np

from wectool.domain.errors import SceneError
from wectool.domain.waves import GRAVITY, wavenumber


def harmonic(t, eta, omega: float) -> complex:
    """Complex amplitude c with eta ~ Re(c*exp(i*omega*t)) + mean, least squares over t."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    a = np.column_stack([np.cos(omega * t), -np.sin(omega * t), np.ones_like(t)])
    cr, ci, _ = np.linalg.lstsq(a, eta, rcond=None)[0]
    return complex(cr, ci)


def separate(z, x, k: float):
    """(A_I, A_R) from complex amplitudes ``z`` at positions ``x`` [m], wavenumber k."""
    z, x = np.asarray(z, complex), np.asarray(x, float)
    if len(x) < 2:
        raise SceneError("probes", "at least two probes are needed")
    if len(x) == 2 and abs(math.sin(k * (x[1] - x[0]))) < 0.1:
        raise SceneError("probes", f"spacing {x[1] - x[0]:.4g} m gives k*dx = "
                         f"{k * (x[1] - x[0]):.3f} rad, too close to a multiple of pi; "
                         "use about a quarter wavelength or three probes")
    m = np.column_stack([np.exp(-1j * k * x), np.exp(1j * k * x)])
    a_i, a_r = np.linalg.lstsq(m, z, rcond=None)[0]
    return complex(a_i), complex(a_r)


def reflection_regular(t, etas, x, omega: float, depth: float, g: float = GRAVITY) -> dict:
    """Regular wave: incident/reflected amplitudes [m], Kr and the incident height [m]
    from records ``etas`` (one row per probe, sampled at ``t``) at positions ``x``."""
    k = float(wavenumber(omega, depth, g))
    z = [harmonic(t, e, omega) for e in np.atleast_2d(etas)]
    a_i, a_r = separate(z, x, k)
    return {"incident": abs(a_i), "reflected": abs(a_r), "kr": abs(a_r) / abs(a_i),
            "height": 2 * abs(a_i), "a_incident": a_i, "a_reflected": a_r}


def reflection_spectral(t, etas, x, depth: float, band, g: float = GRAVITY) -> dict:
    """Irregular waves: per-bin incident/reflected amplitudes and the bulk Kr over the
    frequency ``band`` (omega_lo, omega_hi) [rad/s]; bins where the probe array is
    ill-conditioned are skipped. Records must share a uniform time step."""
    t = np.asarray(t, float)
    etas = np.atleast_2d(np.asarray(etas, float))
    n = len(t)
    spec = np.fft.rfft(etas - etas.mean(axis=1, keepdims=True), axis=1) * 2.0 / n
    omega = 2 * math.pi * np.fft.rfftfreq(n, t[1] - t[0])
    keep = (omega >= band[0]) & (omega <= band[1])
    a_i, a_r, w_ok = [], [], []
    for w, z in zip(omega[keep], spec[:, keep].T):
        k = float(wavenumber(w, depth, g))
        m = np.column_stack([np.exp(-1j * k * np.asarray(x)), np.exp(1j * k * np.asarray(x))])
        if np.linalg.cond(m) > 10:
            continue
        sol = np.linalg.lstsq(m, z, rcond=None)[0]
        a_i.append(sol[0])
        a_r.append(sol[1])
        w_ok.append(w)
    a_i, a_r = np.array(a_i), np.array(a_r)
    kr = math.sqrt(np.sum(np.abs(a_r) ** 2) / np.sum(np.abs(a_i) ** 2)) if len(a_i) else math.nan
    return {"omega": np.array(w_ok), "incident": a_i, "reflected": a_r, "kr": kr}
