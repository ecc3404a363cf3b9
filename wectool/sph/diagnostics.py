"""Diagnostics of an axisymmetric (r-z) run, in numpy: not for every step.

``pressure_work_imbalance``: the power [W] the fluid-fluid pressure and continuity pair terms
make or destroy, sum_a M_a (v_a.dv_a/dt + p_a/rho_a^2 drho_a/dt), between real rings and with
the axis mirror images; a compatible scheme gives 0 between real rings (docs/axisymmetric.md).
"""

from __future__ import annotations

import numpy as np

from wectool.sph.axisymmetric import ring_masses
from wectool.sph.kernels import gradient_constant, wendland_f
from wectool.sph.physics import pressure


def pressure_work_imbalance(sim) -> tuple[float, float]:
    """Energy the pressure and continuity pair terms of the fluid make or destroy now [W]:
    sum_a M_a (v_a.dv_a/dt + p_a/rho_a^2 drho_a/dt) over the fluid-fluid pair terms (no
    viscosity, diffusion or walls), for the pairs between real rings and for the pairs with
    axis mirror images. A compatible scheme gives 0 (the pressure work balances the
    internal energy change, see the module doc); the mirror pairs do not (positive: the
    scheme feeds the flow). Numpy and a k-d tree: a diagnostic, not for every step."""
    from scipy.spatial import cKDTree

    s, p = sim.settings, sim.particles
    h, m, r_min = s.h, s.mass, sim.r_min
    fk = gradient_constant(h, 2)
    r, z = p.pos[0, p.nb:], p.pos[2, p.nb:]
    u, w, rho = p.vel[0, p.nb:], p.vel[2, p.nb:], p.rho[p.nb:]
    pres, r0, rings = pressure(rho, s, sim.c0), p.r0[p.nb:], ring_masses(p)[p.nb:]
    weight = r0 / np.maximum(r, r_min)
    targets = cKDTree(np.c_[r, z])
    out = []
    for sign in (1.0, -1.0):  # the real rings, then their images r -> -r, u -> -u
        pairs = targets.query_ball_tree(cKDTree(np.c_[sign * r, z]), 2.0 * h)
        a = np.repeat(np.arange(len(r)), [len(q) for q in pairs])
        b = np.concatenate([np.asarray(q, np.int64) for q in pairs]) if len(a) else a
        if sign > 0:
            a, b = a[a != b], b[a != b]
        dx, dz = r[a] - sign * r[b], z[a] - z[b]
        f = wendland_f(np.hypot(dx, dz) / h, fk)  # gradW = f*r_vec
        mw = m * weight[b]
        coef = (pres[a] + pres[b]) / (rho[a] * rho[b]) * f
        inv = 1.0 / np.maximum(r[a], r_min)
        ta, sb = r[a] * inv, sign * r[b] * inv
        ub = sign * u[b]
        blend = 2.0 * (u[a] - ub) * dx + (w[a] - w[b]) * dz
        div = (ta * u[a] - sb * ub) * dx + (ta * w[a] - sb * w[b]) * dz + (1.0 - ta) * blend
        power = rings[a] * mw * (-coef * (u[a] * dx + w[a] * dz) + pres[a] / rho[a] ** 2 * f * div)
        out.append(float(power.sum()))
    return out[0], out[1]
