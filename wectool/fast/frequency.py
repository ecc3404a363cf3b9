"""Frequency-domain heave model: intrinsic impedance, responses, absorbed power, optimal control.

SI units, z up, complex amplitudes of exp(+i*omega*t) (docs/design.md). Heave only:

    Zi(w) = B(w) + b_f(w) + i*(w*(M + A(w)) - K_hs/w),      Zi * v = F_exc + F_pto

The PI PTO ``F_pto = k_pto*z + b_pto*v`` is the impedance Z_pto = -b_pto + i*k_pto/w on the
velocity (``PIController.impedance``), so the closed loop is ``(Zi + Z_pto) v = F_exc`` and the
mean absorbed power is ``P = -0.5*Re(F_pto*conj(v)) = -0.5*b_pto*|v|^2``. The PTO's
``max_force`` saturation is a time-domain effect: the Cummins solver applies it, this model
does not.

Hydrodynamic coefficients A(w), B(w), X(w) are interpolated from the HydroData with a cubic
spline (scipy ``CubicSpline``, not-a-knot) in omega, or linearly (``interpolation="linear"``);
no extrapolation: frequencies outside the data range raise SceneError, irregular spectra are
cut to the range and report the share of wave energy kept.

Viscous correction (``correction``): any object with attributes

    b_f   linear viscous damping [N s/m], a float or a callable of omega [rad/s]
    cd    quadratic drag coefficient [-] for F_drag = -0.5*rho*cd*area*|v|*v (0: none)
    area  projected area [m^2] (optional; default: the hull's waterplane area)

Quadratic drag is linearised into an amplitude-dependent equivalent damping: for a
monochromatic response the describing function b_eq = (8/(3*pi))*0.5*rho*cd*area*|v_hat|;
for a multisine or a sea state (Gaussian velocity) b_eq = sqrt(8/pi)*0.5*rho*cd*area*sigma_v.
The amplitude is the fixed point of |v| = |F|/|Z + b_eq(|v|)|, found by bisection (the map is
monotone, so the bracket always converges, unlike plain iteration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize

from wectool.domain.errors import SceneError
from wectool.domain.waves import IrregularWave, jonswap
from wectool.fast.coefficients import Correction, HeaveCoefficients

_DESCRIBING = 8.0 / (3.0 * math.pi)  # describing-function factor, monochromatic |v|*v


_GAUSSIAN = math.sqrt(8.0 / math.pi)  # stochastic linearisation factor, Gaussian |v|*v


@dataclass
class Response:
    """Steady-state response; arrays over ``omega`` (independent runs or superposed components).

    ``force`` is the excitation/applied force amplitude [N], ``z`` [m], ``v`` [m/s] and
    ``f_pto`` [N] are complex amplitudes, ``power`` the mean absorbed power [W] (summed over
    superposed components), ``b_eq`` the equivalent drag damping used [N s/m], ``stable`` the
    closed-loop verdict (False: z, v, f_pto and power are NaN, no steady state exists).
    """

    omega: np.ndarray
    force: np.ndarray
    z: np.ndarray
    v: np.ndarray
    f_pto: np.ndarray
    power: np.ndarray | float
    b_eq: np.ndarray | float
    stable: bool = True
    energy_fraction: float = 1.0  # share of the sea state's m0 inside the hydro band

    @property
    def a(self):
        return 1j * self.omega * self.v

    def unstable(self) -> "Response":
        nan = np.full(np.shape(self.z), np.nan + 1j * np.nan)
        return Response(self.omega, self.force, nan, nan, nan, np.full(np.shape(self.power), np.nan),
                        self.b_eq, False, self.energy_fraction)


class FrequencyModel:
    """Linear heave model of ``device`` with ``hydro`` coefficients, optional PI ``pto``."""

    def __init__(self, device, hydro, pto=None, correction=None, interpolation: str = "cubic"):
        self.device = device
        self.hydro = hydro
        self.pto = pto
        self.coeffs = HeaveCoefficients(hydro, interpolation)
        self.mass = float(device.mass)
        self.stiffness = self.coeffs.stiffness
        corr = correction if correction is not None else Correction()
        self.correction = corr
        self._b_f = getattr(corr, "b_f", 0.0) or 0.0
        cd = float(getattr(corr, "cd", 0.0) or 0.0)
        area = getattr(corr, "area", None)
        area = device.hydrostatics().waterplane_area if area is None else float(area)
        self.drag = 0.5 * device.rho * cd * area  # F_drag = -drag*|v|*v [kg/m]
        self._radiation = None

    # --- impedance -----------------------------------------------------------------------
    def b_f(self, omega):
        """Linear viscous damping [N s/m] at omega."""
        w = np.asarray(omega, dtype=float)
        return np.asarray(self._b_f(w), float) if callable(self._b_f) else np.full(w.shape, float(self._b_f))

    def impedance(self, omega, include_pto: bool = False, pto=None):
        """Intrinsic impedance Zi(w) [N s/m] (linear parts; drag enters as b_eq in responses)."""
        w = self.coeffs.check_band(omega)
        zi = (self.coeffs.damping(w) + self.b_f(w)
              + 1j * (w * (self.mass + self.coeffs.added_mass(w)) - self.stiffness / w))
        pto = pto if pto is not None else (self.pto if include_pto else None)
        return zi + pto.impedance(w) if pto is not None else zi

    def resonance(self, include_pto: bool = False) -> float:
        """Resonance frequency [rad/s]: the first zero crossing of Im Zi (of Zi + Z_pto)."""
        lo, hi = self.coeffs.band
        w = np.linspace(lo, hi, 2001)
        im = self.impedance(w, include_pto).imag
        idx = np.nonzero(np.diff(np.sign(im)) != 0)[0]
        if len(idx) == 0:
            raise SceneError("hydro.omega", f"Im(Zi) does not change sign over [{lo:.3g}, {hi:.3g}] rad/s")
        i = idx[0]
        return float(brentq(lambda x: float(self.impedance(x, include_pto).imag), w[i], w[i + 1], xtol=1e-12))

    # --- responses -----------------------------------------------------------------------
    def _solve(self, omega, force, pto, spectral: bool) -> Response:
        """(Zi + Z_pto + b_eq) v = F with b_eq the drag linearisation at the response."""
        pto = pto if pto is not None else self.pto
        if pto is not None and not self.is_stable(pto):
            z0 = np.zeros(np.shape(force), complex)
            return Response(omega, force, z0, z0, z0, np.zeros(() if spectral else np.shape(force)), 0.0).unstable()
        z_tot = self.impedance(omega, pto=pto)
        fabs = np.abs(force)
        if self.drag == 0.0:
            b_eq = np.zeros(np.shape(force)) if not spectral else 0.0
        elif spectral:
            def excess(sigma):  # sigma - sigma_v(b_eq(sigma)); increasing in sigma
                beq = _GAUSSIAN * self.drag * sigma
                return sigma - math.sqrt(0.5 * np.sum(np.abs(force / (z_tot + beq)) ** 2))
            top = math.sqrt(0.5 * np.sum(np.abs(force / z_tot) ** 2))
            b_eq = _GAUSSIAN * self.drag * (brentq(excess, 0.0, top, xtol=1e-14) if top > 0 else 0.0)
        else:
            c = _DESCRIBING * self.drag
            zabs = np.abs(z_tot)
            top = (zabs + np.sqrt(zabs**2 + 4 * c * fabs)) / (2 * c)  # x|Z + cx| >= x(cx - |Z|) >= |F|
            lo, hi = np.zeros_like(top), top
            for _ in range(100):  # bisection on x*|Z + c*x| = |F| (monotone for Re Z >= 0)
                mid = 0.5 * (lo + hi)
                over = mid * np.abs(z_tot + c * mid) > fabs
                hi, lo = np.where(over, mid, hi), np.where(over, lo, mid)
            b_eq = c * 0.5 * (lo + hi)
        v = force / (z_tot + b_eq)
        z = v / (1j * omega)
        if pto is None:
            f_pto = np.zeros_like(v)
        else:
            f_pto = -pto.impedance(omega) * v
        p = -0.5 * np.real(f_pto * np.conj(v))
        power = float(np.sum(p)) if spectral else p
        return Response(omega, force, z, v, f_pto, power, b_eq)

    def response_to_force(self, amplitude, omega, pto=None) -> Response:
        """Steady response to a monochromatic force ``amplitude`` [N, complex] at ``omega``.

        Arrays broadcast and are independent runs (one per element).
        """
        amp, w = np.broadcast_arrays(np.asarray(amplitude, complex), np.asarray(omega, float))
        return self._solve(w, amp, pto, spectral=False)

    def response_to_wave(self, height, period, pto=None, phase: float = 0.0) -> Response:
        """Steady response to regular waves of height H [m] and period T [s] (crest at x = 0)."""
        h, t = np.broadcast_arrays(np.asarray(height, float), np.asarray(period, float))
        w = 2 * np.pi / t
        f = self.coeffs.excitation(w) * 0.5 * h * np.exp(1j * phase)
        return self._solve(w, f, pto, spectral=False)

    def response_to_multisine(self, signal, pto=None) -> Response:
        """Superposed response to a prescribed force with ``spectrum()`` (e.g. MultisineForce)."""
        w, amp = signal.spectrum()
        return self._solve(w, amp, pto, spectral=True)

    def sea_components(self, wave):
        """(omega, complex excitation amplitudes [N], energy fraction) of an IrregularWave."""
        w, a = wave.omega, wave.amplitudes
        lo, hi = self.coeffs.band
        keep = (w >= lo) & (w <= hi)
        m0 = np.sum(np.abs(a) ** 2)
        frac = float(np.sum(np.abs(a[keep]) ** 2) / m0) if m0 > 0 else 1.0
        return w[keep], self.coeffs.excitation(w[keep]) * a[keep], frac

    def response_to_sea(self, wave: IrregularWave, pto=None) -> Response:
        """Superposed response to the components of an IrregularWave cut to the hydro band."""
        w, f, frac = self.sea_components(wave)
        res = self._solve(w, f, pto, spectral=True)
        res.energy_fraction = frac
        return res

    def spectral_excitation(self, hs: float, tp: float, gamma: float = 3.3, n: int = 200):
        """(omega, |X|^2 S(omega) d_omega) on n points over the hydro band: the sea state's
        excitation weights, so that mean power = sum(-b*w2f/|Z|^2) for a PI law."""
        lo, hi = self.coeffs.band
        w = np.linspace(lo, hi, n)
        dw = np.gradient(w)
        return w, np.abs(self.coeffs.excitation(w)) ** 2 * jonswap(w, hs, tp, gamma) * dw

    # --- stability -----------------------------------------------------------------------
    @property
    def radiation(self):
        """The fitted radiation state-space model (wectool.fast.radiation.fit_radiation), cached."""
        if self._radiation is None:
            from wectool.fast.radiation import fit_radiation

            self._radiation = fit_radiation(self.hydro)
        return self._radiation

    def b_f_min(self) -> float:
        """Smallest linear viscous damping over the band: the conservative LTI value."""
        return float(np.min(self.b_f(np.linspace(*self.coeffs.band, 200))))

    def closed_loop(self, pto=None):
        """The heave + radiation + PI loop as a python-control StateSpace (input F, out z, v)."""
        from wectool.fast.closed_loop import closed_loop_system

        pto = pto if pto is not None else self.pto
        k, b = (pto.k_pto, pto.b_pto) if pto is not None else (0.0, 0.0)
        return closed_loop_system(self.mass + self.radiation.a_inf, self.stiffness, self.b_f_min(),
                                  self.radiation, k, b)

    def poles(self, pto=None) -> np.ndarray:
        return np.asarray(self.closed_loop(pto).poles())

    def is_stable(self, pto=None) -> bool:
        """Closed-loop verdict. Net stiffness K_hs - k > 0 and net damping b_f - b >= 0 is
        stable by passivity (radiation is passive); otherwise decided by the poles."""
        pto = pto if pto is not None else self.pto
        if pto is None:
            return True
        if pto.k_pto < self.stiffness and pto.b_pto <= self.b_f_min():
            return True
        return bool(np.all(self.poles(pto).real < 0))

    # --- optimal control -----------------------------------------------------------------
    def optimal_gains(self, height: float, period: float):
        """Best PI gains (k_pto, b_pto) and power [W] for a regular wave.

        Without drag this is the complex-conjugate optimum k = K_hs - w^2 (M + A),
        b = -(B + b_f), P = |F|^2/(8(B + b_f)). With drag (c = (8/(3 pi))*0.5 rho cd area),
        the reactance is still cancelled and P = 0.5*(F x - R x^2 - c x^3) is maximised over
        the velocity amplitude x: 3c x^2 + 2R x - |F| = 0, b = -(|F|/x - R - c x).
        """
        w = 2 * np.pi / float(period)
        zi = complex(self.impedance(w))
        f = abs(complex(self.coeffs.excitation(w))) * 0.5 * float(height)
        r = zi.real
        k = -w * zi.imag
        c = _DESCRIBING * self.drag
        if c == 0.0:
            x = f / (2 * r)
        else:
            x = (-2 * r + math.sqrt(4 * r * r + 12 * c * f)) / (6 * c)
        beta = f / x - r - c * x if x > 0 else r
        return k, -beta, 0.5 * beta * x * x

    def sea_power(self, k_pto: float, b_pto: float, hs: float, tp: float, gamma: float = 3.3,
                  n: int = 200) -> float:
        """Mean absorbed power [W] of the PI law in a JONSWAP sea state (NaN if unstable)."""
        from wectool.domain.control.laws import PIController

        pto = PIController(float(k_pto), float(b_pto))
        if not self.is_stable(pto):
            return math.nan
        w, w2f = self.spectral_excitation(hs, tp, gamma, n)
        f = np.sqrt(2 * w2f)  # component force amplitudes
        return float(self._solve(w, f.astype(complex), pto, spectral=True).power)

    def optimal_gains_sea(self, hs: float, tp: float, gamma: float = 3.3, n: int = 200):
        """Best PI gains (k_pto, b_pto) and power [W] in a sea state, by Nelder-Mead from the
        complex-conjugate gains at the peak period; unstable pairs count as no power."""
        k0, b0, _ = self.optimal_gains(1.0, tp)
        scale = np.array([max(abs(k0), 1e3), max(abs(b0), 1e2)])

        def neg(x):
            p = self.sea_power(*(x * scale), hs, tp, gamma, n)
            return 1e30 if not math.isfinite(p) else -p

        opt = minimize(neg, np.array([k0, b0]) / scale, method="Nelder-Mead", options={"xatol": 1e-6, "fatol": 1e-9})
        k, b = opt.x * scale
        return float(k), float(b), -float(opt.fun)

    def power_matrix(self, hs, tp, gamma: float = 3.3, optimise: bool = False, pto=None):
        """Mean absorbed power [W] over (Hs, Tp), shape (len(hs), len(tp)).

        With ``optimise`` the PI gains are re-optimised per cell (returned as k, b arrays);
        otherwise the model's (or the given) PI law is used throughout.
        """
        hs, tp = np.atleast_1d(np.asarray(hs, float)), np.atleast_1d(np.asarray(tp, float))
        power = np.full((len(hs), len(tp)), np.nan)
        kk, bb = np.full_like(power, np.nan), np.full_like(power, np.nan)
        pto = pto if pto is not None else self.pto
        if not optimise and pto is None:
            raise SceneError("pto", "a power matrix needs a PI law (pto) or optimise=True")
        for i, h in enumerate(hs):
            for j, t in enumerate(tp):
                if optimise and self.drag == 0.0 and i > 0 and hs[0] > 0:  # linear: gains fixed, P ~ Hs^2
                    kk[i, j], bb[i, j], power[i, j] = kk[0, j], bb[0, j], power[0, j] * (h / hs[0]) ** 2
                elif optimise:
                    kk[i, j], bb[i, j], power[i, j] = self.optimal_gains_sea(h, t, gamma)
                else:
                    kk[i, j], bb[i, j] = pto.k_pto, pto.b_pto
                    power[i, j] = self.sea_power(pto.k_pto, pto.b_pto, h, t, gamma)
        return PowerMatrix(hs, tp, power, kk, bb, gamma)


@dataclass
class PowerMatrix:
    """Mean absorbed power [W] over significant wave height [m] x peak period [s]."""

    hs: np.ndarray
    tp: np.ndarray
    power: np.ndarray
    k_pto: np.ndarray
    b_pto: np.ndarray
    gamma: float

    def save(self, path):
        from wectool.domain.atomicio import atomic_h5

        with atomic_h5(path) as f:
            for name in ("hs", "tp", "power", "k_pto", "b_pto"):
                f[name] = getattr(self, name)
            f.attrs["gamma"] = self.gamma
            f.attrs["units"] = "hs [m], tp [s], power [W], k_pto [N/m], b_pto [N s/m]"
        return path
