"""Boundary conditions: DBC, mDBC and prescribed boundary motion.

DBC (Crespo et al. 2007): boundary particles obey the continuity equation over their fluid
neighbours (in :func:`physics.interact`) and keep their prescribed motion; their density
is kept >= rho0, so walls push and never suck.

mDBC (English et al. 2022): each boundary particle b carries the vector g_b to its ghost
node x_g = x_b + g_b, its mirror image across the boundary interface (dp/2 outside the
innermost boundary layer, i.e. on the geometric wall). At x_g the density and its gradient
come from a first-order corrected SPH interpolation over fluid particles j (V_j = m/rho_j):

    [ sum V W          sum V (x_j - x_g)^T W     ] [rho_g     ]   [ sum m W     ]
    [ sum V gradW      sum V gradW (x_j - x_g)^T ] [grad rho_g] = [ sum m gradW ]

(4x4 in 3D, 3x3 in 2D), falling back to the Shepard value sum m W / sum V W when the
matrix is near singular (|det| < 1e-5: too few fluid neighbours), and extrapolated back:
rho_b = rho_g + (x_b - x_g).grad rho_g, again kept >= rho0. Boundary particles with no
fluid within 2h keep their density; nobody sees them.

The sums and the solve are :func:`pairs.ghost_sums` and :func:`pairs.ghost_extrapolation`;
:func:`mdbc_density` is the CPU loop over the boundary particles. Periodic and symmetry
planes are neighbour-view halos (see :mod:`neighbours`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit, prange

from wectool.sph.kernels import wendland, wendland_f
from wectool.sph.pairs import AD, AXI, FK, MASS, RHO0, H, clear_ghost_sums, ghost_extrapolation, ghost_sums, support

CHUNK = 256


@njit(cache=True, parallel=True)
def mdbc_density(pos, ghost, active, nb, npos, nrho, nw, off, idx, cst, dim, rho):
    """mDBC: overwrite rho[b] of the active boundary particles b < nb (see module doc) from
    the fluid entries within 2h of their ghost nodes among the candidates
    idx[off[b]:off[b + 1]] of the ghost list (:mod:`pairlist`); axisymmetric runs weigh
    neighbour j by nw[j] (:mod:`axisymmetric`)."""
    h, m, fk, ad, rho0 = cst[H], cst[MASS], cst[FK], cst[AD], cst[RHO0]
    axi = cst[AXI] != 0.0
    h2x4, invh = support(h)
    for chunk in prange((nb + CHUNK - 1) // CHUNK):
        a = np.empty((4, 4))
        rhs = np.empty(4)
        for b in range(chunk * CHUNK, min(nb, (chunk + 1) * CHUNK)):
            if not active[b]:
                continue
            xg, yg, zg = pos[0, b] + ghost[0, b], pos[1, b] + ghost[1, b], pos[2, b] + ghost[2, b]
            clear_ghost_sums(a, rhs)
            for e in range(off[b], off[b + 1]):
                j = np.uint64(idx[e])  # unsigned: no negative-index wraparound
                dx, dy, dz = npos[0, j] - xg, npos[1, j] - yg, npos[2, j] - zg
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= h2x4:
                    continue
                q = math.sqrt(r2) * invh
                v = m * nw[j] / nrho[j] if axi else m / nrho[j]
                ghost_sums(a, rhs, dx, dy, dz, wendland(q, ad) * v, -wendland_f(q, fk) * v, nrho[j])
            if a[0, 0] <= 0.0:
                continue
            rho[b] = max(ghost_extrapolation(a, rhs, dim, ghost[0, b], ghost[1, b], ghost[2, b]), rho0)


@dataclass
class PrescribedMotion:
    """Rigid translation of one boundary group: x = x_ref + displacement(t).

    ``displacement(t)`` and ``velocity(t)`` return (3,) arrays [m], [m/s]. Used as a
    runner hook; a wavemaker paddle is one of these.
    """

    group: int
    displacement: Callable[[float], np.ndarray]
    velocity: Callable[[float], np.ndarray]

    def __call__(self, sim, t: float, dt: float) -> None:
        p = sim.particles
        idx = sim.group_index(self.group)
        p.pos[:, idx] = p.ref[:, idx] + np.asarray(self.displacement(t), float)[:, None]
        p.vel[:, idx] = np.asarray(self.velocity(t), float)[:, None]
