"""Axisymmetric (r-z) SPH: a heaving float of revolution in calm water as a 2D run.

The x coordinate is the radius r >= 0, z is up. Particle i is a ring of mass
M_i = 2*pi*r0_i*m [kg] (m = rho0*dp^2 [kg/m], r0_i its radius when created, traded
between neighbours by :mod:`ringexchange`, split by :mod:`ringsplit`), with meridian area
A_i = m*w_i/rho_i, w_i = r0_i/r_i. Kernel sums run over the meridian half-plane, completed
across the axis by mirror images (r -> -r, u_r -> -u_r). The swirl-free weakly-compressible
equations (DualSPHysics, Crespo et al. 2015, Comput. Phys. Commun. 187, in cylindrical form)

    drho/dt = -rho*(1/r)*div(r*v),      dv/dt = -grad p / rho + g

use the planar SPH pressure gradient of :mod:`physics` (no hoop term) with neighbour masses
m*w_b, and the continuity compatible with it between real rings (the pair's pressure work
equals its internal energy change), blended below r_min = dp/2 into its on-axis limit
2 du/dr + dw/dz. The hoop terms of the artificial viscosity and the delta-SPH diffusion are
left out. The heave force on a body is the z sum of M_k dv_k/dt over its boundary rings.
dp is rounded so the hull's waterline falls on a cell face (:func:`waterline_dp`).

The formulation, the presets, the known limits (a quasi-static stiffness 3-4 % short, the
comparison with the 3D quarter domain, convergence in dp) and the commands that reproduce
them are in docs/axisymmetric.md.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def meridian_weights(src, pos, r0, r_min, w):
    """w[k] = r0/r of the real particle behind neighbour-view entry k (its mass per unit
    meridian area is m*w[k])."""
    for k in prange(src.shape[0]):
        i = src[k]
        w[k] = r0[i] / max(abs(pos[0, i]), r_min)


def ring_masses(particles, stop: int | None = None) -> np.ndarray:
    """Mass of each particle's ring, 2*pi*r0*m [kg] (of the first ``stop`` particles)."""
    return 2.0 * math.pi * particles.r0[:stop] * particles.mass


def waterline_dp(hull, dp: float) -> float:
    """dp [m] rounded so the hull's waterline radius R is a whole number of lattice cells,
    R/round(R/dp) (at least 2): the lattice puts its columns at r = (i + 1/2)*dp, so the
    face between the hull's outer column and the fluid's first one is then at R."""
    radius = float(hull.radius_at(0.0)[0]) or hull.max_radius
    return radius / max(2, round(radius / dp))


def pressure_work_imbalance(sim) -> tuple[float, float]:
    """Energy the pressure and continuity pair terms of the fluid make or destroy now [W]:
    sum_a M_a (v_a.dv_a/dt + p_a/rho_a^2 drho_a/dt) over the fluid-fluid pair terms (no
    viscosity, diffusion or walls), for the pairs between real rings and for the pairs with
    axis mirror images. A compatible scheme gives 0 (the pressure work balances the
    internal energy change, see the module doc); the mirror pairs do not (positive: the
    scheme feeds the flow). Numpy and a k-d tree: a diagnostic, not for every step."""
    from scipy.spatial import cKDTree

    from .kernels import gradient_constant, wendland_f
    from .physics import pressure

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


def why_not(scene) -> str | None:
    """Why a scene cannot run as an axisymmetric r-z tank (None if it can): the hull must
    be a surface of revolution, the float heave only, the water calm."""
    from ..hull import AxisymmetricHull

    if scene.waves is not None or scene.test not in ("forced_radiation", "free_decay"):
        return f"test {scene.test!r} has waves, which are not axisymmetric"
    if not isinstance(scene.device.hull, AxisymmetricHull):
        return "the hull is a mesh, not a surface of revolution (an axisymmetric hull profile)"
    if tuple(scene.device.dofs) != ("heave",):
        return f"the float moves in {list(scene.device.dofs)}; an axisymmetric run is heave only"
    return None
