"""Particle storage: flat structure-of-arrays, boundary particles first, then fluid.

Layout. Vectors are stored as (3, n) float64 arrays so that each component is one
contiguous array (``pos[0]`` is all x). 2D runs live in the x-z plane with y = 0, so one
compiled kernel serves 2D and 3D. The first ``nb`` particles are boundary particles
(group id >= 1, one id per named boundary group), the rest are fluid (group 0). The runner
re-sorts both blocks by cell at every pair-list build (:mod:`pairlist`), so neighbours are
close in memory; ``ids`` keeps each particle's original index for output.

Precision. Positions stay float64: a 7-digit float32 position in a 10 m tank resolves
only ~1 micron, and the time integration of x += v*dt with dt ~ 1e-5 s loses steps of
1e-8 m in float32. The interaction arithmetic is only pair differences (r_ab ~ dp), for
which float32 would suffice; but float32 copies of the neighbour arrays (half the memory
traffic of the pair loop) are no faster (271 vs 258 ms CPU per evaluation of the
300k-particle 3D dam break): the kernel is bound by candidate tests, square roots and
divisions, not by bandwidth, so float32 does not pay off and everything is float64.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def take_columns(a, perm):
    """a[:, perm] of a 2D array as a new C-contiguous array (numpy's fancy take along
    the second axis of a (3, n) array is several times slower)."""
    out = np.empty((a.shape[0], perm.shape[0]), a.dtype)
    for i in prange(perm.shape[0]):
        k = perm[i]
        for d in range(a.shape[0]):
            out[d, i] = a[d, k]
    return out


def append_copies(a: np.ndarray, parents: np.ndarray) -> np.ndarray:
    """a with copies of its last-axis entries ``parents`` appended (a new contiguous array)."""
    return np.ascontiguousarray(np.concatenate([a, a[..., parents]], axis=-1))


@dataclass
class Particles:
    """Per-particle state. ``mass`` is common to all particles: rho0*dp^dim [kg].

    In an axisymmetric (r-z) run each particle is a ring: x is the radius r, ``r0`` the
    radius it was created at (then traded between fluid neighbours, see :mod:`ringexchange`),
    its ring mass 2*pi*r0*mass, and its mass per unit meridian area (what the planar kernel
    sums weigh) mass*r0/r (see :mod:`axisymmetric`).
    """

    pos: np.ndarray  # (3, n) position [m]
    vel: np.ndarray  # (3, n) velocity [m/s]
    rho: np.ndarray  # (n,) density [kg/m^3]
    group: np.ndarray  # (n,) int32, 0 = fluid, >= 1 = boundary group
    ghost: np.ndarray  # (3, n) vector from a boundary particle to its mDBC ghost node [m]
    ref: np.ndarray  # (3, n) reference (initial) position, for prescribed / rigid motion [m]
    ids: np.ndarray  # (n,) int64 original index
    nb: int  # number of boundary particles (stored first)
    mass: float
    r0: np.ndarray | None = None  # (n,) axisymmetric runs: ring mass / (2*pi*mass) [m]

    @property
    def n(self) -> int:
        return self.rho.shape[0]

    @property
    def nf(self) -> int:
        return self.n - self.nb

    @property
    def fluid(self) -> slice:
        return slice(self.nb, self.n)

    @property
    def boundary(self) -> slice:
        return slice(0, self.nb)

    def permute(self, perm: np.ndarray) -> None:
        """Reorder all particles by ``perm`` (which must keep boundary first)."""
        for name in ("pos", "vel", "ghost", "ref"):
            setattr(self, name, take_columns(getattr(self, name), perm))
        for name in ("rho", "group", "ids", "r0"):
            if getattr(self, name) is not None:
                setattr(self, name, getattr(self, name)[perm])

    def append(self, parents: np.ndarray) -> None:
        """Append copies of the particles ``parents`` (fluid: the copies end the fluid block)."""
        for name in ("pos", "vel", "ghost", "ref", "rho", "group", "ids", "r0"):
            if getattr(self, name) is not None:
                setattr(self, name, append_copies(getattr(self, name), parents))

    def in_group(self, group: int) -> np.ndarray:
        """Indices of the particles of one group (current order)."""
        return np.flatnonzero(self.group == group)
