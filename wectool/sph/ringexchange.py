"""Ring-mass exchange of the axisymmetric (r-z) mode: keeps the rings' masses matched to
their radii.

A particle of an r-z run is a ring of mass M = 2*pi*r0*m (see :mod:`axisymmetric`); its
meridian area is m*w/rho with w = r0/r. A ring carried towards the axis from r0 to r keeps
its volume, so in the meridian plane it should grow by w: a real ring stretches into a
thin tube along the axis. An isotropic particle of fixed smoothing length cannot: under
the heaving float the mean (streaming) flow and the particles' reordering bring rings from
r0 = 0.1-0.3 m to r = 0.02-0.1 m and the column on the axis fills with heavy rings (w up to
5 after 13 s of Case130, dp 0.03 m), each pushing its light neighbours w times harder than
they push it, until fluid is pressed into the float's bottom there (the failure of the
Case130 runs at 13.6-14.4 s without this exchange; with it the dp 0.04 m run goes to
18.75 s, where a cluster of heavy rings on the axis, w = 3-10, still breaks it; the ring
splitting of :mod:`ringsplit` removes such clusters, but jets on the axis still stop some
runs: see :mod:`axisymmetric`).

The exchange diffuses w between fluid neighbours and conserves the total mass exactly (to
round-off): a pair (a, b) trades ring radius at the rate

    dr0_a/dt = sum_b D_ab*dp^2*(r_a + r_b)*|F_ab|*(w_b - w_a),     F = (dW/dq)/(q h^2),

antisymmetric in (a, b) (r = max(r, r_min), the real particles' radii also for mirror
images); it is r*D*laplacian(w) to first order (Brookshaw's SPH Laplacian). The
diffusivity D_ab = ring_diffusion*h*c0*min(1, (h/r_ab)^2), r_ab the pair's mean radius,
acts where rings become heavy, within a few h of the axis, and vanishes as h -> 0 like
the delta-SPH density diffusion it resembles. Mass traded carries its donor's velocity
(the receiver's velocity relaxes towards it), so the vertical momentum sum(M*w_z) is
conserved too; the density and hence the pressure are unchanged: what moves is volume
between neighbours, which the particles then re-space around.
"""

from __future__ import annotations

import math

from numba import njit, prange

from .kernels import wendland_f
from .neighbours import cell_of, strip
from .physics import FK


@njit(cache=True, parallel=True)
def ring_exchange_rates(pos, vel, r0, nb, npos, src, start, lo, inv, ncx, ncy, ncz, slack, h, fk,
                        dp2, r_min, diffusivity, rate, momentum):
    """rate[a] = dr0_a/dt [m/s] and momentum[:, a] = d(r0_a*v_a)/dt [m^2/s^2] (r and z) of
    the fluid particles (a >= nb) from the exchange with their fluid neighbours (real and
    halo view entries, which may lie up to ``slack`` [m] from their cells,
    Simulation.cell_slack); diffusivity = ring_diffusion*h*c0 [m^2/s]."""
    nc = ncx * ncy * ncz
    h2x4, invh = 4.0 * h * h, 1.0 / h
    rc = 2.0 * h + slack  # cells searched
    reach = int(math.ceil(rc * inv - 1e-9))
    for i in prange(nb, pos.shape[1]):
        xi, yi, zi = pos[0, i], pos[1, i], pos[2, i]
        ri = max(xi, r_min)
        wi = r0[i] / ri
        ix, iy, iz = cell_of(xi, yi, zi, lo, inv, ncx, ncy, ncz)
        acc = du = dw = 0.0
        for cz in range(max(iz - reach, 0), min(iz + reach, ncz - 1) + 1):
            for cy in range(max(iy - reach, 0), min(iy + reach, ncy - 1) + 1):
                c_lo, c_hi = strip(xi, yi, zi, cy, cz, lo, inv, ncx, ncy, rc * rc)
                for blk in (1, 3):  # real fluid, fluid halo
                    for j in range(start[blk * nc + c_lo], start[blk * nc + c_hi]):
                        dx, dy, dz = xi - npos[0, j], yi - npos[1, j], zi - npos[2, j]
                        r2 = dx * dx + dy * dy + dz * dz
                        if r2 >= h2x4 or r2 < 1e-18:
                            continue
                        k = src[j]
                        rk = max(pos[0, k], r_min)
                        mean_r = max(0.5 * (ri + rk), h)
                        q = diffusivity * (h / mean_r) ** 2 * dp2 * (ri + rk) \
                            * -wendland_f(math.sqrt(r2) * invh, fk) * (r0[k] / rk - wi)
                        acc += q
                        d = k if q > 0.0 else i  # the donor: the mass carries its velocity
                        du += q * vel[0, d]
                        dw += q * vel[2, d]
        rate[i] = acc
        momentum[0, i] = du
        momentum[2, i] = dw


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
    ring_exchange_rates(p.pos, p.vel, p.r0, p.nb, nl.pos, nl.src, nl.start, *sim.grid.args()[:-1],
                        sim.cell_slack(), s.h, sim.cst[FK], s.dp * s.dp, sim.r_min,
                        s.ring_diffusion * s.h * sim.c0, sim.ring_rate, sim.ring_momentum)
    apply_ring_exchange(p.r0, p.vel, p.nb, sim.ring_rate, sim.ring_momentum, sim.dt)
