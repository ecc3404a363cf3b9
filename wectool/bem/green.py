"""Green functions of linear water-wave radiation/diffraction, and their panel integrals.

Conventions: SI units, z up, still water at z = 0, complex amplitudes of exp(+i*omega*t),
so outgoing waves go as exp(i*(omega*t - k*R)).  K = omega^2/g.

The source potential is G(x, xi) = 1/r + (images) + wave part; the solver uses -G/(4*pi).

* Rankine part: 1/r over a flat polygon exactly (Hess & Smith 1964 / Newman 1986 edge
  formula: sum_i q_i*L_i - z*Omega, gradient -sum_i nu_i*L_i - Omega*n).
* Infinite depth (Wehausen & Laitone 1960 eq. 13.17):
      G = 1/r + 1/r1 + 2K [W0(KR, Kv) - i*pi*exp(Kv)*J0(KR)],   v = z + zeta,
      W0(X, Y) = PV int_0^inf exp(tY) J0(tX)/(t - 1) dt.
  W0 solves dW0/dY = W0 + 1/rho (rho = sqrt(X^2 + Y^2)), hence the reference formula
      W0(X, Y) = exp(Y) W0(X, 0) - int_0^|Y| exp(Y + s)/sqrt(X^2 + s^2) ds,
      W0(X, 0) = -pi/2 (H0(X) + Y0(X))   (Struve H0, Bessel Y0),
  which builds a table of the regular parts of W0 and dW0/dX for rho < 20 (bicubic
  interpolation); beyond, the asymptotic expansion
      W0 ~ -pi exp(Y) Y0(X) - sum_n n! P_n(-Y/rho) / rho^(n+1).
* Finite depth h (Wehausen & Laitone eq. 13.18):
      G = 1/r + 1/r2 + sum_{i=1..4} [1/r_i + PV int_0^inf P(k) exp(k v_i) J0(kR) dk] + imag,
      v_i = {z+zeta, -z-zeta-4h, z-zeta-2h, zeta-z-2h},  P(k) = T(k) - 1,
      T(k) = (k + nu)/((k - nu) - (k + nu) exp(-2kh)),
  and P(k) = c/(k - m0) + (2nu - c)(1 - exp(-beta k))/k + sum_j a_j exp(-b_j k): the pole
  term is the deep function at wavenumber m0, the second has a closed form (logarithm),
  the smooth rest is a least-squares exponential fit (each term a Rankine image). The
  basis terms depend on the depth only (integrated over the panels once); per frequency
  only the pole terms (``finite_pole``, deep table at m0) and the coefficients change.
  John's (1950) eigenfunction series (``john_series``) is the independent check (it loses
  accuracy for k h > ~10 through the cancellation in m0^2 - nu^2).
"""

from __future__ import annotations

import ctypes
import math
import os
from pathlib import Path

import numpy as np
from numba import njit, prange
from numba.extending import get_cython_function_address

_dbl1 = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_double, ctypes.c_int)
_dbl2 = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_int)
_cs = "scipy.special.cython_special"
_j0 = _dbl1(get_cython_function_address(_cs, "j0"))
_j1 = _dbl1(get_cython_function_address(_cs, "j1"))
_y0 = _dbl1(get_cython_function_address(_cs, "y0"))
_y1 = _dbl1(get_cython_function_address(_cs, "y1"))
_struve = _dbl2(get_cython_function_address(_cs, "struve"))
_expi = _dbl1(get_cython_function_address(_cs, "__pyx_fuse_1expi"))

EULER = 0.5772156649015329


@njit(cache=True)
def hankel_bessel(nu, x):
    """(J_nu(x), Y_nu(x)) for x >= 20 from Hankel's asymptotic expansion (A&S 9.2.5-10),
    error below 1e-11 there."""
    mu = 4.0 * nu * nu
    p = 1.0
    q = 0.0
    term = 1.0
    for k in range(1, 13):
        term *= (mu - (2 * k - 1) ** 2) / (k * 8.0 * x)
        if k % 2 == 1:
            q += term if (k // 2) % 2 == 0 else -term
        else:
            p += -term if (k // 2) % 2 == 1 else term
    chi = x - (0.5 * nu + 0.25) * math.pi
    amp = math.sqrt(2.0 / (math.pi * x))
    c, s = math.cos(chi), math.sin(chi)
    return amp * (p * c - q * s), amp * (p * s + q * c)


# --------------------------------------------------------------------------------------
# Rankine source over a flat polygon
# --------------------------------------------------------------------------------------
@njit(cache=True)
def rankine_panel(p, verts, normal):
    """int 1/|p - xi| dS over the flat polygon ``verts`` (4, 3) (a triangle repeats its last
    vertex), counter-clockwise about ``normal``. Returns (phi, grad_p(3))."""
    zn = (p[0] - verts[0, 0]) * normal[0] + (p[1] - verts[0, 1]) * normal[1] + (p[2] - verts[0, 2]) * normal[2]
    size = 0.0
    for i in range(4):
        for k in range(3):
            size = max(size, abs(verts[i, k] - verts[0, k]))
    phi = 0.0
    g = np.zeros(3)
    for i in range(4):
        a = verts[i]
        b = verts[(i + 1) % 4]
        e0, e1, e2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        d = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        if d <= 1e-12 * size:
            continue
        t0, t1, t2 = e0 / d, e1 / d, e2 / d
        # outward in-plane edge normal nu = t x n
        n0 = t1 * normal[2] - t2 * normal[1]
        n1 = t2 * normal[0] - t0 * normal[2]
        n2 = t0 * normal[1] - t1 * normal[0]
        ra = math.sqrt((p[0] - a[0]) ** 2 + (p[1] - a[1]) ** 2 + (p[2] - a[2]) ** 2)
        rb = math.sqrt((p[0] - b[0]) ** 2 + (p[1] - b[1]) ** 2 + (p[2] - b[2]) ** 2)
        den = ra + rb - d
        if den <= 1e-14 * (ra + rb + d):
            continue  # field point on the edge line segment: the edge term is 0 * log
        lg = math.log((ra + rb + d) / den)
        q = (a[0] - p[0]) * n0 + (a[1] - p[1]) * n1 + (a[2] - p[2]) * n2
        phi += q * lg
        g[0] -= n0 * lg
        g[1] -= n1 * lg
        g[2] -= n2 * lg
    om = 0.0
    if abs(zn) > 1e-10 * size:
        A0, A1, A2 = verts[0, 0] - p[0], verts[0, 1] - p[1], verts[0, 2] - p[2]
        la = math.sqrt(A0 * A0 + A1 * A1 + A2 * A2)
        for k in range(1, 3):
            B0, B1, B2 = verts[k, 0] - p[0], verts[k, 1] - p[1], verts[k, 2] - p[2]
            C0, C1, C2 = verts[k + 1, 0] - p[0], verts[k + 1, 1] - p[1], verts[k + 1, 2] - p[2]
            lb = math.sqrt(B0 * B0 + B1 * B1 + B2 * B2)
            lc = math.sqrt(C0 * C0 + C1 * C1 + C2 * C2)
            num = A0 * (B1 * C2 - B2 * C1) + A1 * (B2 * C0 - B0 * C2) + A2 * (B0 * C1 - B1 * C0)
            dd = (la * lb * lc + (A0 * B0 + A1 * B1 + A2 * B2) * lc + (A0 * C0 + A1 * C1 + A2 * C2) * lb
                  + (B0 * C0 + B1 * C1 + B2 * C2) * la)
            om -= 2.0 * math.atan2(num, dd)
    phi -= zn * om
    for k in range(3):
        g[k] -= om * normal[k]
    return phi, g


# --------------------------------------------------------------------------------------
# Infinite depth: reference W0 and the table of its regular part
# --------------------------------------------------------------------------------------
TABLE_RHO = 20.0  # table for rho < TABLE_RHO, asymptotic expansion beyond
TABLE_STEP = 0.04
_N_ASYM = 12
_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)


@njit(cache=False)
def _w0_reference(X, Y, glx, glw):
    """W0 and dW0/dX from the Struve/Bessel line Y = 0 and an integral in Y (exact to ~1e-12)."""
    a = -Y
    if X <= 0.0:
        if a <= 0.0:
            return np.inf, 0.0
        return -math.exp(Y) * _expi(a, 0), 0.0
    f0 = -0.5 * math.pi * (_struve(0.0, X, 0) + _y0(X, 0))
    df0 = -1.0 + 0.5 * math.pi * (_struve(1.0, X, 0) + _y1(X, 0))
    U = math.asinh(a / X)
    rho = math.sqrt(X * X + Y * Y)
    # int_0^U exp(Y + X sinh u) (1, sinh u) du, graded toward u = U (width 1/rho there)
    n = 24
    s0 = 0.0
    s1 = 0.0
    for k in range(n):
        wa = U * ((n - k) / n) ** 3
        wb = U * ((n - k - 1) / n) ** 3
        ua, ub = U - wa, U - wb
        hlf = 0.5 * (ub - ua)
        mid = 0.5 * (ub + ua)
        for q in range(glx.shape[0]):
            u = mid + hlf * glx[q]
            su = math.sinh(u)
            e = math.exp(Y + X * su) * glw[q] * hlf
            s0 += e
            s1 += e * su
    w0 = math.exp(Y) * f0 - s0
    dI = s1 - a / (X * rho) if a > 0.0 else 0.0
    w0x = math.exp(Y) * df0 - dI
    return w0, w0x


@njit(cache=True)
def _singular(X, Y, ej0, ej1):
    """S = exp(Y)[J0 log(rho - Y) + rho] and dS/dX, the non-smooth part of W0 at the
    origin, from ej0 = exp(Y) J0(X) and ej1 = exp(Y) J1(X)."""
    rho = math.sqrt(X * X + Y * Y)
    ey = math.exp(Y)
    lg = math.log(rho - Y)
    s = ej0 * lg + ey * rho
    if rho > 0.0:
        sx = -ej1 * lg + ej0 * X / (rho * (rho - Y)) + ey * X / rho
    else:
        sx = 0.0
    return s, sx


@njit(cache=False, parallel=True)
def _build_table(xs, ys, glx, glw):
    nx, ny = xs.shape[0], ys.shape[0]
    T = np.empty((nx, ny, 4))
    for i in prange(nx):
        for j in range(ny):
            X, Y = xs[i], ys[j]
            ej0 = math.exp(Y) * _j0(X, 0)
            ej1 = math.exp(Y) * _j1(X, 0)
            T[i, j, 2] = ej0
            T[i, j, 3] = ej1
            if X == 0.0 and Y == 0.0:
                T[i, j, 0] = math.log(2.0) - EULER
                T[i, j, 1] = 0.0  # never used at rho = 0 exactly
                continue
            w0, w0x = _w0_reference(X, Y, glx, glw)
            s, sx = _singular(X, Y, ej0, ej1)
            T[i, j, 0] = w0 + s
            T[i, j, 1] = w0x + sx
    return T


def _cache_path() -> Path:
    base = os.environ.get("WECTOOL_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "wectool")
    return Path(base) / f"green_deep_r{TABLE_RHO:g}_h{TABLE_STEP:g}_v2.npz"


def deep_table():
    """T[n, n, 4]: regular parts of W0 and dW0/dX, exp(Y) J0(X) and exp(Y) J1(X) on the
    uniform grid X = i*TABLE_STEP, Y = -j*TABLE_STEP (interleaved for cache locality).

    Built once (about a second on two cores) and cached under ~/.cache/wectool
    (WECTOOL_CACHE overrides)."""
    global _TABLE
    if _TABLE is not None:
        return _TABLE
    path = _cache_path()
    n = int(round(TABLE_RHO / TABLE_STEP)) + 4  # margin for the 4x4 stencil
    xs = np.arange(n) * TABLE_STEP
    if path.is_file():
        with np.load(path) as f:
            T = f["T"]
    else:
        T = _build_table(xs, -xs, _GL_X, _GL_W)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(path.name + f".{os.getpid()}.tmp.npz")
            np.savez(tmp, T=T)
            os.replace(tmp, path)
        except OSError:
            pass
    _TABLE = np.ascontiguousarray(T)
    return _TABLE


_TABLE = None


@njit(cache=True)
def _cubic_weights(t):
    """Lagrange weights of the 4 points -1, 0, 1, 2 at t in [0, 1]."""
    return (-t * (t - 1.0) * (t - 2.0) / 6.0, (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
            -(t + 1.0) * t * (t - 2.0) / 2.0, (t + 1.0) * t * (t - 1.0) / 6.0)


@njit(cache=True)
def _interp4(T, fx, fy):
    """Bicubic Lagrange interpolation of the 4 tables T[i, j, :] at fractional grid indices
    (fx, fy); in the first cell the stencil is shifted inward (one-sided)."""
    ix = int(fx)
    iy = int(fy)
    if ix < 1:
        ix = 1
    if iy < 1:
        iy = 1
    wx0, wx1, wx2, wx3 = _cubic_weights(fx - ix)
    wy0, wy1, wy2, wy3 = _cubic_weights(fy - iy)
    r0 = r1 = r2 = r3 = 0.0
    for a in range(4):
        wa = wx0 if a == 0 else (wx1 if a == 1 else (wx2 if a == 2 else wx3))
        i = ix - 1 + a
        for b in range(4):
            w = wa * (wy0 if b == 0 else (wy1 if b == 1 else (wy2 if b == 2 else wy3)))
            j = iy - 1 + b
            r0 += w * T[i, j, 0]
            r1 += w * T[i, j, 1]
            r2 += w * T[i, j, 2]
            r3 += w * T[i, j, 3]
    return r0, r1, r2, r3


@njit(cache=True)
def deep_w0(X, Y, T):
    """(W0, dW0/dX, exp(Y) J0(X), exp(Y) J1(X)) at X >= 0, Y <= 0 (not both 0)."""
    if X < TABLE_RHO and Y > -TABLE_RHO:
        a, b, ej0, ej1 = _interp4(T, X / TABLE_STEP, -Y / TABLE_STEP)
        s, sx = _singular(X, Y, ej0, ej1)
        return a - s, b - sx, ej0, ej1
    rho = math.sqrt(X * X + Y * Y)
    # asymptotic expansion: -pi e^Y Y0(X) - sum_n n! P_n(mu)/rho^(n+1), mu = -Y/rho
    ey = math.exp(Y)
    if X >= TABLE_RHO:
        jx0, yx0 = hankel_bessel(0.0, X)
        jx1, yx1 = hankel_bessel(1.0, X)
    else:  # |Y| >= TABLE_RHO: exp(Y) < 3e-9, the oscillatory terms are negligible
        jx0 = yx0 = jx1 = yx1 = 0.0
    w0 = -math.pi * ey * yx0
    w0x = math.pi * ey * yx1
    mu = -Y / rho
    p_prev, p = 0.0, 1.0  # P_{n-1}, P_n
    dp = 0.0  # P_n'
    fact = 1.0
    rn = 1.0 / rho
    for n in range(_N_ASYM):
        # P'_{n+1} = (n+1) P_n + mu P'_n
        dp_next = (n + 1) * p + mu * dp
        w0 -= fact * p * rn
        w0x += fact * X * rn / (rho * rho) * dp_next
        p_next = ((2 * n + 1) * mu * p - n * p_prev) / (n + 1)
        p_prev, p, dp = p, p_next, dp_next
        fact *= n + 1
        rn /= rho
    return w0, w0x, ey * jx0, ey * jx1


@njit(cache=True)
def deep_wave(R, v, K, T):
    """Wave part 2K[W0 - i pi e^{Kv} J0(KR)] and its R-derivative; the z-derivative is
    K*wave + 2K/r1 (r1 the free-surface image distance). Returns (g, g_R)."""
    X = K * R
    Y = K * v
    w0, w0x, ej0, ej1 = deep_w0(X, Y, T)
    g = complex(2.0 * K * w0, -2.0 * math.pi * K * ej0)
    gr = complex(2.0 * K * K * w0x, 2.0 * math.pi * K * K * ej1)
    return g, gr


# --------------------------------------------------------------------------------------
# Finite depth
# --------------------------------------------------------------------------------------
N_EXP = 28
# dimensionless fit grid kappa = k h and exponents b_j / h (depth independent)
_KAPPA = np.concatenate([np.geomspace(1e-5, 1e-1, 60), np.linspace(0.1, 20.0, 400)[1:],
                         np.geomspace(20.0, 5e3, 200)[1:]])
_BT = np.geomspace(2e-4, 30.0, N_EXP)
_FIT_W = 1.0 / np.sqrt(1.0 + (_KAPPA / 20.0) ** 2)  # uniform up to kh = 20, then ~ dk/k
_FIT_PINV = np.linalg.pinv(np.exp(-np.outer(_KAPPA, _BT)) * _FIT_W[:, None], rcond=1e-13)


def finite_depth_fit(omega: float, depth: float, g: float = 9.81):
    """Coefficients of the finite-depth decomposition for one frequency.

    Returns (m0, c, beta, a[N_EXP], b[N_EXP]) with P(k) ~ c/(k - m0)
    + (2 nu - c)(1 - exp(-beta k))/k + sum_j a_j exp(-b_j k) (see the module docstring);
    beta = h and b_j = h * _BT[j] depend on the depth only, so basis integrals can be reused
    across frequencies. The weighted least-squares fit uses a fixed pseudo-inverse.
    """
    from wectool.domain.waves import wavenumber

    h = depth
    nu = omega**2 / g
    m0 = float(wavenumber(omega, h, g))
    c = (m0 + nu) ** 2 / (2 * nu + 2 * h * (m0**2 - nu**2))
    beta = h
    k = _KAPPA / h
    close = np.abs(k - m0) < 1e-6 * m0
    k = np.where(close, k + 2e-6 * m0, k)  # Q is smooth: a tiny shift avoids 0/0 at the pole
    e2 = np.exp(-2 * k * h)
    D = (k - nu) - (k + nu) * e2
    P = (2 * nu + (k + nu) * e2) / D
    Q = P - c / (k - m0) - (2 * nu - c) * (-np.expm1(-beta * k)) / k
    a = _FIT_PINV @ (Q * _FIT_W)
    return m0, c, beta, a, _BT * h


@njit(cache=True)
def _image_heights(z, zeta, h, i):
    """v_i and dv_i/dz of the four finite-depth image terms."""
    if i == 0:
        return z + zeta, 1.0
    if i == 1:
        return -z - zeta - 4.0 * h, -1.0
    if i == 2:
        return z - zeta - 2.0 * h, 1.0
    return zeta - z - 2.0 * h, -1.0


@njit(cache=True)
def finite_pole(R, z, zeta, h, m0, c, T, i0, i1):
    """Pole part sum_{i0 <= i < i1} c [W0(m0 R, m0 v_i) - i pi e^{m0 v_i} J0(m0 R)] and its
    R- and z-derivatives (frequency dependent); i = 0 is the near (free-surface) image,
    1..3 the smooth bottom images."""
    g = 0j
    gr = 0j
    gz = 0j
    fac = c / (2.0 * m0)
    for i in range(i0, i1):
        v, sg = _image_heights(z, zeta, h, i)
        w, wr = deep_wave(R, v, m0, T)  # = 2 m0 [...]
        g += fac * w
        gr += fac * wr
        gz += sg * fac * (m0 * w + 2.0 * m0 / math.sqrt(R * R + v * v))
    return g, gr, gz


@njit(cache=True)
def finite_basis(R, z, zeta, h, beta, b, out):
    """Frequency-independent basis terms of the finite-depth wave part, summed over the
    four image heights: out[0] = log((beta - v + r_b)/(-v + r_v)) (coefficient 2nu - c),
    out[1 + j] = 1/|(R, v - b_j)| (coefficient a_j); out[:, 0:3] = value, d/dR, d/dz."""
    for k in range(out.shape[0]):
        out[k, 0] = 0.0
        out[k, 1] = 0.0
        out[k, 2] = 0.0
    for i in range(4):
        v, sg = _image_heights(z, zeta, h, i)
        rv = math.sqrt(R * R + v * v)
        rb = math.sqrt(R * R + (beta - v) ** 2)
        out[0, 0] += math.log((beta - v + rb) / (-v + rv))
        out[0, 1] += R / (rb * (beta - v + rb)) - R / (rv * (-v + rv))
        out[0, 2] += sg * (-1.0 / rb + 1.0 / rv)
        for j in range(b.shape[0]):
            dv = v - b[j]
            r = math.sqrt(R * R + dv * dv)
            r3 = r * r * r
            out[1 + j, 0] += 1.0 / r
            out[1 + j, 1] -= R / r3
            out[1 + j, 2] -= sg * dv / r3


def finite_wave(R, z, zeta, depth, omega, g=9.81):
    """Finite-depth wave part of G at one point pair (everything but 1/r, 1/r2 and the four
    1/r_i), with its R- and z-derivatives: pole part + fitted basis."""
    m0, c, beta, a, b = finite_depth_fit(omega, depth, g)
    nu = omega**2 / g
    gp, grp, gzp = finite_pole(R, z, zeta, depth, m0, c, deep_table(), 0, 4)
    out = np.zeros((1 + len(b), 3))
    finite_basis(R, z, zeta, depth, beta, b, out)
    coef = np.concatenate([[2 * nu - c], a])
    return gp + coef @ out[:, 0], grp + coef @ out[:, 1], gzp + coef @ out[:, 2]


def finite_depth_green(x, xi, depth, omega, g=9.81):
    """Full finite-depth G(x, xi) (point values, for checks), exp(+i omega t)."""
    R = math.hypot(x[0] - xi[0], x[1] - xi[1])
    z, zeta, h = x[2], xi[2], depth
    rank = 1 / math.hypot(R, z - zeta) + 1 / math.hypot(R, z + zeta + 2 * h)
    rank += sum(1 / math.hypot(R, _image_heights(z, zeta, h, i)[0]) for i in range(4))
    return rank + finite_wave(R, z, zeta, depth, omega, g)[0]


def deep_green(x, xi, omega, g=9.81):
    """Full infinite-depth G(x, xi) (point values, for checks), exp(+i omega t)."""
    R = math.hypot(x[0] - xi[0], x[1] - xi[1])
    K = omega**2 / g
    r = math.hypot(R, x[2] - xi[2])
    r1 = math.hypot(R, x[2] + xi[2])
    return 1 / r + 1 / r1 + deep_wave(R, x[2] + xi[2], K, deep_table())[0]


def john_series(R, z, zeta, omega, depth, g=9.81, n_terms=200):
    """John's (1950) eigenfunction series for finite depth, exp(+i omega t): the
    independent reference for R > 0 (converges like exp(-n pi R/h))."""
    from scipy.optimize import brentq
    from scipy.special import j0 as J0
    from scipy.special import k0 as K0
    from scipy.special import y0 as Y0

    from wectool.domain.waves import wavenumber

    h = depth
    nu = omega**2 / g
    m0 = float(wavenumber(omega, h, g))
    c0 = (m0**2 - nu**2) / (h * (m0**2 - nu**2) + nu)
    G = -2 * np.pi * c0 * np.cosh(m0 * (z + h)) * np.cosh(m0 * (zeta + h)) * (Y0(m0 * R) + 1j * J0(m0 * R))
    for n in range(1, n_terms + 1):
        f = lambda m: m * np.tan(m * h) + nu  # noqa: E731
        lo, hi = (n - 0.5) * np.pi / h + 1e-12, n * np.pi / h
        mn = brentq(f, lo + 1e-14 / h, hi)
        cn = (mn**2 + nu**2) / (h * (mn**2 + nu**2) - nu)
        G = G + 4 * cn * np.cos(mn * (z + h)) * np.cos(mn * (zeta + h)) * K0(mn * R)
    return G
