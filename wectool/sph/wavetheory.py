"""Wavemaker theory: paddle transfer functions (first and second order) and target waves.

Linear, SI units, waves in +x, complex amplitudes of exp(+i*omega*t). A paddle of still
depth h moves with displacement X(t)*f(z) (X at the still-water level, s = z + h above
the floor): a piston has f = 1, a flap hinged at height s_h above the floor has
f = (s - s_h)/(h - s_h) above the hinge (0 below; s_h < 0 puts the hinge under the floor).
Matching the paddle velocity with the modes of the wavemaker problem (Dean & Dalrymple
1991, sec. 6.2) gives the progressive wave and the evanescent modes kappa_m
(omega^2 = -g*kappa*tan(kappa*h)) per unit paddle displacement amplitude X:

    eta_0 = i*X * 4*sinh(kh)*k*F_0/(sinh 2kh + 2kh),     F_0 = int f cosh(k s) ds
    eta_m =   X * 4*sin(kappa h)*kappa*F_m/(sin 2kappa h + 2kappa h), F_m = int f cos(kappa s) ds

so H/S = 4 sinh(kh) k F_0/(sinh 2kh + 2kh) (Biesel 1951; piston (sinh^2 form), flap with
a bottom hinge 4 sinh(kh)(kh sinh kh - cosh kh + 1)/(kh (sinh 2kh + 2kh))).

Second order, regular wave, piston or flap (Madsen 1971; Schaffer 1996, superharmonics): the
first-order field is the sum of modes phi_j = P_j cos(K_j s) exp(-K_j x) (K_0 = i k, K_m =
kappa_m), P_j from the paddle velocity X1_t f(s) projected on cos(K_j s). Each pair (j, l) forces the second-order free-surface condition with
exp(-(K_j + K_l) x) and has the forced solution A_jl cos(K_jl s) exp(-K_jl x),
K_jl = K_j + K_l (the pair (0, 0) is the Stokes bound wave eta_2B = Re(A^2 k cosh kh
(2 + cosh 2kh)/(4 sinh^3 kh) exp(2i(omega t - k x))), deep water k a^2/2; the others are
local). What they leave of the paddle condition (the kinematic condition on x = X1 f(s),
expanded about x = 0) phi2_x(0, s) = X2_t f - X1 f phi1_xx(0, s) + X1 f' phi1_z(0, s)
radiates as a spurious free wave of wavenumber k2 ((2 omega)^2 = g k2 tanh k2 h) unless
the second-order paddle motion X2 f cancels its projection on cosh(k2 s) (a piston: f = 1,
f' = 0; a flap's X2 tends to twice the piston's in shallow water, as its first order). Without the
evanescent modes this is the progressive-mode transfer function, which tends to Madsen's
long-wave stroke H^2/(32 h) (3 cosh kh/sinh^3 kh - 2 S/H) in shallow water; the local
terms matter from kh ~ 0.5 (a factor 3.9 on |X2| at kh = 1.16, near the zero of the
progressive part alone, which changes sign by kh = 1.5).

Target waves: :class:`Components` (any sum of components), :func:`focused_wave` (phases
aligned at a focus point and time, spectrum shape from JONSWAP), irregular seas are
:class:`wectool.domain.waves.IrregularWave` (JONSWAP / Pierson-Moskowitz, seeded phases).
Breaking limit (Miche 1944): H/L <= 0.142 tanh(kh).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wectool.domain.errors import SceneError, check_range
from wectool.domain.waves import (
    GRAVITY,
    IrregularWave,
    RegularWave,
    jonswap,
    wavenumber,
)

MICHE = 0.142


def stroke_ratio(kh):
    """Piston stroke over wave height S/H (Biesel) as a function of kh; arrays accepted."""
    x = 2.0 * np.asarray(kh, dtype=float)
    deep = x > 60.0
    xs = np.where(deep, 1.0, x)
    r = (np.sinh(xs) + xs) / (4.0 * np.sinh(0.5 * xs) ** 2)  # cosh x - 1 = 2 sinh^2(x/2)
    return np.where(deep, 0.5, r)


def _hinge(depth: float, hinge) -> float:
    """Hinge height above the floor s_h [m] (None: a piston, -inf); must lie below the
    still-water level."""
    if hinge is None:
        return -math.inf
    s_h = check_range("wavemaker.hinge", hinge)
    if not s_h < depth:
        raise SceneError("wavemaker.hinge", f"hinge {s_h:g} m above the floor is not below the still-water "
                         f"level ({depth:g} m above the floor)")
    return s_h


def _progressive_ratio(k, depth: float, s_h: float):
    """H/S = 4 sinh(kh) k F_0/(sinh 2kh + 2kh), every term scaled by exp(-2kh) (any kh)."""
    k = np.asarray(k, float)
    kh = k * depth
    e = np.exp(-2.0 * kh)
    sh = 0.5 * (1.0 - e)  # sinh(kh) exp(-kh)
    den = 0.5 * (1.0 - e * e) + 2.0 * kh * e  # (sinh 2kh + 2kh) exp(-2kh)
    if math.isinf(s_h):
        kf = sh  # k F_0 exp(-kh) = sinh(kh) exp(-kh)
    else:
        s0 = max(s_h, 0.0)
        length = depth - s_h
        # k*int_{s0}^{h} (s - s_h)/(h - s_h) cosh(ks) ds, scaled by exp(-kh)
        ch_s0 = 0.5 * (np.exp(-k * (depth - s0)) + np.exp(-k * (depth + s0)))
        sh_s0 = 0.5 * (np.exp(-k * (depth - s0)) - np.exp(-k * (depth + s0)))
        ch = 0.5 * (1.0 + e)
        kf = sh - (s0 - s_h) * sh_s0 / length - (ch - ch_s0) / (k * length)
    return 4.0 * sh * kf / den


def transfer(omega, depth: float, hinge=None, g: float = GRAVITY):
    """Paddle stroke over wave height S/H (stroke at the still-water level) for frequencies
    ``omega`` [rad/s] in water of ``depth`` [m]: a piston (``hinge`` None) or a flap hinged
    ``hinge`` [m] above the floor (negative: below it); arrays accepted."""
    s_h = _hinge(depth, hinge)
    k = wavenumber(omega, depth, g)
    return 1.0 / _progressive_ratio(k, depth, s_h)


def flap_stroke_ratio(kh, hinge_fraction: float = 0.0):
    """Flap S/H as a function of kh for a hinge ``hinge_fraction``*h above the floor."""
    kh = np.asarray(kh, float)
    return 1.0 / _progressive_ratio(kh, 1.0, _hinge(1.0, hinge_fraction))


def evanescent_wavenumbers(omega: float, depth: float, modes: int, g: float = GRAVITY):
    """The first ``modes`` roots kappa_m [1/m] of omega^2 = -g*kappa*tan(kappa*h), one in
    each interval kappa*h in ((m - 1/2)*pi, m*pi), by bisection (y*tan(y) increases there)."""
    nu = omega * omega * depth / g
    m = np.arange(1, modes + 1, dtype=float)
    lo, hi = (m - 0.5) * math.pi + 1e-12, m * math.pi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        neg = mid * np.tan(mid) + nu < 0.0
        lo, hi = np.where(neg, mid, lo), np.where(neg, hi, mid)
    return 0.5 * (lo + hi) / depth


def gauge_transfer(omega: float, depth: float, distance: float, modes: int = 400,
                   g: float = GRAVITY, hinge=None) -> complex:
    """Linear elevation at ``distance`` [m] in front of a paddle (piston, or flap hinged
    ``hinge`` [m] above the floor) over the progressive elevation at its face:
    exp(-i*k*d) + sum_m (eta_m/eta_0)*exp(-kappa_m*d) (the modal solution of the module doc)."""
    s_h = _hinge(depth, hinge)
    k = float(wavenumber(omega, depth, g))
    kap = evanescent_wavenumbers(omega, depth, modes, g)
    y = kap * depth
    if math.isinf(s_h):
        kf = np.sin(y)  # kappa*F_m of a piston
    else:
        s0 = max(s_h, 0.0)

        def prim(s):  # kappa * int (s - s_h) cos(kappa s) ds / (h - s_h)
            return ((s - s_h) * np.sin(kap * s) + np.cos(kap * s) / kap) / (depth - s_h)

        kf = prim(depth) - prim(s0)
    eta_m = 4.0 * np.sin(y) * kf / (np.sin(2 * y) + 2 * y)
    eta_0 = 1j * float(_progressive_ratio(k, depth, s_h))
    return complex(np.exp(-1j * k * distance) + np.sum(eta_m / eta_0 * np.exp(-kap * distance)))


# -- second order (regular waves, piston or flap) ----------------------------------------------

def _exp_moments(a, s0: float, s1: float):
    """int_{s0}^{s1} exp(a s) ds and int_{s0}^{s1} s exp(a s) ds for complex a != 0."""
    e0, e1 = np.exp(a * s0), np.exp(a * s1)
    return (e1 - e0) / a, (e1 * (s1 - 1 / a) - e0 * (s0 - 1 / a)) / a


def _profile_integrals(kv, q: float, depth: float, s_h: float):
    """int_0^h f cos(K s) cosh(q s) ds and int_0^h f' sin(K s) cosh(q s) ds for each K of
    ``kv`` (complex), for the paddle profile f of hinge height ``s_h`` (-inf: a piston,
    f = 1; else (s - s_h)/(h - s_h) above max(s_h, 0), 0 below), from the exponentials
    cos(K s) cosh(q s) = sum exp((+-iK +- q) s)/4 (K = 0 with q = 0 not allowed)."""
    kv = np.asarray(kv, complex)
    s0 = 0.0 if math.isinf(s_h) else max(s_h, 0.0)
    c0 = c1 = s0_sin = 0.0
    for sigma in (1.0, -1.0):
        for tau in (1.0, -1.0):
            i0, i1 = _exp_moments(sigma * 1j * kv + tau * q, s0, depth)
            c0, c1, s0_sin = c0 + 0.25 * i0, c1 + 0.25 * i1, s0_sin + sigma * i0 / 4j
    if math.isinf(s_h):
        return c0, np.zeros_like(c0)
    arm = depth - s_h
    return (c1 - s_h * c0) / arm, s0_sin / arm


def bound_coefficient(k, depth: float):
    """Second-order bound (Stokes) harmonic per squared first-order amplitude [1/m]:
    k cosh kh (2 + cosh 2kh)/(4 sinh^3 kh) (deep water k/2, i.e. k a^2/2)."""
    k = np.asarray(k, float)
    kh = np.minimum(k * depth, 20.0)  # exact to exp(-40) beyond
    return k * np.cosh(kh) * (2.0 + np.cosh(2 * kh)) / (4.0 * np.sinh(kh) ** 3)


def second_order_solution(amplitude: complex, omega: float, depth: float, g: float = GRAVITY,
                          modes: int = 200, hinge=None) -> dict:
    """Second-order superharmonic solution of a regular wave of complex amplitude
    ``amplitude`` [m] made by a piston (``hinge`` None) or a flap hinged ``hinge`` [m] above
    the floor (module doc), with ``modes`` evanescent first-order modes (0: the
    progressive part alone). Returns the first-order modes ``K`` [1/m], ``P`` [m^2/s]
    (phi1 = Re(sum P cos(K s) exp(-K x) exp(i omega t))), displacement ``X1`` [m], the
    forced second-order pairs ``K2`` (K_j + K_l) and ``A2`` (phi2 = Re(sum A2 cos(K2 s)
    exp(-K2 x) exp(2i omega t))), the free wavenumber ``k2`` and the paddle motion ``X2``
    [m] that leaves no free second harmonic; ``depth`` is the one used and ``hinge`` the
    hinge height above its floor (deep water is capped at 15/k, beyond the reach of the
    modes, the hinge kept at its depth under the still-water level)."""
    s_h = _hinge(depth, hinge)
    k = float(wavenumber(omega, depth, g))
    h = min(depth, 15.0 / k)
    s_h -= depth - h
    w2 = omega * omega
    kk = np.concatenate([[1j * k], evanescent_wavenumbers(omega, h, modes, g)]) if modes else np.array([1j * k])
    x1 = -1j * complex(amplitude) / complex(_progressive_ratio(k, h, s_h))
    norm = (np.sin(2 * kk * h) + 2 * kk * h) / (4 * kk)
    p = -1j * omega * x1 * _profile_integrals(kk, 0.0, h, s_h)[0] / (kk * norm)
    c = np.cos(kk * h)
    u, w = -kk * p * c, -kk * p * np.sin(kk * h)  # velocities at z = 0
    # second-order free-surface forcing g phi_z + phi_tt = -(|grad phi|^2)_t + phi_t (g phi_z + phi_tt)_z / g
    dz = p * c * (-g * kk * kk - w2 * w2 / g)
    forcing = -1j * omega * (np.outer(u, u) + np.outer(w, w)) + 0.5j * omega / g * np.outer(p * c, dz)
    kp = kk[:, None] + kk[None, :]
    forced = forcing / (-g * kp * np.sin(kp * h) - 4 * w2 * np.cos(kp * h))
    k2 = float(wavenumber(2 * omega, h, g))

    def on_free(kv):  # int_0^h cos(K s) cosh(k2 s) ds
        return (kv * np.sin(kv * h) * math.cosh(k2 * h) + k2 * np.cos(kv * h) * math.sinh(k2 * h)) / (kv * kv + k2 * k2)

    # paddle: phi2_x(0, s) = X2_t f - X1 f phi1_xx(0, s) + X1 f' phi1_z(0, s); the forced
    # potentials take their share
    f_cos, df_sin = _profile_integrals(kk, k2, h, s_h)
    rest = (-0.5 * x1 * np.sum(kk * kk * p * f_cos) - 0.5 * x1 * np.sum(kk * p * df_sin)
            + np.sum(kp * forced * on_free(kp)))
    x2 = complex(-rest / (2j * omega * complex(_profile_integrals(np.zeros(1), k2, h, s_h)[0][0])))
    return {"K": kk, "P": p, "X1": x1, "K2": kp.ravel(), "A2": forced.ravel(), "k2": k2, "X2": x2, "depth": h,
            "hinge": s_h}


def second_order_stroke(amplitude: complex, omega: float, depth: float, g: float = GRAVITY,
                        modes: int = 200, hinge=None) -> complex:
    """Complex second-order displacement X2 [m] (of exp(2i omega t), at the still-water
    level) of a piston (``hinge`` None) or a flap hinged ``hinge`` [m] above the floor that
    cancels the spurious free second harmonic of a regular wave of complex amplitude
    ``amplitude`` [m] (:func:`second_order_solution`)."""
    return second_order_solution(amplitude, omega, depth, g, modes, hinge)["X2"]


def check_breaking(height: float, k: float, depth: float, what: str = "waves.height") -> None:
    """SceneError when H/L > 0.142 tanh(kh) (Miche's limit)."""
    limit = MICHE * math.tanh(k * depth)
    steep = height * k / (2 * math.pi)
    if steep > limit:
        raise SceneError(what, f"H/L = {steep:.4f} exceeds the breaking limit 0.142 tanh(kh) = {limit:.4f} "
                         f"(H = {height:.4g} m, L = {2 * math.pi / k:.4g} m, kh = {k * depth:.3g})")


# -- target waves -------------------------------------------------------------------------------

@dataclass
class Components:
    """A target wave as linear components (the IrregularWave interface): ``omega``
    [rad/s], complex ``amplitudes`` [m] at x = 0, ``depth`` [m]."""

    omega: np.ndarray
    amplitudes: np.ndarray
    depth: float
    g: float = GRAVITY

    def __post_init__(self):
        self.omega = np.atleast_1d(np.asarray(self.omega, dtype=float))
        self.amplitudes = np.atleast_1d(np.asarray(self.amplitudes, dtype=complex))
        if self.omega.shape != self.amplitudes.shape:
            raise SceneError("waves", "omega and amplitudes must have the same length")
        if not (np.all(np.isfinite(self.omega)) and np.all(np.isfinite(self.amplitudes))):
            raise SceneError("waves", "component frequencies and amplitudes must be finite")
        if np.any(self.omega <= 0):
            raise SceneError("waves.omega", "component frequencies must be > 0")

    @classmethod
    def from_signal(cls, t, eta, depth: float, omega_max: float | None = None,
                    g: float = GRAVITY) -> Components:
        """Fourier components of a target elevation record eta(t) at x = 0 (uniform t; the
        record is taken as one period of a periodic signal; the mean is dropped)."""
        t, eta = np.asarray(t, float), np.asarray(eta, float)
        n = len(t)
        c = np.fft.rfft(eta) * 2.0 / n
        w = 2 * math.pi * np.fft.rfftfreq(n, t[1] - t[0])
        c = c * np.exp(-1j * w * t[0])  # phases referenced at t = 0
        keep = (w > 0) & (w < (omega_max or np.inf)) & (np.arange(len(w)) < (n + 1) // 2)
        return cls(w[keep], c[keep], depth, g)

    def elevation(self, t, x=0.0):
        """Linear elevation [m] at times ``t`` and position ``x``."""
        k = wavenumber(self.omega, self.depth, self.g)
        return np.real(np.exp(1j * (np.multiply.outer(np.asarray(t, float), self.omega) - k * x))
                       @ self.amplitudes)


def components(wave) -> Components:
    """A RegularWave, IrregularWave or Components as Components (finite depth)."""
    if isinstance(wave, RegularWave):
        return Components(np.array([wave.omega]), np.array([wave.amplitude]), wave.depth, wave.g)
    if isinstance(wave, (IrregularWave, Components)):
        return Components(wave.omega, wave.amplitudes, wave.depth, wave.g)
    raise SceneError("waves", f"{type(wave).__name__}: expected RegularWave, IrregularWave or Components")


def focused_wave(crest: float, tp: float, depth: float, x_focus: float, t_focus: float,
                 gamma: float = 3.3, duration: float = 64.0, band=(0.5, 3.0),
                 g: float = GRAVITY) -> Components:
    """Focused wave group (NewWave shape, Tromans et al. 1991): components of a JONSWAP
    spectrum (``tp`` [s], ``gamma``) over ``band`` (in units of the peak frequency), spaced
    2*pi/``duration``, amplitudes a_n proportional to S(omega_n) with sum a_n = ``crest``
    [m] and phases such that every crest is at ``x_focus`` [m] at ``t_focus`` [s]:
    eta = sum a_n cos(omega_n (t - t_f) - k_n (x - x_f)). Refused when the linear crest
    steepness at the peak, 2*crest/L_p, exceeds the breaking limit."""
    check_range("waves.crest", crest, 0.0, low_open=True)
    check_range("waves.tp", tp, 0.0, low_open=True)
    check_range("waves.x_focus", x_focus)
    check_range("waves.t_focus", t_focus, 0.0)
    check_range("waves.duration", duration, 0.0, low_open=True)
    lo, hi = (check_range("waves.band", b, 0.0, low_open=True) for b in band)
    if not lo < 1.0 < hi:
        raise SceneError("waves.band", f"{band}: must enclose the peak (lo < 1 < hi)")
    wp, dw = 2 * math.pi / tp, 2 * math.pi / duration
    omega = dw * np.arange(max(1, math.ceil(lo * wp / dw)), math.floor(hi * wp / dw) + 1)
    s = jonswap(omega, 1.0, tp, gamma)
    a = crest * s / s.sum()
    k = wavenumber(omega, depth, g)
    check_breaking(2 * crest, float(wavenumber(wp, depth, g)), depth, "waves.crest")
    return Components(omega, a * np.exp(1j * (k * x_focus - omega * t_focus)), depth, g)
