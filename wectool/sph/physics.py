"""Weakly-compressible SPH interactions: continuity, delta-SPH, momentum, Tait EOS.

For a target particle a and neighbours b within 2h (r_ab = x_a - x_b, v_ab = v_a - v_b,
gradW_ab = F(r)*r_ab with F from :mod:`kernels`, m the common particle mass):

  drho_a/dt = sum_b m*v_ab.gradW_ab + D_a
  D_a       = 2*delta*h*c0*sum_b psi_ab * (r_ba.gradW_ab)/(r_ab^2 + eta^2) * m/rho_b
              psi_ab = rho_b - rho_a                  (Molteni & Colagrossi 2009)
              psi_ab = (rho_b - rho_a) - (rho_b^H - rho_a^H)  (Fourtakas et al. 2019),
              rho_b^H - rho_a^H = rho0*g.(x_b - x_a)/c0^2*((rho0/rho_a)^5 + (rho0/rho_b)^5)/2
              applied between fluid particles only. The hydrostatic difference is the
              Tait one, drho^H/dz = rho0*g_z/c0^2*(rho0/rho)^5, to second order over the pair
              (the linear rho0*g.(x_b - x_a)/c0^2 is 5 % too steep at 1 m depth, c0 =
              10 sqrt(g h): the diffusion then drives the hydrostatic column, most where the
              kernel is cut by the floor and the surface, and the water never comes to rest)
  dv_a/dt   = -sum_b m*((p_a + p_b)/(rho_a*rho_b) + Pi_ab)*gradW_ab + g
  Pi_ab     = -alpha*c0*mu_ab/rho_ab if v_ab.r_ab < 0, mu_ab = h*v_ab.r_ab/(r_ab^2 + eta^2)
              (alpha*visco_bound in fluid-boundary pairs, DualSPHysics' ViscoBoundFactor)
  p         = B*((rho/rho0)^7 - 1),  B = c0^2*rho0/7      (Tait),  eta^2 = 0.01*h^2

The artificial viscosity is a kinematic viscosity nu ~ alpha*h*c0/8 in 2D (alpha*h*c0/10 in
3D; 5e-3 m^2/s at dp 0.05 m, c0 38 m/s), thousands of times water's at a float's scale.
Between fluid and a wall it makes a Stokes layer: water flowing over a floor (2D, dp 0.01
m; tests/test_sph_core.py) loses 5.2 % of its momentum in 1.2 s, as a Stokes layer of
~nu/12 would (approaching pairs only feel it), and an oscillating body is damped by
rho*sqrt(omega*nu_eff/2) per unit area of wall the flow slides along, ~30 N s/m per m^2
for a float at 0.6 Hz and dp 0.05 m, a numerical damping that shrinks only as sqrt(dp).
visco_bound = 0 makes walls and bodies free-slip for it (the pressure term still holds the
fluid out); the channel's momentum is then conserved.

A boundary target only sees fluid neighbours: its continuity sum is the DBC density
equation, and m*dv_a/dt (without g) is the force the fluid exerts on that boundary
particle; summed over a group it is the fluid force on that wall or body (exactly minus
the force the group exerts on the fluid, by the antisymmetry of the pair terms).
The sound speed is c0 everywhere (densities stay within ~1 % of rho0).

The pair terms are the functions of :mod:`pairs` (tait, momentum, continuity, diffusion,
cylindrical_vr, axis_limit), written once; this module holds the constants vector they
read and the CPU loop that walks the pairs (:func:`interact`, numba prange over targets).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from wectool.sph.kernels import alpha_d, gradient_constant, wendland_f
from wectool.sph.neighbours import NeighbourList
from wectool.sph.pairlist import writes
from wectool.sph.pairs import (
    AD,
    ALPHA,
    AXI,
    C0,
    DELTA2HC,
    ETA2,
    FK,
    FOURTAKAS,
    GZ,
    MASS,
    RHO0,
    RMIN,
    VISCB,
    B,
    H,
    axis_limit,
    concentration_terms,
    continuity,
    cylindrical_vr,
    diffusion,
    fourtakas_k,
    hydrostatic_constant,
    momentum,
    support,
    tait,
    viscosity_constants,
)
from wectool.sph.settings import Settings


def constants(s: Settings, c0: float) -> np.ndarray:
    """Flat float64 vector of the constants the kernels need (one compiled signature)."""
    h = s.h
    ad = alpha_d(h, s.dim)
    c = np.zeros(15)
    c[[H, MASS, FK, RHO0, B, C0, ALPHA, DELTA2HC, ETA2, GZ, FOURTAKAS, AD, AXI, RMIN, VISCB]] = (
        h, s.mass, gradient_constant(h, s.dim), s.rho0, c0 * c0 * s.rho0 / 7.0, c0, s.alpha,
        2.0 * s.delta * h * c0, 0.01 * h * h, -s.gravity, float(s.diffusion == "fourtakas"), ad,
        float(s.axisymmetric), 0.5 * s.dp, s.visco_bound)
    return c


UNWEIGHTED = np.empty(0)  # the weights of group_sums that weigh every particle by 1


@njit(cache=True)
def group_sums(group, ace, nb, groups, weights):
    """(3, groups) sums of ace over the boundary particles 0..nb-1 by their group id, each
    weighed by weights[i] (``UNWEIGHTED``: by 1), added in particle order."""
    out = np.zeros((3, groups))
    weighed = weights.shape[0] > 0
    for i in range(nb):
        g = group[i]
        if weighed:
            for d in range(3):
                out[d, g] += weights[i] * ace[d, i]
        else:
            for d in range(3):
                out[d, g] += ace[d, i]
    return out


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
    """Densities and pressures of the view entries (only the boundary blocks, real and
    halo, if ``boundary_only``)."""
    nc = nl.grid.ncells
    ranges = ((0, nl.nb), (int(nl.start[2 * nc]), int(nl.start[3 * nc]))) if boundary_only \
        else ((0, nl.src.shape[0]),)
    for k0, k1 in ranges:
        if k1 > k0:
            gather_density(nl.src, rho, k0, k1, cst, not nl.aliased, nl.rho, nl.p)


# columns of a particle in the per-slot accumulators (one cache line)
_AX, _AY, _AZ, _DR, _VM, _CNT = range(6)


@njit(cache=True, parallel=True)
def interact(pos, vel, rho, nb, npos, nvel, nrho, npres, nw, src, flip, shift, fluid_halos, off,
             idx, cst, bounds, rows, acc, conc, ace, drho, viscmax, nfluid, gradient, grad, divr):
    """One fused, pair-symmetric pass: continuity + delta-SPH + momentum + viscosity, and
    with ``gradient`` the particle concentration's gradient for the shifting.

    Every pair term is evaluated once and applied to both particles (the pair terms are
    antisymmetric in r_ab, symmetric in v_ab.r_ab): fluid target a visits the fluid
    entries b > a (the view's first n entries are the real particles in state order, see
    :mod:`neighbours`), every boundary entry (real, or a halo whose real particle gets the
    reaction mirrored by its flip), and, one-sided, the fluid halos (their real particle
    sees a's image itself): the candidates idx[off[a - nb]:off[a - nb + 1]] of its
    interaction list (:mod:`pairlist`), of which those within 2h are pairs; view entries
    from ``fluid_halos`` on are fluid halos. Boundary targets do not loop: their sums are
    the reactions of the fluid-boundary pairs. Reactions go to per-slot accumulators, one per
    run of targets bounds[s] <= a - nb < bounds[s + 1] (:func:`pairlist.target_slots`),
    summed in slot order at the end: race-free, and the same sums on any number of threads.
    The accumulators are the caller's scratch: acc (slots, n, 8) and, with ``gradient``,
    conc (slots, n - nb, 4); a slot clears, and the sums read, only the rows it writes
    (``rows``, :func:`pairlist.slot_rows`).

    Axisymmetric runs (cst[AXI] = 1, :mod:`axisymmetric`): particle k weighs m*nw[k], its
    mass per unit meridian area, in the sums of its partners, and continuity takes the
    cylindrical divergence (1/r~_a) sum (r_a v_a - r_b v_b).gradW (r~ = max(r, cst[RMIN]),
    x_b as seen by a: a halo's reaction uses the image of a), blended below r_min with its
    on-axis limit 2 du/dr + dw/dz by the weight 1 - r_a/r~_a (not in the viscosity). The
    reaction a boundary ring k (radius r_k) gets from fluid ring a is weighed by
    sqrt(r~_a/r~_k), so the force on the ring, M_k*dv_k/dt, is that of the pair's ring of
    radius sqrt(r_a*r_k) (the ring integral of the 3D kernel, :mod:`axisymmetric`).

    With ``gradient``, also grad[:, a - nb] = grad C_a [1/m] and divr[a - nb] = div r_a of
    the fluid particles (:mod:`shifting`, the terms of :func:`pairs.concentration_terms`,
    V_b = m_b/rho_b over every entry, the reactions to real fluid partners only).

    Writes ace (3, n) [m/s^2, no gravity], drho (n,) [kg/m^3/s], viscmax (n,) = max |mu_ab|
    [m/s] for the viscous time-step limit and nfluid (n,) = fluid neighbours within 2h.
    """
    h, m, fk, rho0, b, d2hc, eta2 = cst[H], cst[MASS], cst[FK], cst[RHO0], cst[B], cst[DELTA2HC], \
        cst[ETA2]
    h2x4, invh = support(h)
    visc, visc_wall = viscosity_constants(cst)  # fluid-fluid, fluid-boundary pairs
    hydro = hydrostatic_constant(cst)
    n = pos.shape[1]
    axi, rmin = cst[AXI] != 0.0, cst[RMIN]
    slots = bounds.shape[0] - 1
    for slot in prange(slots):  # fixed runs of targets: the sums do not depend on the threads
        mine, mine_c = acc[slot], conc[slot]
        b0, b1, f0, f1 = rows[slot, 0], rows[slot, 1], rows[slot, 2], rows[slot, 3]
        mine[b0:b1] = 0.0  # (each slot clears the rows it writes, in its own thread)
        mine[f0:f1] = 0.0
        if gradient:
            mine_c[f0 - nb:f1 - nb] = 0.0
        for i in range(nb + bounds[slot], nb + bounds[slot + 1]):
            xi, yi, zi = pos[0, i], pos[1, i], pos[2, i]
            ui, vi, wi = vel[0, i], vel[1, i], vel[2, i]
            rhoi = rho[i]
            invri = 1.0 / rhoi
            pi = tait(rhoi, rho0, b)
            mi = m * nw[i] if axi else m
            ki = fourtakas_k(rho0, invri)
            inv_xi = 1.0 / max(xi, rmin) if axi else 0.0
            ta = xi * inv_xi  # r_a/max(r_a, r_min): 1 beyond r_min
            ax = ay = az = dr = vmax = gx = gy = gz = dv = 0.0
            cnt = 0
            for e in range(off[i - nb], off[i - nb + 1]):
                jj = idx[e]
                j = np.uint64(jj)  # unsigned: no negative-index wraparound per access
                dx, dy, dz = xi - npos[0, j], yi - npos[1, j], zi - npos[2, j]
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= h2x4 or r2 < 1e-18:
                    continue
                # real boundary, real fluid, boundary halo, fluid halo
                blk = 0 if jj < nb else (1 if jj < n else (2 if jj < fluid_halos else 3))
                fluid = (blk & 1) == 1
                f = wendland_f(math.sqrt(r2) * invh, fk)  # F(r)
                mj = m * nw[j] if axi else m
                uj, vj, wj = nvel[0, j], nvel[1, j], nvel[2, j]
                vr = (ui - uj) * dx + (vi - vj) * dy + (wi - wj) * dz
                rhoj = nrho[j]
                invrj = 1.0 / rhoj
                inv_r2 = 1.0 / (r2 + eta2)
                coef, mu = momentum(f, pi, npres[j], rhoi, rhoj, invri, invrj, vr, inv_r2,
                                    visc if fluid else visc_wall)
                vmax = max(vmax, -h * mu)
                ci = ck = vr  # v_ab.r_ab in the continuity of a and of b
                if axi:  # cylindrical divergence (see axisymmetric), for a and for b
                    lim = axis_limit(ui, wi, uj, wj, dx, dz)
                    ci = cylindrical_vr(ui, wi, uj, wj, dx, dz, ta, npos[0, j] * inv_xi, lim)
                    xa = xi if blk != 2 else flip[0, j] * xi + shift[0, j]  # x_a as b sees it
                    rb = pos[0, src[j]]
                    inv_rb = 1.0 / max(rb, rmin)
                    ck = cylindrical_vr(uj, wj, ui, wi, -dx, -dz, rb * inv_rb, xa * inv_rb, lim)
                ddiff = 0.0
                if fluid:
                    cnt += 1
                    ddiff = diffusion(rhoi, rhoj, ki, fourtakas_k(rho0, invrj), dz, f, r2, inv_r2, d2hc,
                                      hydro)
                ax -= mj * coef * dx
                ay -= mj * coef * dy
                az -= mj * coef * dz
                dr += continuity(mj, f, ci, ddiff, invrj)
                if gradient:
                    tx, ty, tz, td = concentration_terms(mj / rhoj, f, dx, dy, dz, r2)
                    gx += tx
                    gy += ty
                    gz += tz
                    dv -= td
                    if blk == 1:  # a real fluid partner: its own sums (halos see a's image)
                        tx, ty, tz, td = concentration_terms(mi / rhoi, f, dx, dy, dz, r2)
                        mine_c[jj - nb, 0] -= tx
                        mine_c[jj - nb, 1] -= ty
                        mine_c[jj - nb, 2] -= tz
                        mine_c[jj - nb, 3] -= td
                if blk == 3:
                    continue
                k = jj
                fx = fy = fz = mi * coef
                if axi and not fluid:  # a boundary ring: the pair's ring is sqrt(r_a r_b) (axisymmetric)
                    fx = fy = fz = mi * coef * math.sqrt(max(xi, rmin) * inv_rb)
                if blk == 2:  # a boundary halo: its real particle, mirrored
                    k = src[j]
                    fx *= flip[0, j]
                    fy *= flip[1, j]
                    fz *= flip[2, j]
                mine[k, _AX] += fx * dx
                mine[k, _AY] += fy * dy
                mine[k, _AZ] += fz * dz
                mine[k, _DR] += continuity(mi, f, ck, -ddiff, invri)
                mine[k, _VM] = max(mine[k, _VM], -h * mu)
                mine[k, _CNT] += 1.0
            mine[i, _AX] += ax
            mine[i, _AY] += ay
            mine[i, _AZ] += az
            mine[i, _DR] += dr
            mine[i, _VM] = max(mine[i, _VM], vmax)
            mine[i, _CNT] += cnt
            if gradient:
                mine_c[i - nb, 0] += gx
                mine_c[i - nb, 1] += gy
                mine_c[i - nb, 2] += gz
                mine_c[i - nb, 3] += dv
    for i in prange(n):
        ax = ay = az = dr = vmax = cnt = 0.0
        for t in range(acc.shape[0]):
            if not writes(rows, t, i):
                continue
            ax += acc[t, i, _AX]
            ay += acc[t, i, _AY]
            az += acc[t, i, _AZ]
            dr += acc[t, i, _DR]
            vmax = max(vmax, acc[t, i, _VM])
            cnt += acc[t, i, _CNT]
        ace[0, i], ace[1, i], ace[2, i] = ax, ay, az
        drho[i] = dr
        viscmax[i] = vmax
        nfluid[i] = int(cnt)
    if gradient:
        for k in prange(n - nb):
            gx = gy = gz = dv = 0.0
            for t in range(conc.shape[0]):
                if writes(rows, t, nb + k):
                    gx += conc[t, k, 0]
                    gy += conc[t, k, 1]
                    gz += conc[t, k, 2]
                    dv += conc[t, k, 3]
            grad[0, k], grad[1, k], grad[2, k] = gx, gy, gz
            divr[k] = dv
