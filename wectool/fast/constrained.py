"""Constrained optimal control of the heave model by harmonic balance (pseudo-spectral).

Over one repeat period T (a regular wave's period, an IrregularWave's ``duration``) the
motion is z(t) = Re sum_n Z_n exp(i w_n t), w_n = n 2 pi / T, on the harmonics n inside the
hydro band. The linear model is exact at every harmonic,

    Zi(w_n) V_n = F_exc,n + F_pto,n,      V_n = i w_n Z_n,      P = -<F_pto v> = -0.5 sum Re(F_pto,n conj V_n)

so the best unstructured PTO force is a concave quadratic programme in the V_n: P maximised
(scipy SLSQP) under |F_pto(t_j)| <= f_max [N] and |z(t_j)| <= z_max [m] at collocation
points t_j evenly over T. Unlimited, it is complex-conjugate control, P = sum |F_n|^2/(8 Re Zi_n).
The saturated PI law F = sat(k_pto z + b_pto v, f_max) is solved the same way: the residual
Zi V - F_exc - DFT[sat(u(t_j))] = 0 on the harmonics (semi-smooth Newton, scipy hybr as the
fallback), the truncation to a finite set of harmonics being its only approximation; its
switching needs harmonics above the hydro band, where Zi comes from the radiation fit (the
Cummins model's own). Its gains are optimised by Nelder-Mead with an exact penalty on the
stroke. Quadratic drag is not part of either.
``cummins_power`` runs the Cummins model with the same force law (saturated PI in closed
loop, or the optimal force prescribed) and returns the time-domain mean power.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize, root

from wectool.domain.control.laws import PIController
from wectool.domain.errors import InstabilityError, SceneError, check_range
from wectool.domain.forces import Force, saturate
from wectool.domain.waves import IrregularWave, RegularWave

_PI_HARMONICS = 25  # a regular wave's harmonics for the saturated PI law


@dataclass
class ControlOptimum:
    """A periodic PTO force law and the motion it gives, over ``period`` [s].

    ``omega`` [rad/s] are the harmonics; ``f_exc``, ``z``, ``v``, ``f_pto`` their complex
    amplitudes [N, m, m/s, N] (for the PI law f_pto is the saturated force's projection on
    them); ``power`` the mean absorbed power [W], ``power_unlimited`` the unconstrained
    unstructured optimum sum |F_exc|^2/(8 Re Zi); ``t`` the collocation times [s] where the
    limits hold; ``k_pto``, ``b_pto`` the PI gains and ``stable`` the verdict of the loop
    without the force limit (None for the unstructured force); ``energy_fraction`` the share
    of the wave's excitation energy on the harmonics kept; ``n_fitted`` the harmonics above
    the hydro band, where Zi comes from the radiation fit.
    """

    law: str
    period: float
    omega: np.ndarray
    f_exc: np.ndarray
    z: np.ndarray
    v: np.ndarray
    f_pto: np.ndarray
    power: float
    power_unlimited: float
    f_max: float | None
    z_max: float | None
    t: np.ndarray
    k_pto: float | None = None
    b_pto: float | None = None
    stable: bool | None = None
    energy_fraction: float = 1.0
    iterations: int = 0
    seconds: float = 0.0
    n_fitted: int = 0

    @property
    def saturated_fraction(self) -> float:
        """Share of the period with the PTO force at its limit (near 1: the law is bang-bang)."""
        if self.f_max is None:
            return 0.0
        return float(np.mean(np.abs(self.force(self._fine())) >= self.f_max * (1 - 1e-9)))

    def position(self, t):
        """z(t) [m]."""
        return _synth(self.omega, self.z, t)

    def velocity(self, t):
        """v(t) [m/s]."""
        return _synth(self.omega, self.v, t)

    def force(self, t):
        """F_pto(t) [N]: the harmonic sum, or the saturated PI law of z(t), v(t)."""
        if self.law == "PI":
            return saturate(self.k_pto * self.position(t) + self.b_pto * self.velocity(t), self.f_max)
        return _synth(self.omega, self.f_pto, t)

    def _fine(self):
        return np.linspace(0.0, self.period, 16 * len(self.t), endpoint=False)

    @property
    def peak_force(self) -> float:
        """max |F_pto| [N] on a grid 16 times finer than the collocation points."""
        return float(np.max(np.abs(self.force(self._fine()))))

    @property
    def peak_stroke(self) -> float:
        """max |z| [m] on a grid 16 times finer than the collocation points."""
        return float(np.max(np.abs(self.position(self._fine()))))


@dataclass(frozen=True)
class HarmonicForce(Force):
    """A prescribed periodic force F(t) = Re sum amplitudes_n exp(i omega_n t) [N]."""

    omega: np.ndarray
    amplitudes: np.ndarray

    def force(self, t, z=0.0, v=0.0):
        return _synth(self.omega, self.amplitudes, t)

    def spectrum(self):
        return np.asarray(self.omega, float), np.asarray(self.amplitudes, complex)

    def describe(self) -> dict:
        return {"signal": "harmonic sum", "components": len(self.omega)}


def _synth(omega, amp, t):
    t = np.asarray(t, float)
    return np.real(np.exp(1j * np.multiply.outer(t, omega)) @ np.asarray(amp, complex))


@dataclass
class _Grid:
    """Harmonics, excitation, impedance and collocation of one problem."""

    period: float
    omega: np.ndarray
    f_exc: np.ndarray
    zi: np.ndarray
    t: np.ndarray
    e: np.ndarray  # exp(i w_n t_j), (n_t, N)
    energy_fraction: float
    n_fitted: int = 0  # harmonics above the hydro band (Zi from the radiation fit)

    @property
    def power_unlimited(self) -> float:
        return float(np.sum(np.abs(self.f_exc) ** 2 / (8.0 * self.zi.real)))


def _grid(model, wave, n_harmonics, oversample, fitted: bool = False) -> _Grid:
    """The harmonic-balance grid of ``wave`` for ``model`` (a FrequencyModel). With ``fitted``
    the harmonics may pass the hydro band, where the radiation fit gives Zi (the saturated
    PI law's switching needs them; the Cummins model integrates the same fit)."""
    if getattr(model, "drag", 0.0) != 0.0:
        raise SceneError("correction.cd", "quadratic drag is not part of the harmonic-balance optimum; "
                         "use a linear b_f correction")
    oversample = int(check_range("oversample", oversample, 1))
    if n_harmonics is not None:
        n_harmonics = int(check_range("n_harmonics", n_harmonics, 1))
    lo, hi = model.coeffs.band
    if isinstance(wave, RegularWave):
        period, dw = wave.period, wave.omega
        if n_harmonics is None:
            n_harmonics = _PI_HARMONICS if fitted else max(1, min(10, math.floor(hi / dw * (1 + 1e-12))))
        index = np.arange(1, n_harmonics + 1)
        components, amplitudes = np.array([dw]), np.array([wave.amplitude])
    elif isinstance(wave, IrregularWave):
        period = wave.duration
        dw = 2 * math.pi / period
        top = hi if n_harmonics is None else (n_harmonics * dw if fitted else min(hi, n_harmonics * dw))
        index = np.arange(max(1, math.ceil(lo / dw * (1 - 1e-12))), math.floor(top / dw * (1 + 1e-12)) + 1)
        if len(index) == 0:
            raise SceneError("waves.duration", f"{period:g} s leaves no harmonic of 2 pi/duration in the hydro "
                             f"band [{lo:.4g}, {hi:.4g}] rad/s")
        components, amplitudes = wave.omega, wave.amplitudes
    else:
        raise SceneError("waves", f"unsupported wave object {type(wave).__name__}; a RegularWave or IrregularWave")
    omega = index * dw
    inside = omega <= hi * (1 + 1e-12)
    if not fitted:
        model.coeffs.check_band(omega)  # SceneError past the band
    wn = np.rint(components / dw).astype(int)
    on = np.isin(wn, index[inside])
    where = np.searchsorted(index, wn[on])
    f_exc = np.zeros(len(index), complex)
    f_exc[where] = model.coeffs.excitation(omega[where]) * amplitudes[on]
    m0 = np.sum(np.abs(amplitudes) ** 2)
    kept = float(np.sum(np.abs(amplitudes[on]) ** 2) / m0) if m0 > 0 else 1.0
    if kept < 0.99:
        warnings.warn(f"only {100 * kept:.1f} % of the sea state's energy lies on the harmonics kept "
                      f"[{omega[0]:.3g}, {omega[inside][-1]:.3g}] rad/s", stacklevel=3)
    zi = np.zeros(len(omega), complex)
    zi[inside] = model.impedance(omega[inside])
    if not np.all(inside):
        out, rad = omega[~inside], model.radiation
        zi[~inside] = (rad.transfer(out) + model.b_f(out)
                       + 1j * (out * (model.mass + rad.a_inf) - model.stiffness / out))
    if np.any(zi.real <= 0):
        bad = np.flatnonzero(zi.real <= 0)[0]
        raise SceneError("hydro.radiation_damping", f"Re Zi = {zi.real[bad]:.4g} N s/m <= 0 at {omega[bad]:.4g} "
                         "rad/s: the optimum would be unbounded; restrict n_harmonics or fix the BEM band")
    n_t = max(64, oversample * (2 * int(index[-1]) + 1))
    t = np.arange(n_t) * (period / n_t)
    e = np.exp(1j * np.multiply.outer(t, omega))
    return _Grid(period, omega, f_exc, zi, t, e, kept, int(np.count_nonzero(~inside)))


def _limits(f_max, z_max):
    """The force [N] and stroke [m] limits, each None or > 0."""
    return (None if f_max is None else check_range("f_max", f_max, 0.0, low_open=True),
            None if z_max is None else check_range("z_max", z_max, 0.0, low_open=True))


def _real(m):
    """Real map of a complex matrix acting on (Re x, Im x): Re(m x) = [Re m, -Im m] (Re x, Im x)."""
    return np.hstack([m.real, -m.imag])


def optimal_force(model, wave, f_max: float | None = None, z_max: float | None = None,
                  n_harmonics: int | None = None, oversample: int = 4) -> ControlOptimum:
    """Best unstructured PTO force of ``model`` (FrequencyModel) in ``wave`` under
    |F_pto| <= f_max [N] and |z| <= z_max [m] at the collocation points.

    Harmonics: 1..n_harmonics of a regular wave (default: up to 10 inside the hydro band),
    every multiple of 2 pi/duration inside the band for an IrregularWave; collocation points:
    ``oversample`` (2 n_top + 1), n_top the highest harmonic index, and at least 64. Both
    limits together can be infeasible (holding the float needs force): SceneError with the
    smallest common relaxation that would make them feasible.
    """
    start = time.perf_counter()
    g = _grid(model, wave, n_harmonics, oversample)
    f_max, z_max = _limits(f_max, z_max)
    p_ref = g.power_unlimited
    if p_ref == 0.0:
        zero = np.zeros(len(g.omega), complex)
        return ControlOptimum("unstructured", g.period, g.omega, g.f_exc, zero, zero, zero, 0.0, 0.0,
                              f_max, z_max, g.t, energy_fraction=g.energy_fraction)
    # V_n = c_n u_n with c_n = sqrt(P_ref / Re Zi_n): the objective -P/P_ref has the unit Hessian
    c = np.sqrt(p_ref / g.zi.real)
    lin = np.concatenate([g.f_exc.real, g.f_exc.imag]) * np.concatenate([c, c]) / (2 * p_ref)
    n = len(g.omega)

    def objective(u):
        return 0.5 * u @ u - lin @ u, u - lin

    cons = []
    fe = np.real(g.e @ g.f_exc)
    if f_max is not None:
        af = _real(g.e * (g.zi * c)) / f_max  # F_pto(t_j)/f_max = af u - fe/f_max
        cons += [{"type": "ineq", "fun": lambda u: 1.0 - (af @ u - fe / f_max), "jac": lambda u: -af},
                 {"type": "ineq", "fun": lambda u: 1.0 + (af @ u - fe / f_max), "jac": lambda u: af}]
    if z_max is not None:
        az = _real(g.e * (c / (1j * g.omega))) / z_max
        cons += [{"type": "ineq", "fun": lambda u: 1.0 - az @ u, "jac": lambda u: -az},
                 {"type": "ineq", "fun": lambda u: 1.0 + az @ u, "jac": lambda u: az}]
    if f_max is not None and z_max is not None:
        _check_feasible(af, fe / f_max, az)
    if cons:
        res = minimize(objective, lin.copy(), jac=True, method="SLSQP", constraints=cons,
                       options={"maxiter": 500, "ftol": 1e-12})
        if not res.success:
            raise InstabilityError("no optimum", f"SLSQP stopped: {res.message}",
                                   "the force and stroke limits may be incompatible with the wave "
                                   "(holding the float still needs the full excitation force)")
        u, its = res.x, int(res.nit)
    else:
        u, its = lin, 0
    v = c * (u[:n] + 1j * u[n:])
    f_pto = g.zi * v - g.f_exc
    power = float(-0.5 * np.sum(np.real(f_pto * np.conj(v))))
    return ControlOptimum("unstructured", g.period, g.omega, g.f_exc, v / (1j * g.omega), v, f_pto, power, p_ref,
                          f_max, z_max, g.t, energy_fraction=g.energy_fraction, iterations=its,
                          seconds=time.perf_counter() - start)


def _check_feasible(af, fe, az):
    """SceneError unless some u has |af u - fe| <= 1 and |az u| <= 1 (a linear programme in
    (u, s): the smallest common relaxation 1 + s of both limits)."""
    from scipy.optimize import linprog

    n_t, m = af.shape
    one = -np.ones((n_t, 1))
    a_ub = np.vstack([np.hstack([af, one]), np.hstack([-af, one]), np.hstack([az, one]), np.hstack([-az, one])])
    b_ub = np.concatenate([1 + fe, 1 - fe, np.ones(2 * n_t)])
    cost = np.zeros(m + 1)
    cost[-1] = 1.0
    lp = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=[(None, None)] * m + [(-1.0, None)], method="highs")
    if lp.status == 0 and lp.x[-1] > 1e-9:
        raise SceneError("f_max, z_max", f"no PTO force meets both limits in this wave: they would have to be "
                         f"{100 * lp.x[-1]:.1f} % larger together")


def _solve_pi(g: _Grid, k_pto, b_pto, f_max):
    """Harmonic balance of the saturated PI law: (Z amplitudes, saturated force projection,
    iterations); raises InstabilityError when no periodic solution is found."""
    n, n_t = len(g.omega), len(g.t)
    gain = k_pto + 1j * b_pto * g.omega  # u = Re sum gain_n Z_n e^{i w_n t}
    lin = 1j * g.omega * g.zi  # Zi V = Zi i w Z

    def linear(gamma):
        return g.f_exc / (lin - gamma * gain)

    if f_max is None:
        z = linear(1.0)
        return z, gain * z, 0
    if not np.any(g.f_exc):
        return np.zeros(n, complex), np.zeros(n, complex), 0

    def equivalent_gain(gamma):  # least-squares gain of the saturation on the linear response
        u = np.real(g.e @ (gain * linear(gamma)))
        uu = float(u @ u)
        return float(u @ saturate(u, f_max)) / uu if uu > 0 else 1.0

    gamma = 1.0 if equivalent_gain(1.0) >= 1.0 - 1e-12 else brentq(lambda x: x - equivalent_gain(x), 1e-9, 1.0)
    z0 = linear(gamma)
    zs = max(float(np.max(np.abs(z0))), 1e-12)
    fs = max(float(np.max(np.abs(g.f_exc))), f_max)
    eu = _real(g.e * gain) * zs  # u(t_j) = eu x
    proj = (2.0 / n_t) * np.conj(g.e).T  # S_n = proj s
    pr = np.vstack([proj.real, proj.imag])
    lr = np.block([[np.diag(lin.real), -np.diag(lin.imag)], [np.diag(lin.imag), np.diag(lin.real)]]) * zs
    xe = np.concatenate([g.f_exc.real, g.f_exc.imag])

    def residual(x):
        return (lr @ x - xe - pr @ saturate(eu @ x, f_max)) / fs

    def jacobian(x):
        return (lr - pr @ (eu * (np.abs(eu @ x) < f_max)[:, None])) / fs

    # semi-smooth Newton (the law is piecewise linear) with backtracking, hybr as the fallback
    x = np.concatenate([z0.real, z0.imag]) / zs
    r = residual(x)
    its = 0
    while its < 60 and np.max(np.abs(r)) > 1e-12:
        its += 1
        try:
            step = np.linalg.solve(jacobian(x), r)
        except np.linalg.LinAlgError:
            break
        lam = 1.0
        while lam > 1e-4:
            trial = residual(x - lam * step)
            if np.linalg.norm(trial) < (1 - 1e-4 * lam) * np.linalg.norm(r):
                break
            lam *= 0.5
        else:
            break
        x, r = x - lam * step, trial
    if not np.max(np.abs(r)) <= 1e-9:
        sol = root(residual, x, jac=jacobian, method="hybr", options={"xtol": 1e-12})
        x, r, its = sol.x, sol.fun, its + int(sol.nfev)
        if not np.max(np.abs(r)) <= 1e-9:  # judged by the residual: hybr's step test is stricter
            raise InstabilityError("no periodic solution", f"harmonic balance of the saturated PI law "
                                   f"(k_pto = {k_pto:.6g}, b_pto = {b_pto:.6g}) did not converge: {sol.message}")
    z = zs * (x[:n] + 1j * x[n:])
    return z, proj @ saturate(np.real(g.e @ (gain * z)), f_max), its


def saturated_pi(model, wave, k_pto: float, b_pto: float, f_max: float | None = None,
                 n_harmonics: int | None = None, oversample: int = 4) -> ControlOptimum:
    """Periodic response of ``model`` in ``wave`` with the PI law F = sat(k_pto z + b_pto v,
    f_max) by harmonic balance; ``stable`` is the verdict of the loop without the limit.

    Harmonics: 1..n_harmonics (default 25) of a regular wave, those of an IrregularWave in the
    hydro band (up to n_harmonics 2 pi/duration when given); above the band Zi is the
    radiation fit's. A saturated loop can have several periodic solutions: this is the one
    reached from the describing-function estimate (``cummins_power`` tells which one the
    time domain reaches from rest).
    """
    start = time.perf_counter()
    g = _grid(model, wave, n_harmonics, oversample, fitted=True)
    k_pto, b_pto = check_range("k_pto", k_pto), check_range("b_pto", b_pto)
    f_max, _ = _limits(f_max, None)
    stable = model.is_stable(PIController(k_pto, b_pto))
    if f_max is None and not stable:
        raise InstabilityError("unstable loop", f"the PI law k_pto = {k_pto:.6g} N/m, b_pto = {b_pto:.6g} N s/m "
                               "without a force limit has no steady state")
    if not stable:
        _warn_unstable("the PI gains", k_pto, b_pto)
    return _pi_result(g, k_pto, b_pto, f_max, None, stable, start)


def _warn_unstable(what, k, b):
    warnings.warn(f"{what} k_pto = {k:.6g} N/m, b_pto = {b:.6g} N s/m make the loop without the force "
                  "limit unstable: the motion stays bounded only while the PTO saturates "
                  "(optimal_pi(..., stable_only=True) gives the best gains whose loop is stable)", stacklevel=3)


def _pi_result(g, k_pto, b_pto, f_max, z_max, stable, start):
    z, f_pto, its = _solve_pi(g, k_pto, b_pto, f_max)
    v = 1j * g.omega * z
    power = float(-0.5 * np.sum(np.real(f_pto * np.conj(v))))
    return ControlOptimum("PI", g.period, g.omega, g.f_exc, z, v, f_pto, power, g.power_unlimited, f_max, z_max,
                          g.t, k_pto, b_pto, stable, g.energy_fraction, its, time.perf_counter() - start,
                          g.n_fitted)


def optimal_pi(model, wave, f_max: float | None = None, z_max: float | None = None,
               n_harmonics: int | None = None, oversample: int = 4, stable_only: bool = False) -> ControlOptimum:
    """Best PI gains (k_pto, b_pto) of the saturated law F = sat(k z + b v, f_max) in ``wave``
    with |z(t_j)| <= z_max, by Nelder-Mead on the harmonic-balance power from the unlimited
    complex-conjugate gains and from a deeply saturated start. Under a tight force limit the
    power still rises slowly with the gains' size at a fixed ratio k/b (towards a bang-bang
    law), and the search stops where that rise is below 1e-8 of the unlimited power. Warns when
    the gains make the loop without the limit unstable (``stable`` False); ``stable_only``
    searches only gains whose loop is stable without the limit."""
    start = time.perf_counter()
    g = _grid(model, wave, n_harmonics, oversample, fitted=True)
    f_max, z_max = _limits(f_max, z_max)
    p_ref = g.power_unlimited
    if p_ref == 0.0:
        raise SceneError("waves", "the wave excites no harmonic: there is no power to optimise")
    w_peak = g.omega[np.argmax(np.abs(g.f_exc))]
    zp = complex(model.impedance(w_peak))
    # gains as (r, s): b = -Re Zi exp(s), k = r w_peak |b|; the complex-conjugate gains at
    # the dominant harmonic are s = 0, r = -Im Zi/Re Zi; deep saturation leaves only r
    b0 = zp.real

    def gains(x):
        b = b0 * math.exp(min(float(x[1]), 50.0))
        return float(x[0]) * w_peak * b, -b

    e_z = g.e / (1j * g.omega)
    evaluations = [0]

    def neg(x):
        evaluations[0] += 1
        k, b = gains(x)
        if (f_max is None or stable_only) and not model.is_stable(PIController(k, b)):
            return 1e3
        try:
            z, f_pto, _ = _solve_pi(g, k, b, f_max)
        except InstabilityError:
            return 1e3
        v = 1j * g.omega * z
        p = -0.5 * float(np.sum(np.real(f_pto * np.conj(v)))) / p_ref
        if z_max is not None:  # exact penalty: its weight exceeds the stroke's multiplier
            p -= 100.0 * max(0.0, float(np.max(np.abs(np.real(e_z @ v)))) / z_max - 1.0)
        return -p

    r0 = -zp.imag / zp.real
    starts = [np.array([r0, 0.0])]
    if f_max is not None or z_max is not None:
        starts.append(np.array([0.5, 3.0]))
    best = None
    for x0 in starts:
        res = minimize(neg, x0, method="Nelder-Mead", options={"xatol": 1e-5, "fatol": 1e-8, "maxiter": 2000})
        if best is None or res.fun < best.fun:
            best = res
    if best.fun >= 0.0:
        raise InstabilityError("no optimum", "no PI gains absorb power within the limits")
    k, b = gains(best.x)
    stable = model.is_stable(PIController(k, b))
    if not stable:
        _warn_unstable("the best saturated PI gains", k, b)
    out = _pi_result(g, k, b, f_max, z_max, stable, start)
    out.iterations = evaluations[0]
    out.seconds = time.perf_counter() - start
    return out


def cummins_power(model, wave, optimum: ControlOptimum, settle: float = 60.0, periods: int | None = None,
                  steps_per_period: int = 40, radiation: str = "convolution", memory: float = 30.0) -> float:
    """Mean absorbed power [W] of ``optimum``'s force law in the Cummins model of ``model``'s
    device and hydro: the saturated PI law in closed loop, or the unstructured force
    prescribed; averaged over whole repeat periods after ``settle`` [s]; dt resolves the
    highest harmonic with ``steps_per_period`` steps. Direct convolution by default."""
    from wectool.fast.cummins import Cummins

    check_range("settle", settle, 0.0)
    if periods is None:
        periods = max(1, math.ceil(20.0 / optimum.period))
    periods = int(check_range("periods", periods, 1))
    dt = 2 * math.pi / float(np.max(optimum.omega)) / steps_per_period
    if optimum.law == "PI":  # the unsaturated loop's fastest rate, (|b| + sqrt(|k| m))/m, times dt <= 1
        m_total = model.mass + model.radiation.a_inf
        dt = min(dt, m_total / (abs(optimum.b_pto) + math.sqrt(abs(optimum.k_pto) * m_total)))
    dt = optimum.period / math.ceil(optimum.period / dt)
    t_start = optimum.period * math.ceil(settle / optimum.period)
    duration = t_start + periods * optimum.period
    if optimum.law == "PI":
        pto = PIController(optimum.k_pto, optimum.b_pto, max_force=optimum.f_max)
        run = Cummins(model.device, model.hydro, pto=pto, correction=model.correction, radiation=radiation,
                      memory=memory)
        ts = run.run(duration, dt, forcing=wave, ramp_time=optimum.period)
        force = ts.f_pto
    else:
        run = Cummins(model.device, model.hydro, correction=model.correction, radiation=radiation,
                      memory=memory)
        ts = run.run(duration, dt, forcing=[wave, HarmonicForce(optimum.omega, optimum.f_pto)])
        force = ts.f_ext
    last = slice(round(t_start / dt), len(ts.t) - 1)  # whole periods, the end point once
    return float(-np.mean(force[last] * ts.v[last]))
