"""Axisymmetric (r-z) SPH: a heaving float of revolution in calm water as a 2D run.

Why r-z and not a 3D wedge. Both were weighed for Case130 at dp = 3 cm (tank radius
3.6 m, depth 1.5 m):

- a thin 3D wedge with rotationally periodic sides keeps the 3D equations, but its
  particles fill a sector whose width falls below dp near the axis: the rotated halo
  copies of a particle at r < dp/theta sit closer than dp to one another, an over-dense
  ring at r = 0 (the spurious jet or void the axis test looks for) unless the lattice is
  thinned there by hand; and it stays 3D in cost: a sector wide enough for the kernel
  at r = 3.6 m (theta ~ 4 deg) holds ~25k particles plus as many halo copies, each with
  ~300 neighbours (h/dp = 2.08);
- the r-z formulation has ~7k particles with ~36 neighbours each (h/dp = 1.70), ~50x
  less work per step, and its axis is a plain mirror plane.

So the r-z formulation is used. The x coordinate is the radius r >= 0, z is up.

Formulation (no swirl). Particle i is a ring of constant mass M_i = 2*pi*r0_i*m (m =
rho0*dp^2, r0_i its radius when created), volume V_i = M_i/rho_i and meridian area
A_i = V_i/(2*pi*r_i) = m*w_i/rho_i with w_i = r0_i/r_i. Kernel sums run over the meridian
half-plane, completed across the axis by mirror images (r -> -r, u_r -> -u_r): in a
swirl-free axisymmetric flow every field is even in r except u_r, which is odd, so the
mirrored fields are smooth through the axis and the 2D kernel sums stay complete there.
In cylindrical coordinates

    drho/dt = -rho*(1/r)*div(r*v)               (div, grad: planar r-z operators)
    dv/dt   = -grad p / rho + g                 (no hoop term in the pressure gradient)

The momentum equation keeps the planar SPH gradient of :mod:`physics` (its p_a + p_b form
is insensitive to the large hydrostatic background pressure; a hoop force p/r would have
to cancel it to a fraction of a percent near the axis), with neighbour masses m*w_b.
Continuity takes the divergence that is compatible with that gradient, i.e. the one for
which the pressure work of the two exactly balances the internal energy change:

    div_a v = sum_b A_b ((r_b/r_a)*v_b - v_a).grad_a W_ab       (r_b signed: mirror images
                                                                  have r < 0)

(the sum of r_b*v_b over a complete kernel is grad(r*v) to first order). The naive
alternative, the planar divergence plus a separate hoop term -rho*u_r/r, is not
compatible: tried here, it let the square lattice's settling noise grow into a jet on the
axis within 3 s of still water. The hoop parts of the artificial viscosity and of the
delta-SPH diffusion (both numerical regularisations, O(h)) are left out. The fluid force
on a boundary ring k is M_k*dv_k/dt; summed over a body its z component is the heave
force, its radial components cancel around each ring.

Near the axis. The divergence divides by r_a, so it amplifies the particles' noise where
r_a is small; weights and divergence use r >= r_min = dp/2, the radius of the first
column of particles. With dp/4 particles that wandered towards the axis opened a void
under the heaving float (Case130, dp = 0.05 m, at 6-8 s); with dp/2 the 26 s run is
clean (tests/test_sph_axisymmetric.py checks the axis at rest).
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
