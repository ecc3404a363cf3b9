"""Particle shifting (Lind et al. 2012, Fickian form; the DualSPHysics ``Shifting`` option):
fluid particles are moved a little down the gradient of the particle concentration, so
that they stay evenly spread for the volumes they carry.

For a fluid particle a with neighbours b within 2h (V_b = m_b/rho_b, the boundary
particles included; gradW_ab = F(r)*r_ab, see :mod:`kernels`):

    grad C_a = sum_b V_b gradW_ab,        div r_a = -sum_b V_b r_ab.gradW_ab
    delta r_a = -A*h*|v_a|*dt*grad C_a    (A = ``Settings.shifting``, 2 in DualSPHysics)

applied after each time step, except near the free surface, where grad C points into the
fluid and the shift would lift the rows below the surface into it. Which rows those are
depends on h/dp, so the threshold on div r comes from the lattice itself
(:func:`free_surface_div`): below a flat surface on the dp lattice each row has its (div r,
|grad C|*dp), and every row down to the last whose gradient exceeds INTERIOR_GRADIENT is
left alone, the threshold half-way between that row's div r and the next one's: in 2D
1.92 at h/dp = 1.41 (DualSPHysics' 2D default), 1.86 at 1.70 (coefh 1.2, the default here)
and 1.95 at the axisymmetric presets' 2.12; in 3D 2.85 at 1.73 and 2.96 at 2.12. A lower
threshold (DualSPHysics' 2D 1.5, or 1.75 at h/dp 2.12) shifts the second or third row
(|grad C| 0.15/dp and 0.03/dp at 2.12) up into the surface: the water's centre of mass
rises, a fixed float's load creeps up and a free float drifts up (Case130 scaled to 100 N,
r-z, dp 0.0489 m: 2.0 mm by 23 s with 1.75, 1.2 mm with 1.95, the rest of it going with
the delta-SPH density diffusion). Near a wall the boundary particles fill the kernel, so
a fluid particle that has come closer than the lattice spacing is moved back out.

Why it matters most in the axisymmetric mode: a ring's meridian area there is m*w_b/rho_b
with w = r0/r (see :mod:`axisymmetric`), and rings with w from 0.3 to 2 lie side by side
near the axis at the spacing of rings of w = 1. The pressure force's p_a + p_b form then
sees sum_b V_b gradW != 0: the background pressure pushes a light ring away from its heavy
neighbours, into the float's bottom or the floor (see docs/axisymmetric.md). Shifting
moves the rings to the spacing their areas ask for, the heavy ones further apart, which is
where that sum vanishes.

The concentration gradient is taken from the neighbour view of the step's last force
evaluation (the symplectic corrector's, at the predicted state), as DualSPHysics does; the
pair lists bound it (a pair is only counted within 2h, see :mod:`pairlist`), and the
displacement since the last build is checked at the next neighbour update as any other.
A pair's part of the sums is :func:`pairs.concentration_terms`; the interaction pass
(:func:`physics.interact`) sums them with its own.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit, prange

from wectool.sph.generator import lattice
from wectool.sph.kernels import gradient_constant, wendland_f

INTERIOR_GRADIENT = 0.005  # |grad C|*dp below this on the lattice: a row whose kernel the surface no longer cuts


@functools.lru_cache(maxsize=None)
def free_surface_div(dim: int, h_over_dp: float) -> float:
    """The div r below which a fluid particle is at or next to the free surface and is not
    shifted: half-way between the div r of the last row below a flat surface on the dp
    lattice whose |grad C|*dp exceeds INTERIOR_GRADIENT and the row under it (the Wendland
    kernel's lattice sums in units of dp, unit volumes; see the module doc)."""
    h = h_over_dp
    reach = int(math.ceil(2.0 * h))
    depth = 4 * reach + 8  # rows of the lattice, at z = -1/2, -3/2, ...
    sites = lattice((-reach, -reach, -depth), (reach, reach, 0.0), 1.0, dim, origin=(-0.5, -0.5, 0.0))
    fk = gradient_constant(h, dim)
    rows = []
    for k in range(2 * reach + 2):
        d = np.array([0.0, 0.0, -0.5 - k]) - sites
        r = np.linalg.norm(d, axis=1)
        near = (r > 0.0) & (r < 2.0 * h)
        f = wendland_f(r[near] / h, fk)  # gradW = f*r_vec
        rows.append((-(f * r[near] ** 2).sum(), abs((f * d[near, 2]).sum())))
    inner = next(k for k, (_, grad) in enumerate(rows) if k > 0 and grad < INTERIOR_GRADIENT)
    return 0.5 * (rows[inner - 1][0] + rows[inner][0])


@njit(cache=True, parallel=True)
def apply_shift(pos, vel, nb, grad, divr, coef, threshold):
    """pos_a -= coef*|v_a|*grad C_a for the fluid particles with div r_a >= threshold
    (coef = A*h*dt [m*s]); returns the largest shift [m]."""
    n = pos.shape[1]
    largest = np.zeros(n - nb)
    for k in prange(n - nb):
        if divr[k] < threshold:
            continue
        i = nb + k
        speed = math.sqrt(vel[0, i] ** 2 + vel[1, i] ** 2 + vel[2, i] ** 2)
        d = coef * speed
        s2 = 0.0
        for c in range(3):  # (2D runs: y = 0 everywhere, so grad C has no y part)
            dc = d * grad[c, k]
            pos[c, i] -= dc
            s2 += dc * dc
        largest[k] = math.sqrt(s2)
    return largest.max() if n > nb else 0.0


def shift_particles(sim, dt: float) -> float:
    """Shift the fluid particles of ``sim`` after a step of ``dt`` [s] by the concentration
    gradient of its last force evaluation (``sim.shift_grad``, ``sim.shift_divr``, see the
    module); returns the largest shift [m]."""
    p, s = sim.particles, sim.settings
    if sim.shift_divr.shape[0] != p.n - p.nb:
        raise RuntimeError(f"shifting: the concentration gradient holds {sim.shift_divr.shape[0]} fluid particles, "
                           f"the state {p.n - p.nb}: evaluate the forces (with shifting on) before shifting")
    return apply_shift(p.pos, p.vel, p.nb, sim.shift_grad, sim.shift_divr, s.shifting * s.h * dt,
                       free_surface_div(s.dim, round(s.h / s.dp, 6)))
