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

Periodic and symmetry planes are neighbour-view halos (see :mod:`neighbours`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit, prange

from wectool.sph.kernels import wendland, wendland_f
from wectool.sph.physics import AD, AXI, FK, H, MASS, RHO0

DET_MIN = 1e-5
CHUNK = 256


@njit(cache=True, inline="always")
def _solve4(a, rhs):
    """Solve a 4x4 system in place by Gaussian elimination with partial pivoting;
    returns the determinant (0 if singular)."""
    det = 1.0
    for c in range(4):
        p = c
        for r in range(c + 1, 4):
            if abs(a[r, c]) > abs(a[p, c]):
                p = r
        if a[p, c] == 0.0:
            return 0.0
        if p != c:
            det = -det
            for k in range(4):
                a[c, k], a[p, k] = a[p, k], a[c, k]
            rhs[c], rhs[p] = rhs[p], rhs[c]
        det *= a[c, c]
        for r in range(c + 1, 4):
            f = a[r, c] / a[c, c]
            for k in range(c, 4):
                a[r, k] -= f * a[c, k]
            rhs[r] -= f * rhs[c]
    for c in range(3, -1, -1):
        s = rhs[c]
        for k in range(c + 1, 4):
            s -= a[c, k] * rhs[k]
        rhs[c] = s / a[c, c]
    return det


@njit(cache=True, parallel=True)
def mdbc_density(pos, ghost, active, nb, npos, nrho, nw, off, idx, cst, dim, rho):
    """mDBC: overwrite rho[b] of the active boundary particles b < nb (see module doc) from
    the fluid entries within 2h of their ghost nodes among the candidates
    idx[off[b]:off[b + 1]] of the ghost list (:mod:`pairlist`); axisymmetric runs weigh
    neighbour j by nw[j] (:mod:`axisymmetric`)."""
    h, m, fk, ad, rho0 = cst[H], cst[MASS], cst[FK], cst[AD], cst[RHO0]
    axi = cst[AXI] != 0.0
    h2x4, invh = 4.0 * h * h, 1.0 / h
    for chunk in prange((nb + CHUNK - 1) // CHUNK):
        a = np.empty((4, 4))
        rhs = np.empty(4)
        for b in range(chunk * CHUNK, min(nb, (chunk + 1) * CHUNK)):
            if not active[b]:
                continue
            xg, yg, zg = pos[0, b] + ghost[0, b], pos[1, b] + ghost[1, b], pos[2, b] + ghost[2, b]
            a[:, :] = 0.0
            rhs[:] = 0.0
            for e in range(off[b], off[b + 1]):
                j = np.uint64(idx[e])  # unsigned: no negative-index wraparound
                dx, dy, dz = npos[0, j] - xg, npos[1, j] - yg, npos[2, j] - zg
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= h2x4:
                    continue
                q = np.sqrt(r2) * invh
                v = m * nw[j] / nrho[j] if axi else m / nrho[j]
                w = wendland(q, ad) * v
                f = -wendland_f(q, fk) * v  # grad_g W(x_g - x_j) = -f*(x_j - x_g)
                gx, gy, gz = f * dx, f * dy, f * dz
                a[0, 0] += w
                a[0, 1] += dx * w
                a[0, 2] += dy * w
                a[0, 3] += dz * w
                a[1, 0] += gx
                a[2, 0] += gy
                a[3, 0] += gz
                a[1, 1] += gx * dx
                a[1, 2] += gx * dy
                a[1, 3] += gx * dz
                a[2, 1] += gy * dx
                a[2, 2] += gy * dy
                a[2, 3] += gy * dz
                a[3, 1] += gz * dx
                a[3, 2] += gz * dy
                a[3, 3] += gz * dz
                rhs[0] += w * nrho[j]
                rhs[1] += gx * nrho[j]
                rhs[2] += gy * nrho[j]
                rhs[3] += gz * nrho[j]
            if a[0, 0] <= 0.0:
                continue
            shepard = rhs[0] / a[0, 0]
            if dim == 2:  # x-z plane: decouple the y row and column
                a[2, :] = 0.0
                a[:, 2] = 0.0
                a[2, 2] = 1.0
                rhs[2] = 0.0
            if abs(_solve4(a, rhs)) >= DET_MIN:
                r = rhs[0] - (ghost[0, b] * rhs[1] + ghost[1, b] * rhs[2] + ghost[2, b] * rhs[3])
            else:
                r = shepard
            rho[b] = max(r, rho0)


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
