"""Cummins time-domain heave model: radiation impulse response, state-space fit, solver.

SI units, z up, still water at z = 0. The equation (docs/design.md):

    (M + A_inf) z'' + int_0^t K(t - tau) z'(tau) dtau + F_hs(z) = F_exc + F_ext + F_pto + F_visc

    K(t) = (2/pi) int_0^inf B(w) cos(w t) dw,      K(iw) = B(w) + i w (A(w) - A_inf)

The memory integral is replaced by a fitted state-space model xi' = Ar xi + Br v,
F_rad = -Cr xi (frequency-domain identification after Perez & Fossen), or evaluated directly
(``radiation="convolution"``, for checking). F_hs is -K_hs z or, with nonlinear hydrostatics,
rho g V(z) - M g from the hull's exact submerged volume; F_visc = -b_f v - 0.5 rho cd A_p |v| v.
The integrator is a fixed-step RK4 over the augmented state (z, v, xi) in numba.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange
from scipy.interpolate import CubicSpline

from .control.pto import _ramp
from .errors import InstabilityError, SceneError, check_range
from .model import Correction, HeaveCoefficients
from .waves import IrregularWave, RegularWave

# --- impulse response and A_inf ----------------------------------------------------------


def _damping_nodes(omega, damping, fine: float = 0.01, tail_factor: float = 20.0):
    """Nodes (w, B) of a piecewise-linear B(w) on [0, tail_factor*w_max]: B(0) = 0, a cubic
    spline of the data on a grid of spacing ``fine`` [rad/s], then a power-law tail
    B_N (w_N/w)^p with p fitted (log-log) to the top 10 % of the band, clamped to [2, 12]."""
    w, b = np.asarray(omega, float), np.asarray(damping, float)
    wf = np.linspace(w[0], w[-1], max(len(w), int(math.ceil((w[-1] - w[0]) / fine)) + 1))
    bf = CubicSpline(w, b)(wf) if len(w) >= 4 else np.interp(wf, w, b)
    nodes_w, nodes_b = [np.array([0.0]), wf], [np.array([0.0]), bf]
    top = w >= w[0] + 0.9 * (w[-1] - w[0])
    if b[-1] > 0 and np.count_nonzero(top) >= 2 and np.all(b[top] > 0):
        p = -np.polyfit(np.log(w[top]), np.log(b[top]), 1)[0]
        p = float(np.clip(p, 2.0, 12.0))
        wt = np.geomspace(w[-1], tail_factor * w[-1], 400)[1:]
        nodes_w.append(wt)
        nodes_b.append(bf[-1] * (w[-1] / wt) ** p)
    return np.concatenate(nodes_w), np.concatenate(nodes_b)


def radiation_irf(omega, damping, t):
    """K(t) [N/m] = (2/pi) int B(w) cos(w t) dw, exact for the piecewise-linear
    B of :func:`_damping_nodes` (Filon-type: each segment integrated in closed form)."""
    wn, bn = _damping_nodes(omega, damping)
    t = np.atleast_1d(np.asarray(t, float))
    s = np.diff(bn) / np.diff(wn)
    out = np.empty_like(t)
    for i, ti in enumerate(t):
        if ti < 1e-9:
            out[i] = np.trapezoid(bn, wn)
            continue
        edge = bn[-1] * np.sin(wn[-1] * ti) / ti - bn[0] * np.sin(wn[0] * ti) / ti
        out[i] = edge + np.sum(s * (np.cos(wn[1:] * ti) - np.cos(wn[:-1] * ti))) / ti**2
    return 2.0 / np.pi * out


def kramers_kronig_added_mass(omega, damping, at):
    """A(w) - A_inf = (2/pi) PV int B(nu)/(nu^2 - w^2) dnu at frequencies ``at`` [rad/s].

    This is Ogilvie's relation A(w) = A_inf - (1/w) int_0^inf K(t) sin(w t) dt with K(t) the
    cosine transform of B, evaluated in closed form per segment of the piecewise-linear B
    
    """
    wn, bn = _damping_nodes(omega, damping)
    a, b = wn[:-1], wn[1:]
    s = np.diff(bn) / np.diff(wn)
    alpha = bn[:-1] - s * a
    out = []
    for w in np.atleast_1d(np.asarray(at, float)):
        c1 = (alpha + s * w) / (2 * w)
        c2 = (s * w - alpha) / (2 * w)
        # at a node w the ln|0| terms of the two adjacent segments cancel (B is continuous)
        db, da = np.abs(b - w), np.abs(a - w)
        val = c1 * (np.log(np.where(db > 0, db, 1.0)) - np.log(np.where(da > 0, da, 1.0)))
        val += c2 * np.log((b + w) / (a + w))
        out.append(np.sum(val))
    return 2.0 / np.pi * np.array(out)


def added_mass_inf(hydro) -> float:
    """Heave A_inf [kg]: the HydroData field if finite, else Ogilvie's relation (the median
    over the band of A(w) - (A(w) - A_inf)_KK, at the midpoints of the data grid)."""
    i = hydro.dof_index("heave")
    a_inf = float(hydro.added_mass_inf[i, i])
    if math.isfinite(a_inf):
        return a_inf
    a, b, _, _ = hydro.heave()
    w = hydro.omega
    mid = 0.5 * (w[1:] + w[:-1])
    a_mid = CubicSpline(w, a)(mid) if len(w) >= 4 else np.interp(mid, w, a)
    return float(np.median(a_mid - kramers_kronig_added_mass(w, b, mid)))


# --- state-space radiation model ---------------------------------------------------------


@dataclass
class RadiationStateSpace:
    """K(s) = Cr (sI - Ar)^-1 Br, the radiation force on the body being -Cr xi.

    ``num``/``den`` are P and Q in the normalised variable sigma = s/omega0 (highest power
    first, Q monic) with K(s) = k_scale * P(sigma)/Q(sigma). ``error`` is the fit's
    max |K_fit - K| / max |K| over the fitted band, ``min_damping`` the smallest Re K_fit(iw)
    on a wide grid (passive: >= 0).
    """

    Ar: np.ndarray
    Br: np.ndarray
    Cr: np.ndarray
    a_inf: float
    omega0: float
    k_scale: float
    num: np.ndarray
    den: np.ndarray
    error: float
    band: tuple
    min_damping: float
    passive: bool

    @property
    def order(self) -> int:
        return len(self.Br)

    def transfer(self, omega):
        """K(i w) [N s/m]."""
        sig = 1j * np.asarray(omega, float) / self.omega0
        return self.k_scale * np.polyval(self.num, sig) / np.polyval(self.den, sig)

    def damping(self, omega):
        return self.transfer(omega).real

    def added_mass(self, omega):
        w = np.asarray(omega, float)
        return self.a_inf + self.transfer(w).imag / w

    def irf(self, t):
        """K(t) of the fitted model, Cr exp(Ar t) Br."""
        lam, vec = np.linalg.eig(self.Ar)
        cv = self.Cr @ vec
        vb = np.linalg.solve(vec, self.Br)
        return np.real(np.exp(np.multiply.outer(np.atleast_1d(t), lam)) @ (cv * vb))


def _levy_fit(sig, kn, n, weight, iterations=30):
    """Sanathanan-Koerner iterated linear LS for P(sig)/Q(sig), deg P = n-1, P(0) = 0, Q monic,
    with data weights ``weight``."""
    w = weight.copy()
    q = None
    for _ in range(iterations):
        # unknowns: p_1..p_{n-1} (P = sum p_j sig^j), q_0..q_{n-1}
        cols = [sig**j for j in range(1, n)] + [-kn * sig**j for j in range(n)]
        m = np.column_stack(cols) * w[:, None]
        rhs = kn * sig**n * w
        x, *_ = np.linalg.lstsq(np.vstack([m.real, m.imag]), np.concatenate([rhs.real, rhs.imag]), rcond=None)
        q = np.concatenate([[1.0], x[n - 1:][::-1]])  # highest power first
        w = weight / np.maximum(np.abs(np.polyval(q, sig)), 1e-12)
    return q


def _ldp_least_squares(a, y, g):
    """min ||a p - y|| subject to g p >= 0, as a least-distance programme solved by NNLS
    (Lawson & Hanson 1974, ch. 23); None if infeasible."""
    from scipy.optimize import nnls

    q, r = np.linalg.qr(a)
    c = q.T @ y
    rinv = np.linalg.inv(r)
    e = g @ rinv
    m = np.vstack([e.T, -(e @ c)[None, :]])
    d = np.zeros(m.shape[0])
    d[-1] = 1.0
    x, _ = nnls(m, d, maxiter=50 * m.shape[1])
    res = m @ x - d
    if abs(res[-1]) < 1e-12:
        return None
    return rinv @ (-res[:-1] / res[-1] + c)


def _numerator_for(sig, kn, q, n, weight, wide):
    """Best P (P(0) = 0, degree n-1) for a fixed denominator Q, weighted linear LS on K - P/Q;
    where Re(P/Q) dips below zero on the ``wide`` grid, solved again under the linear
    constraints Re(P/Q)(wide) >= 0: passivity enforced through the numerator."""

    def basis(x):
        qv = np.polyval(q, x)
        return np.column_stack([x**j / qv for j in range(1, n)])

    m = basis(sig) * weight[:, None]
    a = np.vstack([m.real, m.imag])
    y = np.concatenate([(kn * weight).real, (kn * weight).imag])
    x, *_ = np.linalg.lstsq(a, y, rcond=None)
    g = basis(wide).real
    if np.min(g @ x) < 0:
        xc = _ldp_least_squares(a, y, g)
        x = xc if xc is not None else x
    return np.concatenate([x[::-1], [0.0]])  # p_{n-1} .. p_1, p_0 = 0


_FIT_CACHE: dict = {}


def fit_radiation(hydro, tol: float = 0.02, max_order: int = 12, a_inf: float | None = None) -> RadiationStateSpace:
    """:func:`fit_radiation_uncached` memoised on the heave data (a few fits per process)."""
    import hashlib

    a, b, _, _ = hydro.heave()
    h = hashlib.sha1()
    for arr in (hydro.omega, a, b, hydro.added_mass_inf, np.array([tol, max_order, np.nan if a_inf is None else a_inf])):
        h.update(np.ascontiguousarray(arr, float).tobytes())
    key = h.hexdigest()
    if key not in _FIT_CACHE:
        if len(_FIT_CACHE) > 32:
            _FIT_CACHE.clear()
        _FIT_CACHE[key] = fit_radiation_uncached(hydro, tol, max_order, a_inf)
    return _FIT_CACHE[key]


def fit_radiation_uncached(hydro, tol: float = 0.02, max_order: int = 12, a_inf: float | None = None) -> RadiationStateSpace:
    """Fit a stable, passive state-space model to K(iw) = B + iw(A - A_inf) over the data band.

    Orders 2..max_order are tried; the smallest whose error max|K_fit - K|/max|K| <= ``tol``
    and whose Re K_fit(iw) >= -1e-3 max|K| on [0.01 w_min, 100 w_max] is kept (else the most
    accurate passive one, with a warning); negative B data (numerical noise) are fitted as 0. Above the band the fit also sees, at half weight,
    the power-law tail of B used by :func:`radiation_irf` and its Kramers-Kronig added mass. Unstable poles are reflected into the left half plane and
    the numerator refitted (under Re K >= 0 constraints if needed), so the model is always
    stable and, where the constraints can be met, passive.
    """
    check_range("fit.tol", tol, 0.0, 1.0, low_open=True)
    a, b, _, _ = hydro.heave()
    w = hydro.omega
    a_inf = added_mass_inf(hydro) if a_inf is None else float(a_inf)
    if np.min(b) < -0.01 * np.max(b):
        warnings.warn(f"radiation fit: B(w) data reach {np.min(b):.3g} N s/m < 0 (unphysical); "
                      "fitted as 0 there", stacklevel=3)
    b = np.maximum(b, 0.0)
    wf = np.linspace(w[0], w[-1], 300)
    af = CubicSpline(w, a)(wf) if len(w) >= 4 else np.interp(wf, w, a)
    bf = CubicSpline(w, b)(wf) if len(w) >= 4 else np.interp(wf, w, b)
    kf = bf + 1j * wf * (af - a_inf)
    omega0 = float(wf[np.argmax(np.abs(kf))])
    k_scale = float(np.max(np.abs(kf)))
    # soft data above the band: the power-law tail of B (as in radiation_irf) and A - A_inf
    # from Kramers-Kronig on it, joined to the data at the band edge; half weight
    wt = np.linspace(w[-1], 3 * w[-1], 61)[1:]
    wn, bn = _damping_nodes(w, b)
    top = wf >= wf[0] + 0.9 * (wf[-1] - wf[0])
    mid = 0.5 * (wf[top][1:] + wf[top][:-1])
    shift = np.median(np.interp(mid, wf, af - a_inf) - kramers_kronig_added_mass(w, b, mid))
    kt = np.interp(wt, wn, bn) + 1j * wt * (kramers_kronig_added_mass(w, b, wt + 1e-7) + shift)
    sig = 1j * np.concatenate([wf, wt]) / omega0
    kn = np.concatenate([kf, kt]) / k_scale
    weight = np.concatenate([np.ones(len(wf)), 0.5 * np.ones(len(wt))])
    band = slice(0, len(wf))
    wide = 1j * np.geomspace(0.01 * w[0], 100 * w[-1], 2000) / omega0
    best = None
    for n in range(2, max_order + 1):
        q = _levy_fit(sig, kn, n, weight)
        roots = np.roots(q)
        roots = np.where(roots.real >= 0, -np.abs(roots.real) - 1e-6 + 1j * roots.imag, roots)
        q = np.real(np.poly(roots))
        p = _numerator_for(sig, kn, q, n, weight, wide[::10])
        err = float(np.max(np.abs(np.polyval(p, sig[band]) / np.polyval(q, sig[band]) - kn[band])))
        min_re = float(np.min((np.polyval(p, wide) / np.polyval(q, wide)).real))
        ok = err <= tol and min_re >= -1e-3
        rank = (not ok, min_re < -1e-3, err)  # accepted first, then passive, then by error
        if best is None or rank < best[0]:
            best = (rank, p, q, err, min_re, ok, n)
        if ok:
            break
    _, p, q, err, min_re, ok, n = best
    if not ok:
        warnings.warn(f"radiation fit: order {n} reaches error {err:.3g} (tol {tol:g}), "
                      f"min Re K = {min_re * k_scale:.3g} N s/m", stacklevel=2)
    ah, bh, ch = _real_modal_form(q, p, n)  # in sigma; then s = omega0*sigma
    return RadiationStateSpace(Ar=omega0 * ah, Br=omega0 * bh, Cr=k_scale * ch, a_inf=a_inf, omega0=omega0,
                               k_scale=k_scale, num=np.trim_zeros(p, "f"), den=q, error=err,
                               band=(float(w[0]), float(w[-1])), min_damping=min_re * k_scale,
                               passive=min_re >= -1e-3)


def _real_modal_form(q, p, n):
    """(A, B, C) of P/Q in real modal form: A block diagonal (tridiagonal), 1x1 blocks for
    real poles, [[a, b], [-b, a]] for each pair a +- ib. Built from the controllable
    canonical form by its eigenvectors (columns Re v, Im v per pair)."""
    a = np.zeros((n, n))
    a[0, :] = -q[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros(n)
    b[0] = 1.0
    c = np.asarray(p, float)[-n:]
    lam, vec = np.linalg.eig(a)
    cols = []
    for k in np.argsort(-np.abs(lam.imag), kind="stable"):
        if lam[k].imag > 1e-12 * max(1.0, abs(lam[k])):
            cols += [vec[:, k].real, vec[:, k].imag]
        elif abs(lam[k].imag) <= 1e-12 * max(1.0, abs(lam[k])):
            cols.append(vec[:, k].real)
    t = np.column_stack(cols)
    tinv = np.linalg.inv(t)
    am = tinv @ a @ t
    am[np.abs(np.subtract.outer(np.arange(n), np.arange(n))) > 1] = 0.0  # exact zeros off the blocks
    return am, tinv @ b, c @ t


# --- closed loop as an LTI system --------------------------------------------------------


def closed_loop_matrices(m_total: float, k_hs: float, b_lin: float, rad: RadiationStateSpace,
                         k_pto: float, b_pto: float):
    """(A, B, C) of x = (z, v, xi), input a force on the float, outputs (z, v), with the PI
    law F_pto = k z + b v closed: m_total v' = -(K_hs - k) z - (b_lin - b) v - Cr xi + F."""
    n = rad.order
    a = np.zeros((n + 2, n + 2))
    a[0, 1] = 1.0
    a[1, 0] = -(k_hs - k_pto) / m_total
    a[1, 1] = -(b_lin - b_pto) / m_total
    a[1, 2:] = -rad.Cr / m_total
    a[2:, 1] = rad.Br
    a[2:, 2:] = rad.Ar
    bm = np.zeros((n + 2, 1))
    bm[1, 0] = 1.0 / m_total
    c = np.zeros((2, n + 2))
    c[0, 0] = c[1, 1] = 1.0
    return a, bm, c


def closed_loop_system(m_total, k_hs, b_lin, rad, k_pto, b_pto):
    """python-control StateSpace of :func:`closed_loop_matrices` (its ``poles()`` decide)."""
    import control

    a, bm, c = closed_loop_matrices(m_total, k_hs, b_lin, rad, k_pto, b_pto)
    return control.ss(a, bm, c, np.zeros((2, 1)))


def characteristic_polynomial(m_total, k_hs, b_lin, rad):
    """Closed-loop characteristic polynomial chi(sigma) = c0 + k*ck + b*cb, sigma = s/omega0.

    chi = (m w0^2 sig^2 + (b_lin - b) w0 sig + K_hs - k) Q(sig) + k_scale w0 sig P(sig),
    divided by K_hs; arrays highest power first, all of length order + 3.
    """
    w0, q = rad.omega0, rad.den
    base = np.polymul([m_total * w0**2, b_lin * w0, k_hs], q)
    c0 = np.polyadd(base, rad.k_scale * w0 * np.polymul([1.0, 0.0], rad.num))
    ck = -np.asarray(q, float)
    cb = -w0 * np.polymul([1.0, 0.0], q)
    size = len(q) + 2
    pad = lambda c: np.concatenate([np.zeros(size - len(c)), c]) / k_hs  # noqa: E731
    return pad(c0), pad(ck), pad(cb)


# --- numba kernels -----------------------------------------------------------------------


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


# --- the solver --------------------------------------------------------------------------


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

        from .atomicio import atomic_h5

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
    radiation: "state_space" (fitted, fast) or "convolution" (direct, for checking);
    fit_tol: the state-space fit error bound; memory: convolution memory [s].
    """

    def __init__(self, device, hydro, pto=None, drag_cd: float = 0.0, drag_area: float | None = None,
                 b_f: float = 0.0, correction=None, nonlinear_hydrostatics: bool = False,
                 radiation: str = "state_space", fit_tol: float = 0.02, memory: float = 30.0,
                 z_limit: float = 10.0, omega_ref: float | None = None):
        if radiation not in ("state_space", "convolution"):
            raise SceneError("radiation", f"{radiation!r}; allowed 'state_space' or 'convolution'")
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
        self.radiation_mode = radiation
        self.rad = fit_radiation(hydro, tol=fit_tol)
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
        return out * _ramp(t, ramp_time)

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
        if dt * fastest > 2.5:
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
            a, bb, _, _ = self.hydro.heave()
            k_half = radiation_irf(self.hydro.omega, bb, t_half[: min(len(t_half), int(2 * self.memory / dt) + 3)])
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


STEPS_PER_PERIOD = 20  # RK4 damps an oscillation by (w dt)^6/144 per step: 7e-6 at 20 steps/period


def check_time_step(scene) -> None:
    """run.dt must resolve the scene's fastest forcing (regular wave, monochromatic or
    multisine force: its highest frequency; irregular sea: its peak period) with
    STEPS_PER_PERIOD steps per period."""
    from .control.pto import MonochromaticForce, MultisineForce

    freqs = []
    if isinstance(scene.force, MonochromaticForce):
        freqs.append(("force.frequency", scene.force.frequency))
    elif isinstance(scene.force, MultisineForce):
        freqs.append(("force.f_max", scene.force.f_max))
    if isinstance(scene.waves, RegularWave):
        freqs.append(("waves.period", 1.0 / scene.waves.period))
    elif isinstance(scene.waves, IrregularWave):
        freqs.append(("waves.tp", 1.0 / scene.waves.tp))
    for name, f in freqs:
        if scene.run.dt * f * STEPS_PER_PERIOD > 1.0 + 1e-9:
            raise SceneError("run.dt", f"{scene.run.dt:g} s gives {1.0 / (f * scene.run.dt):.1f} steps per period of "
                             f"the {f:g} Hz forcing ({name}); allowed dt <= {1.0 / (f * STEPS_PER_PERIOD):.3g} s")


def run_scene(scene, out, hydro=None) -> list:
    """Cummins run of a scene (its force and/or waves, its PTO in closed loop, initial heave);
    writes ``<name>_cummins.h5`` and ``.png`` into ``out``."""
    from pathlib import Path

    from . import plots
    from .atomicio import atomic_path
    from .model import scene_hydro

    r = scene.run
    check_time_step(scene)
    hydro = hydro if hydro is not None else scene_hydro(scene)
    solver = Cummins(scene.device, hydro, pto=scene.pto)
    forcing = [f for f in (scene.force, scene.waves) if f is not None]
    ts = solver.run(r.duration, r.dt, forcing, z0=r.initial_heave, ramp_time=r.ramp_time)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h5 = ts.save(out / f"{scene.name}_cummins.h5")
    png = out / f"{scene.name}_cummins.png"
    with atomic_path(png) as tmp:
        plots.time_series(ts, tmp, title=f"{scene.name}: Cummins, state-space radiation order {solver.rad.order}")
    pto = (f", max |F_pto| = {np.max(np.abs(ts.f_pto)):.4g} N, mean absorbed power over the second half "
           f"{ts.mean_power(r.duration / 2):.4g} W") if scene.pto is not None else ""
    print(f"{scene.name}: {len(ts.t) - 1} steps of {r.dt:g} s; max |z| = {np.max(np.abs(ts.z)):.4g} m{pto}")
    from .validity import report_linear_validity

    report_linear_validity(scene, ts.z)
    return [h5, png]
