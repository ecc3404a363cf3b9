"""Radiation memory of the heave equation: the impulse response, A(inf), and a fitted state space.

    K(t) = (2/pi) int_0^inf B(w) cos(w t) dw,      K(iw) = B(w) + i w (A(w) - A_inf)

A_inf from the Kramers-Kronig (Ogilvie) relation when the BEM did not give it. The state
space xi' = Ar xi + Br v, F_rad = -Cr xi is fitted to K(iw) in the frequency domain (after
Perez & Fossen), stable and passive, the smallest order within the tolerance. SI units,
omega in rad/s.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from wectool.domain.errors import check_range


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


@dataclass
class RadiationStateSpace:
    """K(s) = Cr (sI - Ar)^-1 Br, the radiation force on the body being -Cr xi.

    ``num``/``den`` are P and Q in the normalised variable sigma = s/omega0 (highest power
    first, Q monic) with K(s) = k_scale * P(sigma)/Q(sigma). ``error`` is the fit's
    max |K_fit - K| / max |K| over the fitted band (``tol`` the bound it was fitted to),
    ``min_damping`` the smallest Re K_fit(iw) on a wide grid (passive: >= 0).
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
    tol: float = math.inf

    @property
    def meets_tolerance(self) -> bool:
        """Passive and within the tolerance it was fitted to."""
        return self.passive and self.error <= self.tol

    def miss(self) -> str:
        """What the fit reached against its tolerance, for reports."""
        return (f"order {self.order} reaches error {self.error:.3g} (tol {self.tol:g}), "
                f"min Re K = {self.min_damping:.3g} N s/m")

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
NEGATIVE_DAMPING = 0.005  # B data below -0.5 % of the peak are reported as unphysical
MAX_ORDER = 16


def fit_radiation(hydro, tol: float = 0.02, max_order: int = MAX_ORDER, a_inf: float | None = None,
                  warn_miss: bool = True) -> RadiationStateSpace:
    """:func:`fit_radiation_uncached` memoised on the heave data (a few fits per process); its
    warnings are repeated on every call, and a fit that misses ``tol`` is reported with its
    order and error unless ``warn_miss`` is False (the caller then reports it)."""
    import hashlib

    a, b, _, _ = hydro.heave()
    h = hashlib.sha1()
    for arr in (hydro.omega, a, b, hydro.added_mass_inf, np.array([tol, max_order, np.nan if a_inf is None else a_inf])):
        h.update(np.ascontiguousarray(arr, float).tobytes())
    key = h.hexdigest()
    if key not in _FIT_CACHE:
        if len(_FIT_CACHE) > 32:
            _FIT_CACHE.clear()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            _FIT_CACHE[key] = (fit_radiation_uncached(hydro, tol, max_order, a_inf), caught)
    fit, caught = _FIT_CACHE[key]
    for item in caught:
        warnings.warn(item.message, stacklevel=2)
    if warn_miss and not fit.meets_tolerance:
        warnings.warn(f"radiation fit: {fit.miss()}", stacklevel=2)
    return fit


def fit_radiation_uncached(hydro, tol: float = 0.02, max_order: int = MAX_ORDER,
                           a_inf: float | None = None) -> RadiationStateSpace:
    """Fit a stable, passive state-space model to K(iw) = B + iw(A - A_inf) over the data band.

    Orders 2..max_order are tried; the smallest whose error max|K_fit - K|/max|K| <= ``tol``
    and whose Re K_fit(iw) >= -1e-3 max|K| on [0.01 w_min, 100 w_max] is kept (else the most
    accurate passive one: ``meets_tolerance`` is False); negative B data (numerical noise) are fitted as 0. Above the band the fit also sees, at half weight,
    the power-law tail of B used by :func:`radiation_irf` and its Kramers-Kronig added mass. Unstable poles are reflected into the left half plane and
    the numerator refitted (under Re K >= 0 constraints if needed), so the model is always
    stable and, where the constraints can be met, passive.
    """
    check_range("fit.tol", tol, 0.0, 1.0, low_open=True)
    a, b, _, _ = hydro.heave()
    w = hydro.omega
    a_inf = added_mass_inf(hydro) if a_inf is None else float(a_inf)
    if np.min(b) < -NEGATIVE_DAMPING * np.max(b):
        f = w[b < -NEGATIVE_DAMPING * np.max(b)] / (2 * np.pi)
        warnings.warn(f"radiation fit: B(w) data reach {np.min(b):.3g} N s/m < 0 (unphysical; peak "
                      f"{np.max(b):.3g}) in {f.min():.3g}-{f.max():.3g} Hz; fitted as 0 there", stacklevel=3)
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
    ah, bh, ch = _real_modal_form(q, p, n)  # in sigma; then s = omega0*sigma
    return RadiationStateSpace(Ar=omega0 * ah, Br=omega0 * bh, Cr=k_scale * ch, a_inf=a_inf, omega0=omega0,
                               k_scale=k_scale, num=np.trim_zeros(p, "f"), den=q, error=err,
                               band=(float(w[0]), float(w[-1])), min_damping=min_re * k_scale,
                               passive=min_re >= -1e-3, tol=tol)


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
