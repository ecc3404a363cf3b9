"""Linear (Airy) waves: dispersion, regular waves, spectra and irregular sea states.

SI units, z up, still water at z = 0, waves travel in +x. Time-harmonic quantities are
complex amplitudes of exp(+i*omega*t): the elevation of a regular wave is
eta = Re(a * exp(i*(omega*t - k*x))).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wectool.domain.errors import SceneError, check_range

GRAVITY = 9.81


def wavenumber(omega, depth=math.inf, g: float = GRAVITY):
    """Solve omega^2 = g*k*tanh(k*h) for k [rad/m], to machine precision, any kh.

    Works on arrays. Newton's method on x = k*h from the Guo (2002) explicit estimate
    converges in 2-4 iterations everywhere (deep, intermediate and shallow water).
    """
    omega = _finite_array("omega", omega, "rad/s")
    depth = _check_depth(depth)
    g = check_range("g", g, 0.0, low_open=True)
    if not math.isfinite(depth):
        return omega**2 / g
    y = omega**2 * depth / g  # = x*tanh(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(y > 0, y / (1.0 - np.exp(-(y**1.25))) ** 0.4, 0.0)
    for _ in range(50):
        t = np.tanh(x)
        f = x * t - y
        df = t + x * (1.0 - t * t)
        step = np.where(df > 0, f / np.where(df > 0, df, 1.0), 0.0)
        x = x - step
        if np.all(np.abs(step) <= 4e-16 * np.maximum(x, 1e-300)):
            break
    return x / depth


def _finite_array(field: str, values, unit: str, positive: bool = False) -> np.ndarray:
    """values as a float array, every entry finite and >= 0 (> 0 with ``positive``), else SceneError."""
    a = np.asarray(values, dtype=float)
    bad = ~np.isfinite(a) | ((a <= 0) if positive else (a < 0))
    if np.any(bad):
        allowed = "> 0" if positive else ">= 0"
        raise SceneError(field, f"{float(a[bad].ravel()[0])!r} {unit}; every value must be a finite number {allowed}")
    return a


def _check_depth(depth) -> float:
    """Water depth [m] as a float: > 0, inf for deep water; NaN or <= 0 raises SceneError."""
    if isinstance(depth, bool) or not isinstance(depth, (int, float, np.integer, np.floating)):
        raise SceneError("depth", f"expected a number, got {depth!r}")
    d = float(depth)
    if not d > 0:  # also catches NaN
        raise SceneError("depth", f"{d:g} m; water depth must be > 0 (or inf for deep water)")
    return d


def wavelength(period, depth=math.inf, g: float = GRAVITY):
    """Wave length [m] for a period [s]."""
    period = _finite_array("period", period, "s", positive=True)
    return 2 * np.pi / wavenumber(2 * np.pi / period, depth, g)


def group_velocity(omega, depth=math.inf, g: float = GRAVITY):
    """Group velocity Cg = d(omega)/dk [m/s] for omega > 0 (deep water: g/(2 omega))."""
    omega = _finite_array("omega", omega, "rad/s", positive=True)
    k = wavenumber(omega, depth, g)
    if not math.isfinite(depth):
        return 0.5 * omega / k
    kh = k * depth
    n = 0.5 * (1.0 + np.where(kh < 350, 2 * kh / np.sinh(np.minimum(2 * kh, 700)), 0.0))
    return n * omega / k


@dataclass(frozen=True)
class RegularWave:
    """Linear regular wave of height H [m] and period T [s] in water of depth h [m]."""

    height: float
    period: float
    depth: float = math.inf
    phase: float = 0.0
    g: float = GRAVITY

    def __post_init__(self):
        check_range("waves.height", self.height, 0.0)
        check_range("waves.period", self.period, 0.0, low_open=True)
        check_range("waves.phase", self.phase)
        _check_depth(self.depth)
        check_range("g", self.g, 0.0, low_open=True)
        if self.height > 0 and self.steepness > 1.0 / 7.0:
            raise SceneError(
                "waves.height",
                f"H/L = {self.steepness:.3f} exceeds the breaking limit 1/7 (H = {self.height:g} m, L = {self.length:.3f} m)",
            )

    @property
    def omega(self) -> float:
        return 2 * math.pi / self.period

    @property
    def k(self) -> float:
        return float(wavenumber(self.omega, self.depth, self.g))

    @property
    def length(self) -> float:
        return 2 * math.pi / self.k

    @property
    def steepness(self) -> float:
        return self.height / self.length

    @property
    def amplitude(self) -> complex:
        """Complex elevation amplitude at x = 0."""
        return 0.5 * self.height * np.exp(1j * self.phase)

    def _depth_factors(self, z):
        """cosh(k(z+h))/sinh(kh), sinh(k(z+h))/sinh(kh), cosh(k(z+h))/cosh(kh); deep: exp(kz)."""
        k, h = self.k, self.depth
        z = np.asarray(z, dtype=float)
        if not math.isfinite(h) or k * h > 20:
            e = np.exp(k * z)
            return e, e, e
        return (np.cosh(k * (z + h)) / np.sinh(k * h), np.sinh(k * (z + h)) / np.sinh(k * h),
                np.cosh(k * (z + h)) / np.cosh(k * h))

    def elevation(self, t, x=0.0):
        """Free-surface elevation eta(t, x) [m]."""
        return np.real(self.amplitude * np.exp(1j * (self.omega * np.asarray(t) - self.k * np.asarray(x))))

    def velocity(self, t, x=0.0, z=0.0):
        """Particle velocity (u, w) [m/s] at (x, z) below the surface."""
        ch, sh, _ = self._depth_factors(z)
        ph = self.amplitude * np.exp(1j * (self.omega * np.asarray(t) - self.k * np.asarray(x)))
        return np.real(self.omega * ch * ph), np.real(1j * self.omega * sh * ph)

    def pressure(self, t, x=0.0, z=0.0, rho: float = 1000.0):
        """Total pressure [Pa]: hydrostatic -rho*g*z plus the linear dynamic part."""
        _, _, cc = self._depth_factors(z)
        ph = self.amplitude * np.exp(1j * (self.omega * np.asarray(t) - self.k * np.asarray(x)))
        return -rho * self.g * np.asarray(z) + np.real(rho * self.g * cc * ph)


def pierson_moskowitz(omega, hs: float, tp: float):
    """Pierson-Moskowitz (Bretschneider) spectrum S(omega) [m^2 s/rad] for Hs [m], Tp [s]."""
    return jonswap(omega, hs, tp, gamma=1.0)


def jonswap(omega, hs: float, tp: float, gamma: float = 3.3):
    """JONSWAP spectrum S(omega) [m^2 s/rad], normalised so that 4*sqrt(m0) = Hs exactly.

    Shape: omega^-5 exp(-5/4 (wp/omega)^4) * gamma^exp(-(omega-wp)^2 / (2 sigma^2 wp^2)),
    sigma = 0.07 below the peak and 0.09 above (DNV-RP-C205).
    """
    check_range("waves.hs", hs, 0.0)
    check_range("waves.tp", tp, 0.0, low_open=True)
    check_range("waves.gamma", gamma, 1.0, 10.0)
    wp = 2 * math.pi / tp
    return hs**2 / 16.0 * _jonswap_shape(_finite_array("omega", omega, "rad/s"), wp, gamma) / _jonswap_m0(wp, gamma)


def _jonswap_shape(omega, wp, gamma):
    out = np.zeros_like(omega, dtype=float)
    pos = omega > 0
    w = omega[pos]
    sigma = np.where(w <= wp, 0.07, 0.09)
    peak = gamma ** np.exp(-((w - wp) ** 2) / (2 * sigma**2 * wp**2))
    out[pos] = w**-5.0 * np.exp(-1.25 * (wp / w) ** 4) * peak
    return out


def _jonswap_m0(wp, gamma):
    """Zeroth moment of the unnormalised shape, by quadrature in u = wp/omega."""
    from scipy.integrate import quad

    # substitute omega = wp/u: d(omega) = -wp/u^2 du, maps (0, inf) to (inf, 0)
    def f(u):
        return float(_jonswap_shape(np.array([wp / u]), wp, gamma)[0]) * wp / u**2

    pieces = [(1e-6, 0.5), (0.5, 0.9), (0.9, 1.1), (1.1, 3.0)]
    return sum(quad(f, a, b, limit=200, epsabs=0, epsrel=1e-12)[0] for a, b in pieces)


@dataclass(frozen=True)
class IrregularWave:
    """A sea state as a sum of regular components with seeded random phases.

    Components at omega_n = n*d_omega (n = 1..N) with d_omega = 2*pi/duration, so the
    record repeats after ``duration`` seconds; amplitudes a_n = sqrt(2*S(omega_n)*d_omega).
    """

    hs: float
    tp: float
    gamma: float = 3.3
    depth: float = math.inf
    duration: float = 600.0
    omega_max: float = 4.0 * 2 * math.pi / 1.0
    seed: int = 0
    g: float = GRAVITY

    def __post_init__(self):
        check_range("waves.hs", self.hs, 0.0)
        check_range("waves.tp", self.tp, 0.0, low_open=True)
        check_range("waves.gamma", self.gamma, 1.0, 10.0)
        check_range("waves.duration", self.duration, 0.0, low_open=True)
        check_range("waves.omega_max", self.omega_max, 0.0, low_open=True)
        check_range("waves.seed", self.seed, 0)
        _check_depth(self.depth)
        check_range("g", self.g, 0.0, low_open=True)

    @property
    def omega(self) -> np.ndarray:
        dw = 2 * math.pi / self.duration
        n = max(1, int(min(self.omega_max, 8 * 2 * math.pi / self.tp) / dw))
        return dw * np.arange(1, n + 1)

    @property
    def amplitudes(self) -> np.ndarray:
        """Complex elevation amplitudes at x = 0 (random phases from ``seed``)."""
        w = self.omega
        s = jonswap(w, self.hs, self.tp, self.gamma)
        phase = np.random.default_rng(self.seed).uniform(0, 2 * math.pi, len(w))
        return np.sqrt(2 * s * (w[1] - w[0] if len(w) > 1 else w[0])) * np.exp(1j * phase)

    def elevation(self, t, x=0.0):
        w = self.omega
        k = wavenumber(w, self.depth, self.g)
        t = np.asarray(t, dtype=float)
        return np.real(np.exp(1j * (np.multiply.outer(t, w) - k * x)) @ self.amplitudes)
