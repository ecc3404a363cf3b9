"""Quintic Wendland kernel (Wendland 1995), support 2h, as used by DualSPHysics.

W(q) = aD*(1 - q/2)^4*(2q + 1), q = r/h, aD = 7/(4*pi*h^2) in 2D, 21/(16*pi*h^3) in 3D.
Its gradient is gradW = F(r)*r_vec with F = -5*aD/h^2*(1 - q/2)^3, so pair loops need no
division by r. The smoothing length is h = coefh*sqrt(dim)*dp. :func:`wendland` and
:func:`wendland_f` are pair functions as those of :mod:`pairs` (scalars in, scalar out).
"""

import math

from numba import njit


def smoothing_length(dp: float, coefh: float, dim: int) -> float:
    """h = coefh*sqrt(dim)*dp [m] (the DualSPHysics convention)."""
    return coefh * math.sqrt(dim) * dp


def alpha_d(h: float, dim: int) -> float:
    """Normalisation aD of the quintic Wendland kernel."""
    return 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h**3)


def gradient_constant(h: float, dim: int) -> float:
    """fk = -5*aD/h^2, the constant of :func:`wendland_f` [1/m^(dim+2)]."""
    return -5.0 * alpha_d(h, dim) / h**2


@njit(cache=True, inline="always")
def wendland(q, ad):
    """W(q) for q = r/h in [0, 2)."""
    t = 1.0 - 0.5 * q
    return ad * t * t * t * t * (2.0 * q + 1.0)


@njit(cache=True, inline="always")
def wendland_f(q, fk):
    """F(q) with gradW = F*r_vec; fk = -5*aD/h^2."""
    t = 1.0 - 0.5 * q
    return fk * t * t * t
