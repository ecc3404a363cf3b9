"""Cummins time-domain heave model: the equation of motion integrated in numba.

SI units, z up, still water at z = 0 (docs/design.md):

    (M + A_inf) z'' + int_0^t K(t - tau) z'(tau) dtau + F_hs(z) = F_exc + F_ext + F_pto + F_visc

The memory integral is the fitted radiation state space of :mod:`wectool.fast.radiation`
(xi' = Ar xi + Br v, F_rad = -Cr xi) or the direct convolution with K(t); by default the
state space where its fit meets ``fit_tol`` (0.5 % of max |K|: the power at the
complex-conjugate optimum moves about as much as K), the convolution otherwise. F_hs is
-K_hs z or, with nonlinear hydrostatics, rho g V(z) - M g from the hull's exact submerged
volume; F_visc = -b_f v - 0.5 rho cd A_p |v| v. The integrator is a fixed-step RK4 over the
augmented state (z, v, xi).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from wectool.domain.errors import InstabilityError, SceneError, check_range
from wectool.domain.signals import ramp
from wectool.domain.waves import IrregularWave, RegularWave
from wectool.fast.coefficients import Correction, HeaveCoefficients
from wectool.fast.radiation import fit_radiation, radiation_irf

RADIATION_MODES = ("auto", "state_space", "convolution")


@njit(cache=True)
def _hydrostatic(z, k_hs, tab_z0, tab_dz, tab_f):
    if tab_f.size == 0:
        return -k_hs * z
    x = (z - tab_z0) / tab_dz
    n = tab_f.size
    if x <= 0.0:
        return tab_f[0]
    if x >= n - 1:
        return tab_f[n - 1]
    i = int(x)
    f = x - i
    return tab_f[i] * (1.0 - f) + tab_f[i + 1] * f


@njit(cache=True)
def _accel(z, v, f_ext, f_rad, m_inv, k_hs, tab_z0, tab_dz, tab_f, k_pto, b_pto, f_max, c_drag, b_lin):
    f_pto = min(max(k_pto * z + b_pto * v, -f_max), f_max)
    f_hs = _hydrostatic(z, k_hs, tab_z0, tab_dz, tab_f)
    f_visc = -c_drag * abs(v) * v - b_lin * v
    return (f_ext + f_pto + f_rad + f_hs + f_visc) * m_inv, f_pto, f_hs, f_visc


@njit(cache=True)
def _record(out, n, z, v, a, f_pto, f_rad, f_hs, f_visc):
    out[n, 0] = z
    out[n, 1] = v
    out[n, 2] = a
    out[n, 3] = f_pto
    out[n, 4] = f_rad
    out[n, 5] = f_hs
    out[n, 6] = f_visc


@njit(cache=True)
def _run_state_space(n_steps, dt, z0, v0, f_half, ar, br, cr, m_inv, k_hs, tab_z0, tab_dz, tab_f,
                     k_pto, b_pto, f_max, c_drag, b_lin, z_limit, out):
    """RK4 over (z, v, xi), xi' = Ar xi + Br v with Ar tridiagonal (real modal form);
    forcing sampled at half steps; returns the steps completed."""
    nr = br.size
    nx = nr + 2
    d0 = np.zeros(nr)
    dl = np.zeros(nr)
    du = np.zeros(nr)
    for i in range(nr):
        d0[i] = ar[i, i]
        if i > 0:
            dl[i] = ar[i, i - 1]
        if i < nr - 1:
            du[i] = ar[i, i + 1]
    x = np.zeros(nx)
    x[0], x[1] = z0, v0
    xs = np.zeros(nx + 1)  # one zero pad: the upper diagonal's last term reads xs[nx]
    k = np.zeros(nx)
    acc = np.zeros(nx)
    a, fp, fh, fv = _accel(z0, v0, f_half[0], 0.0, m_inv, k_hs, tab_z0, tab_dz, tab_f, k_pto, b_pto, f_max, c_drag, b_lin)
    _record(out, 0, z0, v0, a, fp, 0.0, fh, fv)
    for n in range(n_steps):
        for j in range(nx):
            xs[j] = x[j]
            acc[j] = 0.0
        for st in range(4):
            fr = 0.0
            for j in range(nr):
                fr -= cr[j] * xs[2 + j]
            off = 0 if st == 0 else (2 if st == 3 else 1)
            a, fp, fh, fv = _accel(xs[0], xs[1], f_half[2 * n + off], fr, m_inv, k_hs, tab_z0, tab_dz, tab_f,
                                   k_pto, b_pto, f_max, c_drag, b_lin)
            k[0] = xs[1]
            k[1] = a
            for i in range(nr):  # dl[0] = du[nr-1] = 0
                k[2 + i] = d0[i] * xs[2 + i] + dl[i] * xs[1 + i] + du[i] * xs[3 + i] + br[i] * xs[1]
            wgt = 1.0 if (st == 0 or st == 3) else 2.0
            step = 0.5 * dt if st < 2 else dt
            for j in range(nx):
                acc[j] += wgt * k[j]
                xs[j] = x[j] + step * k[j]
        for j in range(nx):
            x[j] += dt / 6.0 * acc[j]
        fr = 0.0
        for j in range(nr):
            fr -= cr[j] * x[2 + j]
        a, fp, fh, fv = _accel(x[0], x[1], f_half[2 * n + 2], fr, m_inv, k_hs, tab_z0, tab_dz, tab_f,
                               k_pto, b_pto, f_max, c_drag, b_lin)
        _record(out, n + 1, x[0], x[1], a, fp, fr, fh, fv)
        if not (abs(x[0]) < z_limit and abs(x[1]) < 1e6):
            return n + 1
    return n_steps


@njit(cache=True)
def _memory(vh, n, half, v_stage, k_half, dt, n_mem):
    """-int_0^t K(t - tau) v(tau) dtau at t = t_n + half*dt/2 (trapezoid; v history at steps,
    the stage velocity at the upper end), truncated to the last n_mem steps."""
    m0 = max(0, n - n_mem)
    acc = 0.0
    if half == 1:
        for m in range(m0, n + 1 if n > m0 else m0):
            wgt = 0.5 * dt if (m == m0 or m == n) else dt
            acc += wgt * k_half[2 * (n - m) + 1] * vh[m]
        acc += 0.25 * dt * (k_half[1] * vh[n] + k_half[0] * v_stage)
        return -acc
    top = n + half // 2  # t = t_top
    for m in range(m0, top + 1 if top > m0 else m0):
        vm = v_stage if m == top else vh[m]
        wgt = 0.5 * dt if (m == m0 or m == top) else dt
        acc += wgt * k_half[2 * (top - m)] * vm
    return -acc


@njit(cache=True)
def _run_convolution(n_steps, dt, z0, v0, f_half, k_half, n_mem, m_inv, k_hs, tab_z0, tab_dz, tab_f,
                     k_pto, b_pto, f_max, c_drag, b_lin, z_limit, out):
    """RK4 over (z, v) with the radiation memory integral evaluated directly."""
    vh = np.zeros(n_steps + 1)
    vh[0] = v0
    z, v = z0, v0
    cs = (0.0, 0.5, 0.5, 1.0)
    halves = (0, 1, 1, 2)
    a, fp, fh, fv = _accel(z0, v0, f_half[0], 0.0, m_inv, k_hs, tab_z0, tab_dz, tab_f, k_pto, b_pto, f_max, c_drag, b_lin)
    _record(out, 0, z0, v0, a, fp, 0.0, fh, fv)
    kz = np.zeros(4)
    kv = np.zeros(4)
    for n in range(n_steps):
        for st in range(4):
            zs = z + (cs[st] * dt * kz[st - 1] if st > 0 else 0.0)
            vs = v + (cs[st] * dt * kv[st - 1] if st > 0 else 0.0)
            fr = _memory(vh, n, halves[st], vs, k_half, dt, n_mem)
            a, fp, fh, fv = _accel(zs, vs, f_half[2 * n + halves[st]], fr, m_inv, k_hs, tab_z0, tab_dz, tab_f,
                                   k_pto, b_pto, f_max, c_drag, b_lin)
            kz[st] = vs
            kv[st] = a
        z += dt / 6.0 * (kz[0] + 2.0 * kz[1] + 2.0 * kz[2] + kz[3])
        v += dt / 6.0 * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3])
        vh[n + 1] = v
        fr = _memory(vh, n, 2, v, k_half, dt, n_mem)
        a, fp, fh, fv = _accel(z, v, f_half[2 * n + 2], fr, m_inv, k_hs, tab_z0, tab_dz, tab_f,
                               k_pto, b_pto, f_max, c_drag, b_lin)
        _record(out, n + 1, z, v, a, fp, fr, fh, fv)
        if not (abs(z) < z_limit and abs(v) < 1e6):
            return n + 1
    return n_steps


@njit(cache=True)
def _cosines_block(out, j0, j1, h, omega, amp_re, amp_im):
    """out[j] += Re sum_n amp_n exp(i omega_n j h) for j0 <= j < j1, by phasor rotation."""
    for c in range(omega.size):
        t0 = j0 * h
        cw, sw = math.cos(omega[c] * t0), math.sin(omega[c] * t0)
        pr = amp_re[c] * cw - amp_im[c] * sw
        pi_ = amp_re[c] * sw + amp_im[c] * cw
        rr, ri = math.cos(omega[c] * h), math.sin(omega[c] * h)
        for j in range(j0, j1):
            out[j] += pr
            pr, pi_ = pr * rr - pi_ * ri, pr * ri + pi_ * rr


@njit(cache=True, parallel=True)
def _cosines_parallel(out, h, omega, amp_re, amp_im, n_blocks):
    size = (out.size + n_blocks - 1) // n_blocks
    for blk in prange(n_blocks):
        _cosines_block(out, blk * size, min(out.size, (blk + 1) * size), h, omega, amp_re, amp_im)


def _sum_of_cosines(n_t, h, omega, amp_re, amp_im):
    """Re sum_n amp_n exp(i omega_n t_j), t_j = j*h (2 flops per term and sample); blocks
    restart from exact phases every 4096 samples, threads only for large sums."""
    out = np.zeros(n_t)
    n_blocks = max(1, -(-n_t // 4096))
    if omega.size * n_t > 4_000_000:
        _cosines_parallel(out, h, omega, amp_re, amp_im, n_blocks)
    else:
        size = -(-n_t // n_blocks)
        for blk in range(n_blocks):
            _cosines_block(out, blk * size, min(n_t, (blk + 1) * size), h, omega, amp_re, amp_im)
    return out


@dataclass
class TimeSeries:
    """Cummins run output at every step [SI]. Forces act on the float in +z:
    f_exc wave excitation, f_ext prescribed (open-loop) force, f_pto PTO, f_rad radiation
    memory force (the A_inf part is in the inertia), f_hs hydrostatic, f_visc viscous."""

    t: np.ndarray
    z: np.ndarray
    v: np.ndarray
    a: np.ndarray
    f_exc: np.ndarray
    f_ext: np.ndarray
    f_pto: np.ndarray
    f_rad: np.ndarray
    f_hs: np.ndarray
    f_visc: np.ndarray
    meta: dict = field(default_factory=dict)

    _FIELDS = ("t", "z", "v", "a", "f_exc", "f_ext", "f_pto", "f_rad", "f_hs", "f_visc")

    def mean_power(self, t_start: float = 0.0) -> float:
        """Mean absorbed power [W], -<F_pto v> over t >= t_start."""
        m = self.t >= t_start
        return float(-np.mean(self.f_pto[m] * self.v[m]))

    def save(self, path):
        """Write the series to HDF5 ``path`` (atomically: temporary name, then renamed)."""
        import json

        from wectool.domain.atomicio import atomic_h5

        with atomic_h5(path) as f:
            for name in self._FIELDS:
                f.create_dataset(name, data=getattr(self, name))
            f.attrs["format"] = "wectool-timeseries"
            f.attrs["units"] = "t [s], z [m], v [m/s], a [m/s^2], forces [N]"
            f.attrs["meta"] = json.dumps(self.meta, default=str)
        return path


class Cummins:
    """Cummins heave solver for ``device`` with ``hydro`` coefficients.

    pto: a closed-loop PIController (F = k z + b v, optionally saturated) or None;
    drag_cd, drag_area [m^2] (default waterplane area), b_f [N s/m]: viscous terms, or a
    ``correction`` object (see wectool.model; a b_f that varies with omega is taken at
    ``omega_ref`` [rad/s]);
    nonlinear_hydrostatics: rho g V(z) - M g from the hull instead of -K_hs z;
    radiation: "state_space" (fitted, fast), "convolution" (direct) or "auto" (the state
    space if its fit meets ``fit_tol``, else the convolution, with a warning naming the fit's
    order and error); fit_tol: the state-space fit error bound; memory: convolution memory [s].
    """

    def __init__(self, device, hydro, pto=None, drag_cd: float = 0.0, drag_area: float | None = None,
                 b_f: float = 0.0, correction=None, nonlinear_hydrostatics: bool = False,
                 radiation: str = "auto", fit_tol: float = 0.005, memory: float = 30.0,
                 z_limit: float = 10.0, omega_ref: float | None = None):
        if radiation not in RADIATION_MODES:
            raise SceneError("radiation", f"{radiation!r}; allowed {', '.join(map(repr, RADIATION_MODES))}")
        if pto is not None and not getattr(pto, "closed_loop", False):
            raise SceneError("pto", "Cummins pto must be a closed-loop law (PIController); "
                             "pass prescribed forces as run(forcing=...)")
        corr = correction if correction is not None else Correction(b_f, drag_cd, drag_area)
        b_lin = corr.b_f
        if callable(b_lin):  # a frequency-dependent b_f has one time-domain value only at omega_ref
            probe = np.asarray(b_lin(np.array([0.5, 5.0])), float)
            if omega_ref is None and not np.allclose(probe, probe[0]):
                raise SceneError("omega_ref", "the correction's b_f depends on frequency: give the dominant "
                                 "frequency omega_ref [rad/s] for a time-domain run")
            b_lin = float(np.asarray(b_lin(np.array([omega_ref if omega_ref is not None else 0.5])))[0])
        self.device, self.hydro, self.pto = device, hydro, pto
        self.coeffs = HeaveCoefficients(hydro)
        area = getattr(corr, "area", None)
        area = device.hydrostatics().waterplane_area if area is None else float(area)
        self.c_drag = 0.5 * device.rho * float(corr.cd or 0.0) * area
        self.b_lin = float(b_lin or 0.0)
        self.rad = fit_radiation(hydro, tol=fit_tol, warn_miss=radiation == "state_space")
        if radiation == "auto":
            radiation = "state_space" if self.rad.meets_tolerance else "convolution"
            if radiation == "convolution":
                warnings.warn(f"radiation fit: {self.rad.miss()}: the Cummins model uses the direct "
                              "convolution with K(t)", stacklevel=2)
        self.radiation_mode = radiation
        self.a_inf = self.rad.a_inf
        self.memory = check_range("memory", memory, 0.0, low_open=True)
        self.z_limit = z_limit
        if nonlinear_hydrostatics:
            reach = max(device.hull.z_top, device.hull.draft) + 0.02
            zt, ft = device.restoring_table(reach, n=2001)
            self._table = (float(zt[0]), float(zt[1] - zt[0]), np.ascontiguousarray(ft, float))
        else:
            self._table = (0.0, 1.0, np.zeros(0))
        self.nonlinear_hydrostatics = nonlinear_hydrostatics

    def excitation(self, wave, t, ramp_time: float = 0.0):
        """Wave excitation force [N] on the float at times t (uniform grid from 0)."""
        if isinstance(wave, RegularWave):
            w = np.array([wave.omega])
            f = self.coeffs.excitation(w) * wave.amplitude
        elif isinstance(wave, IrregularWave):
            w, a = wave.omega, wave.amplitudes
            keep = (w >= self.coeffs.band[0]) & (w <= self.coeffs.band[1])
            kept = np.sum(np.abs(a[keep]) ** 2) / max(np.sum(np.abs(a) ** 2), 1e-300)
            if kept < 0.99:
                warnings.warn(f"only {100 * kept:.1f} % of the sea state's energy lies in the hydro band "
                              f"[{self.coeffs.band[0]:.3g}, {self.coeffs.band[1]:.3g}] rad/s", stacklevel=3)
            w, f = w[keep], self.coeffs.excitation(w[keep]) * a[keep]
        else:
            raise SceneError("waves", f"unsupported wave object {type(wave).__name__}")
        h = t[1] - t[0] if len(t) > 1 else 1.0
        out = _sum_of_cosines(len(t), float(h), np.ascontiguousarray(w), np.ascontiguousarray(f.real),
                              np.ascontiguousarray(f.imag))
        return out * ramp(t, ramp_time)

    def _forcing(self, forcing, t, ramp_time):
        """(wave excitation, prescribed force) on the time grid t."""
        items = forcing if isinstance(forcing, (list, tuple)) else ([] if forcing is None else [forcing])
        f_exc, f_ext = np.zeros(len(t)), np.zeros(len(t))
        for item in items:
            if isinstance(item, (RegularWave, IrregularWave)):
                f_exc += self.excitation(item, t, ramp_time)
            elif hasattr(item, "force") and not getattr(item, "closed_loop", False):
                f_ext += np.asarray(item.force(t), float)
            else:
                raise SceneError("forcing", f"{type(item).__name__} is neither a wave nor a prescribed force")
        return f_exc, f_ext

    def run(self, duration: float, dt: float, forcing=None, z0: float = 0.0, v0: float = 0.0,
            ramp_time: float = 0.0) -> TimeSeries:
        """Integrate over [0, duration] with step dt [s]; forcing: a wave, a prescribed force
        (MonochromaticForce, MultisineForce, TabulatedForce) or a list of them.

        Raises InstabilityError when the response diverges (|z| > z_limit or non-finite).
        """
        check_range("run.duration", duration, 0.0, low_open=True)
        check_range("run.dt", dt, 0.0, duration, low_open=True)
        fastest = float(np.max(np.abs(np.linalg.eigvals(self.rad.Ar))))
        if self.radiation_mode == "state_space" and dt * fastest > 2.5:
            raise SceneError("run.dt", f"{dt:g} s is too large for the radiation model (fastest pole "
                             f"{fastest:.3g} rad/s); use dt <= {2.5 / fastest:.3g} s")
        n = int(round(duration / dt))
        t_half = np.arange(2 * n + 1) * (0.5 * dt)
        f_exc_h, f_ext_h = self._forcing(forcing, t_half, ramp_time)
        f_half = np.ascontiguousarray(f_exc_h + f_ext_h)
        out = np.full((n + 1, 7), np.nan)
        k, b = (self.pto.k_pto, self.pto.b_pto) if self.pto is not None else (0.0, 0.0)
        fmax = self.pto.max_force if self.pto is not None and self.pto.max_force is not None else np.inf
        m_inv = 1.0 / (self.device.mass + self.a_inf)
        common = (m_inv, self.coeffs.stiffness, *self._table, float(k), float(b), float(fmax),
                  self.c_drag, self.b_lin, float(self.z_limit), out)
        if self.radiation_mode == "state_space":
            done = _run_state_space(n, dt, z0, v0, f_half, self.rad.Ar, self.rad.Br, self.rad.Cr, *common)
        else:
            _, bb, _, _ = self.hydro.heave()  # negative B (reported by the fit) counts as 0
            k_half = radiation_irf(self.hydro.omega, np.maximum(bb, 0.0), t_half[: min(len(t_half), int(2 * self.memory / dt) + 3)])
            k_half = np.concatenate([k_half, np.zeros(len(t_half) - len(k_half))])
            done = _run_convolution(n, dt, z0, v0, f_half, k_half, int(self.memory / dt), *common)
        t = t_half[::2]
        if done < n:
            if not np.all(np.isfinite(out[done, :2])):
                bad = np.flatnonzero(~np.isfinite(f_half))
                where = (f"the forcing is not finite from t = {t_half[bad[0]]:.3f} s" if bad.size
                         else f"the state became non-finite at t = {t[done]:.3f} s")
                raise InstabilityError("nan", where + ".", "Check the force signal and the wave, and that the "
                                       "hydrodynamic coefficients are finite.")
            closed = self.pto is not None
            raise InstabilityError(
                "divergent closed loop" if closed else "divergent response",
                f"|z| exceeded {self.z_limit:g} m at t = {t[done]:.3f} s",
                "check the PI gains with FrequencyModel.is_stable (poles of the loop)" if closed
                else "reduce the forcing or the time step")
        meta = {"dt": dt, "radiation": self.radiation_mode, "order": self.rad.order, "fit_error": self.rad.error,
                "a_inf": self.a_inf, "nonlinear_hydrostatics": self.nonlinear_hydrostatics,
                "pto": None if self.pto is None else self.pto.describe()}
        return TimeSeries(t, *out[:, :3].T, f_exc_h[::2], f_ext_h[::2], *out[:, 3:].T, meta=meta)
