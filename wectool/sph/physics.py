"""Weakly-compressible SPH interactions: continuity, delta-SPH, momentum, Tait EOS.

For a target particle a and neighbours b within 2h (r_ab = x_a - x_b, v_ab = v_a - v_b,
gradW_ab = F(r)*r_ab with F from :mod:`kernels`, m the common particle mass):

  drho_a/dt = sum_b m*v_ab.gradW_ab + D_a
  D_a       = 2*delta*h*c0*sum_b psi_ab * (r_ba.gradW_ab)/(r_ab^2 + eta^2) * m/rho_b
              psi_ab = rho_b - rho_a                  (Molteni & Colagrossi 2009)
              psi_ab = (rho_b - rho_a) - (rho_b^H - rho_a^H),  rho_b^H - rho_a^H
                     = rho0*g.(x_b - x_a)/c0^2        (Fourtakas et al. 2019)
              applied between fluid particles only
  dv_a/dt   = -sum_b m*((p_a + p_b)/(rho_a*rho_b) + Pi_ab)*gradW_ab + g
  Pi_ab     = -alpha*c0*mu_ab/rho_ab if v_ab.r_ab < 0, mu_ab = h*v_ab.r_ab/(r_ab^2 + eta^2)
  p         = B*((rho/rho0)^7 - 1),  B = c0^2*rho0/7      (Tait),  eta^2 = 0.01*h^2

A boundary target only sees fluid neighbours: its continuity sum is the DBC density
equation, and m*dv_a/dt (without g) is the force the fluid exerts on that boundary
particle; summed over a group it is the fluid force on that wall or body (exactly minus
the force the group exerts on the fluid, by the antisymmetry of the pair terms).
The sound speed is c0 everywhere (densities stay within ~1 % of rho0).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .kernels import alpha_d, wendland_f
from .neighbours import NeighbourList, cell_of, strip
from .settings import Settings

# indices into the constants vector handed to the kernels
H, MASS, FK, RHO0, B, C0, ALPHA, DELTA2HC, ETA2, GZ, FOURTAKAS, AD, AXI, RMIN = range(14)


def constants(s: Settings, c0: float) -> np.ndarray:
    """Flat float64 vector of the constants the kernels need (one compiled signature)."""
    h = s.h
    ad = alpha_d(h, s.dim)
    c = np.zeros(14)
    c[[H, MASS, FK, RHO0, B, C0, ALPHA, DELTA2HC, ETA2, GZ, FOURTAKAS, AD, AXI, RMIN]] = (
        h, s.mass, -5.0 * ad / h**2, s.rho0, c0 * c0 * s.rho0 / 7.0, c0, s.alpha,
        2.0 * s.delta * h * c0, 0.01 * h * h, -s.gravity, float(s.diffusion == "fourtakas"), ad,
        float(s.axisymmetric), 0.25 * s.dp)
    return c


@njit(cache=True, inline="always")
def tait(rho, rho0, b):
    """Tait equation of state, gamma = 7: pressure [Pa] from density."""
    x = rho / rho0
    x2 = x * x
    return b * (x2 * x2 * x2 * x - 1.0)


def pressure(rho, s: Settings, c0: float):
    """Tait pressure [Pa] of an array of densities (numpy, for output)."""
    return c0 * c0 * s.rho0 / 7.0 * ((np.asarray(rho) / s.rho0) ** 7 - 1.0)


@njit(cache=True, parallel=True)
def gather_density(src, rho, k0, k1, cst, copy, nrho, npres):
    """Copy (if ``copy``) densities into the neighbour view entries k0..k1 and evaluate
    their pressure."""
    for k in prange(k0, k1):
        r = rho[src[k]]
        if copy:
            nrho[k] = r
        npres[k] = tait(r, cst[RHO0], cst[B])


def refresh_density(nl: NeighbourList, rho, cst, boundary_only=False) -> None:
    gather_density(nl.src, rho, 0, nl.nb if boundary_only else nl.src.shape[0], cst,
                   not nl.aliased, nl.rho, nl.p)


@njit(cache=True, parallel=True)
def interact(pos, vel, rho, nb, npos, nvel, nrho, npres, nw, start, lo, inv, ncx, ncy, ncz, reach,
             cst, ace, drho, viscmax, nfluid):
    """One fused pass over all targets: continuity + delta-SPH + momentum + viscosity.

    Axisymmetric runs (cst[AXI] = 1, :mod:`axisymmetric`): neighbour j weighs m*nw[j], its
    mass per unit meridian area, and continuity takes the cylindrical divergence
    (1/r_a) div(r v): v_b is replaced by (x_b/x_a)*v_b (x_a >= cst[RMIN]) in the
    continuity sum (not in the viscosity).

    Writes ace (3, n) [m/s^2, no gravity], drho (n,) [kg/m^3/s], viscmax (n,) = max |mu_ab|
    [m/s] for the viscous time-step limit and nfluid (n,) = fluid neighbours within 2h.
    """
    h, m, fk, rho0, b = cst[H], cst[MASS], cst[FK], cst[RHO0], cst[B]
    c0, alpha, d2hc, eta2, gz, fourtakas = cst[C0], cst[ALPHA], cst[DELTA2HC], cst[ETA2], \
        cst[GZ], cst[FOURTAKAS]
    h2x4, invh = 4.0 * h * h, 1.0 / h
    nc = ncx * ncy * ncz
    hydro = fourtakas * rho0 * gz / (c0 * c0)  # rho^H_b - rho^H_a = hydro*(z_b - z_a)
    axi, rmin = cst[AXI] != 0.0, cst[RMIN]
    for i in prange(pos.shape[1]):
        xi, yi, zi = pos[0, i], pos[1, i], pos[2, i]
        ui, vi, wi = vel[0, i], vel[1, i], vel[2, i]
        rhoi = rho[i]
        invri = 1.0 / rhoi
        inv_xi = 1.0 / max(xi, rmin) if axi else 0.0
        pri = tait(rhoi, rho0, b) * invri  # p_a/rho_a
        ix, iy, iz = cell_of(xi, yi, zi, lo, inv, ncx, ncy, ncz)
        first_block = 1 if i < nb else 0  # boundary targets see the fluid block only
        ax = ay = az = dr = vmax = 0.0
        cnt = 0
        for cz in range(max(iz - reach, 0), min(iz + reach, ncz - 1) + 1):
            for cy in range(max(iy - reach, 0), min(iy + reach, ncy - 1) + 1):
                c_lo, c_hi = strip(xi, yi, zi, cy, cz, lo, inv, ncx, ncy, h2x4)
                for blk in range(first_block, 2):
                    for j in range(start[blk * nc + c_lo], start[blk * nc + c_hi]):
                        dx, dy, dz = xi - npos[0, j], yi - npos[1, j], zi - npos[2, j]
                        r2 = dx * dx + dy * dy + dz * dz
                        if r2 >= h2x4 or r2 < 1e-18:
                            continue
                        f = m * wendland_f(math.sqrt(r2) * invh, fk)  # m*F(r)
                        if axi:
                            f *= nw[j]
                        du, dv, dw = ui - nvel[0, j], vi - nvel[1, j], wi - nvel[2, j]
                        vr = du * dx + dv * dy + dw * dz
                        rhoj = nrho[j]
                        invrj = 1.0 / rhoj
                        inv_r2 = 1.0 / (r2 + eta2)
                        if axi:  # cylindrical divergence: v_b -> (x_b/x_a) v_b
                            sb = npos[0, j] * inv_xi
                            dr += f * ((ui - sb * nvel[0, j]) * dx + (wi - sb * nvel[2, j]) * dz)
                        else:
                            dr += f * vr
                        coef = pri * invrj + npres[j] * invrj * invri  # (p_a + p_b)/(rho_a rho_b)
                        if vr < 0.0:
                            mu = h * vr * inv_r2
                            coef -= alpha * c0 * mu * 2.0 / (rhoi + rhoj)
                            vmax = max(vmax, -mu)
                        coef *= f
                        ax -= coef * dx
                        ay -= coef * dy
                        az -= coef * dz
                        if blk == 1:
                            cnt += 1
                            if first_block == 0:
                                psi = rhoj - rhoi + hydro * dz  # dz = z_a - z_b
                                dr -= d2hc * psi * f * r2 * inv_r2 * invrj
        ace[0, i], ace[1, i], ace[2, i] = ax, ay, az
        drho[i] = dr
        viscmax[i] = vmax
        nfluid[i] = cnt
