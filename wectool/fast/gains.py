"""Sweeps over the fast model. First part: controller-gain studies on k_pto x b_pto grids.

Frequency domain, PI law F_pto = k z + b v (docs/design.md). At each component of force
amplitude |F_n| (regular wave: one; sea state: |X|^2 S dw weights on n frequencies)

    P(k, b) = sum_n (-b) * w2f_n / ((R_n - b)^2 + (X_n + k/w_n)^2),   Zi_n = R_n + i X_n

with w2f_n = |F_n|^2 / 2. The stability verdict per point comes from the closed-loop
characteristic polynomial chi = c0 + k ck + b cb (heave + fitted radiation state space,
wectool.fast.closed_loop.characteristic_polynomial), tested with a vectorised Routh array;
unstable points get NaN power. Quadratic drag is not part of gain studies (linear b_f is).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from wectool.domain.errors import SceneError


@njit(cache=True, parallel=True)
def _power_grid(k, b, omega, re0, im0, w2f):
    """P[i, j] = sum_n -b_j w2f_n / ((re0_n - b_j)^2 + (im0_n + k_i/omega_n)^2) [W]."""
    nk, nb, nw = k.size, b.size, omega.size
    out = np.empty((nk, nb))
    inv_w = 1.0 / omega
    for i in prange(nk):
        for j in range(nb):
            acc = 0.0
            for n in range(nw):
                r = re0[n] - b[j]
                x = im0[n] + k[i] * inv_w[n]
                acc += w2f[n] / (r * r + x * x)
            out[i, j] = -b[j] * acc
    return out


def routh_stable(coeffs) -> np.ndarray:
    """Strict stability (all roots in Re s < 0) of real polynomials, rows of ``coeffs``
    (highest power first), by the Routh array: all first-column entries of one sign.
    A zero in the first column (marginal or degenerate) counts as not stable."""
    c = np.atleast_2d(np.asarray(coeffs, float))
    c = c * np.where(c[:, :1] < 0, -1.0, 1.0)
    deg = c.shape[1] - 1
    width = deg // 2 + 1
    r0 = np.zeros((len(c), width))
    r1 = np.zeros((len(c), width))
    r0[:, : len(c[0, 0::2])] = c[:, 0::2]
    r1[:, : len(c[0, 1::2])] = c[:, 1::2]
    ok = c[:, 0] > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(deg):
            ok &= r1[:, 0] > 0
            if i == deg - 1:
                break
            new = np.zeros_like(r0)
            new[:, :-1] = (r1[:, :1] * r0[:, 1:] - r0[:, :1] * r1[:, 1:]) / r1[:, :1]
            r0, r1 = r1, new
    return ok


def stability_grid(model, k, b, chunk: int = 250_000) -> np.ndarray:
    """Closed-loop stability [len(k), len(b)] of the PI gains on a grid (True: stable)."""
    from wectool.fast.closed_loop import characteristic_polynomial

    c0, ck, cb = characteristic_polynomial(model.mass + model.radiation.a_inf, model.stiffness,
                                           model.b_f_min(), model.radiation)
    kk, bb = np.meshgrid(np.asarray(k, float), np.asarray(b, float), indexing="ij")
    kf, bf = kk.ravel(), bb.ravel()
    out = np.empty(kf.size, bool)
    for s in range(0, kf.size, chunk):
        sl = slice(s, s + chunk)
        out[sl] = routh_stable(c0 + kf[sl, None] * ck + bf[sl, None] * cb)
    return out.reshape(kk.shape)


@dataclass
class GainStudy:
    """Mean absorbed power [W] over k_pto [N/m] x b_pto [N s/m]; NaN where unstable."""

    k: np.ndarray
    b: np.ndarray
    power: np.ndarray
    stable: np.ndarray
    sea: dict = field(default_factory=dict)

    @property
    def best(self) -> tuple[float, float, float]:
        """(k, b, power) of the best stable grid point."""
        if not np.any(np.isfinite(self.power)):
            return math.nan, math.nan, math.nan
        i, j = np.unravel_index(np.nanargmax(self.power), self.power.shape)
        return float(self.k[i]), float(self.b[j]), float(self.power[i, j])

    def save(self, path):
        import json

        from wectool.domain.atomicio import atomic_h5

        with atomic_h5(path) as f:
            f["k_pto"], f["b_pto"], f["power"], f["stable"] = self.k, self.b, self.power, self.stable
            f.attrs["format"] = "wectool-gain-study"
            f.attrs["units"] = "k_pto [N/m], b_pto [N s/m], power [W] (NaN: unstable)"
            f.attrs["sea"] = json.dumps(self.sea)
            f.attrs["best"] = json.dumps(self.best)
        return path


def _grid(values, name):
    v = np.ascontiguousarray(np.atleast_1d(np.asarray(values, float)))
    if v.ndim != 1 or v.size < 1 or not np.all(np.isfinite(v)):
        raise SceneError(name, "needs a 1-D array of finite gains")
    return v


def gain_power(model, k, b, omega, w2f) -> np.ndarray:
    """Power grid [len(k), len(b)] for component weights w2f_n = |F_n|^2/2 at omega_n [rad/s]."""
    omega = np.ascontiguousarray(np.atleast_1d(np.asarray(omega, float)))
    zi = model.impedance(omega)
    return _power_grid(_grid(k, "k_pto"), _grid(b, "b_pto"), omega, np.ascontiguousarray(zi.real),
                       np.ascontiguousarray(zi.imag), np.ascontiguousarray(np.atleast_1d(w2f), dtype=float))


def _study(model, k, b, omega, w2f, sea) -> GainStudy:
    k, b = _grid(k, "k_pto"), _grid(b, "b_pto")
    power = gain_power(model, k, b, omega, w2f)
    stable = stability_grid(model, k, b)
    power[~stable] = np.nan
    if model.drag > 0:
        sea = dict(sea, note="quadratic drag ignored in gain studies (linear b_f kept)")
    return GainStudy(k, b, power, stable, sea)


def gain_study_regular(model, height: float, period: float, k, b) -> GainStudy:
    """Gain study in a regular wave of height H [m] and period T [s]."""
    w = 2 * math.pi / float(period)
    f = abs(complex(model.coeffs.excitation(w))) * 0.5 * float(height)
    return _study(model, k, b, [w], [0.5 * f * f], {"type": "regular", "height": height, "period": period})


def gain_study_sea(model, hs: float, tp: float, k, b, gamma: float = 3.3, n_freq: int = 50) -> GainStudy:
    """Gain study in a JONSWAP sea state (Hs [m], Tp [s]) on n_freq frequencies of the band."""
    w, w2f = model.spectral_excitation(hs, tp, gamma, n_freq)
    return _study(model, k, b, w, w2f, {"type": "jonswap", "hs": hs, "tp": tp, "gamma": gamma, "n_freq": n_freq})


def scene_gain_study(scene, hydro, nk: int = 201, nb: int = 201, k_range=None, b_range=None) -> GainStudy:
    """Gain study for a scene's waves (regular or irregular) with the scene's device.

    Default grids: k_pto over [-K_hs, 1.5 K_hs], b_pto over [-6 max B, 2 max B].
    """
    from wectool.domain.waves import IrregularWave, RegularWave
    from wectool.fast.frequency import FrequencyModel

    model = FrequencyModel(scene.device, hydro)
    k_range = k_range or (-model.stiffness, 1.5 * model.stiffness)
    bmax = float(np.max(model.coeffs.b_data))
    b_range = b_range or (-6 * bmax, 2 * bmax)
    k, b = np.linspace(*k_range, int(nk)), np.linspace(*b_range, int(nb))
    if isinstance(scene.waves, RegularWave):
        return gain_study_regular(model, scene.waves.height, scene.waves.period, k, b)
    if isinstance(scene.waves, IrregularWave):
        return gain_study_sea(model, scene.waves.hs, scene.waves.tp, k, b, gamma=scene.waves.gamma)
    raise SceneError("waves", "a gain study needs regular or irregular waves in the scene")
