"""Ring-mass exchange of the axisymmetric (r-z) mode: keeps the rings' masses matched to
their radii.

A particle of an r-z run is a ring of mass M = 2*pi*r0*m (see :mod:`axisymmetric`); its
meridian area is m*w/rho with w = r0/r. A ring carried towards the axis from r0 to r keeps
its volume, so in the meridian plane it should grow by w: a real ring stretches into a
thin tube along the axis. An isotropic particle of fixed smoothing length cannot: under
the heaving float the mean (streaming) flow and the particles' reordering bring rings from
r0 = 0.1-0.3 m to r = 0.02-0.1 m and the column on the axis fills with heavy rings (w up to
5 after 13 s of Case130, dp 0.03 m), each pushing its light neighbours w times harder than
they push it, until fluid is pressed into the float's bottom there. The exchange evens w
out between neighbours; a cluster of heavy rings it cannot lighten is split by
:mod:`ringsplit`, and particle shifting (:mod:`shifting`) spreads rings of unequal weight
to the spacing of their areas (docs/axisymmetric.md).

The exchange diffuses w between fluid neighbours and conserves the total mass exactly (to
round-off): a pair (a, b) trades ring radius at the rate

    dr0_a/dt = sum_b D_ab*dp^2*(r_a + r_b)*|F_ab|*(w_b - w_a),     F = (dW/dq)/(q h^2),

antisymmetric in (a, b) (r = max(r, r_min), the real particles' radii also for mirror
images); it is r*D*laplacian(w) to first order (Brookshaw's SPH Laplacian). The
diffusivity D_ab = ring_diffusion*h*c0*min(1, (h/r_ab)^2), r_ab the pair's mean radius,
acts where rings become heavy, within a few h of the axis, and vanishes as h -> 0 like
the delta-SPH density diffusion it resembles. Pairs whose mean radius exceeds
``REACH``*h (where D has fallen to 1e-3 of its value at the axis) trade nothing, and a
target beyond ``REACH``*h + 2h skips its list: far from the axis a ring's w differs from 1
by its radial excursion over its radius, and a pair loop over the whole tank would spend
about a sixth of an r-z step on trades a thousand times weaker. Mass traded carries its
donor's velocity (the receiver's velocity relaxes towards it), so the vertical momentum
sum(M*w_z) is conserved too; the density and hence the pressure are unchanged: what moves
is volume between neighbours, which the particles then re-space around.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from wectool.sph.kernels import wendland_f
from wectool.sph.pairlist import sum_slots
from wectool.sph.physics import FK

REACH = 1.0 / math.sqrt(1e-3)  # [h] the mean pair radius beyond which pairs trade nothing


@njit(cache=True, parallel=True)
def ring_exchange_rates(vel, r0, nb, n, npos, src, fluid_halos, off, idx, h, fk, dp2, r_min, diffusivity,
                        bounds, rate, momentum):
    """rate[a] = dr0_a/dt [m/s] and momentum[:, a] = d(r0_a*v_a)/dt [m^2/s^2] (r and z) of
    the fluid particles (a >= nb) from the exchange with their fluid neighbours, over the
    interaction lists as in :func:`physics.interact` (the view's first n entries are the
    real particles; a real fluid pair b > a both ways, a fluid halo one-sided: its real
    particle sees a's image itself); diffusivity = ring_diffusion*h*c0 [m^2/s]; ``bounds``
    the runs of targets of the per-slot sums (:func:`pairlist.target_slots`); no trades
    between pairs of mean radius beyond REACH*h."""
    h2x4, invh = 4.0 * h * h, 1.0 / h
    reach = REACH * h
    slots = bounds.shape[0] - 1
    acc = np.zeros((slots, n - nb, 3))
    for slot in prange(slots):  # fixed runs of targets (pairlist.target_slots)
        mine = acc[slot]
        for i in range(nb + bounds[slot], nb + bounds[slot + 1]):
            xi, yi, zi = npos[0, i], npos[1, i], npos[2, i]
            ri = max(xi, r_min)
            if ri > reach + 2.0 * h:  # every partner's mean radius is beyond the reach
                continue
            wi = r0[i] / ri
            ar = du = dw = 0.0
            for e in range(off[i - nb], off[i - nb + 1]):
                jj = idx[e]
                if jj < nb or (n <= jj < fluid_halos):  # boundary entries, real or halo
                    continue
                j = np.uint64(jj)
                dx, dy, dz = xi - npos[0, j], yi - npos[1, j], zi - npos[2, j]
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= h2x4 or r2 < 1e-18:
                    continue
                k = src[j]
                rk = max(npos[0, k], r_min)
                mean_r = max(0.5 * (ri + rk), h)
                if mean_r > reach:
                    continue
                q = diffusivity * (h / mean_r) ** 2 * dp2 * (ri + rk) \
                    * -wendland_f(math.sqrt(r2) * invh, fk) * (r0[k] / rk - wi)
                d = k if q > 0.0 else i  # the donor: the mass carries its velocity
                ar += q
                du += q * vel[0, d]
                dw += q * vel[2, d]
                if jj < n:  # a real partner: the opposite trade
                    mine[jj - nb, 0] -= q
                    mine[jj - nb, 1] -= q * vel[0, d]
                    mine[jj - nb, 2] -= q * vel[2, d]
            mine[i - nb, 0] += ar
            mine[i - nb, 1] += du
            mine[i - nb, 2] += dw
    total = sum_slots(acc)
    for k in prange(n - nb):
        rate[nb + k] = total[k, 0]
        momentum[0, nb + k] = total[k, 1]
        momentum[2, nb + k] = total[k, 2]


@njit(cache=True, parallel=True)
def apply_ring_exchange(r0, vel, nb, rate, momentum, dt):
    """Advance the ring radii r0 and the velocities over dt [s] by the exchange rates (the
    new velocity is the new momentum over the new mass: conservative to round-off)."""
    for i in prange(nb, r0.shape[0]):
        r_new = r0[i] + dt * rate[i]
        vel[0, i] = (r0[i] * vel[0, i] + dt * momentum[0, i]) / r_new
        vel[2, i] = (r0[i] * vel[2, i] + dt * momentum[2, i]) / r_new
        r0[i] = r_new


def exchange_ring_mass(sim) -> None:
    """One time step of ring-mass exchange for the run ``sim`` (after the step's neighbour
    update; ``sim.dt`` is the step)."""
    p, s, nl = sim.particles, sim.settings, sim.neighbours
    nl.refresh(p)  # the view's positions (the mirror images across the axis) for this state
    ring_exchange_rates(p.vel, p.r0, p.nb, p.n, nl.pos, nl.src, nl.fluid_halos, *nl.pairs, s.h, sim.cst[FK],
                        s.dp * s.dp, sim.r_min, s.ring_diffusion * s.h * sim.c0, nl.slots,
                        sim.ring_rate, sim.ring_momentum)
    apply_ring_exchange(p.r0, p.vel, p.nb, sim.ring_rate, sim.ring_momentum, sim.dt)
