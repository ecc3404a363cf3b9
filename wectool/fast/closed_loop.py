"""The heave equation with the fitted radiation state space and a PI PTO as an LTI system.

State (z, v, xi): (M + A_inf) v' = -K_hs z - b_lin v - Cr xi + k_pto z + b_pto v + F,
xi' = Ar xi + Br v. Its poles decide the stability of a gain pair; its characteristic
polynomial in (k_pto, b_pto) feeds the vectorised Routh test of the gain studies.
"""

from __future__ import annotations

import numpy as np

from wectool.fast.radiation import RadiationStateSpace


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
