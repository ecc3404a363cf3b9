"""Cell-linked-list neighbour search.

The domain is cut into cubic cells of edge 2h/reach (reach = 2: cells of size h). Every
step the particles are counting-sorted by the key ``block*ncells + cell`` (block 0 =
boundary, 1 = fluid), so the particles of a cell, and of a whole x-row of cells, are one
contiguous index range ``start[key] .. start[key_end]``. A pair loop therefore visits
(2*reach + 1)^2 contiguous x-strips (3D; 2*reach + 1 in 2D) instead of (2*reach + 1)^3
cells and allocates nothing per pair.

The sorted "neighbour view" (``NeighbourList``) also holds halo particles: periodic images
and symmetry-plane mirrors of the real particles near those planes. Each view entry k is
an affine image of a real particle: ``pos = flip*pos[src] + shift``, ``vel = flip*vel[src]``
(flip = -1 on a mirrored axis). Halos have blocks of their own (2 = boundary halo, 3 =
fluid halo; ``start`` has 4*ncells + 1 entries), so the view's first n entries are the real
particles in the state's order: view index == particle index, which the pair-symmetric
loop of :func:`physics.interact` relies on. The view and its pair lists (:mod:`pairlist`:
the candidates within 2h + skin) are rebuilt when a particle has moved more than skin/2
since the last build, and refilled from the state at every force evaluation; in between
an entry may lie as far as its displacement since the build from the cell it is sorted in
(a cell search widens its strips by that slack, ``Simulation.cell_slack``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from wectool.sph.axisymmetric import meridian_weights
from wectool.sph.particles import Particles, take_columns


@dataclass
class CellGrid:
    """Axis-aligned box [lo, lo + shape*size] cut into cells of edge ``size`` [m]."""

    lo: np.ndarray  # (3,)
    size: float
    shape: tuple  # (ncx, ncy, ncz); ncy = 1 in 2D
    reach: int  # neighbour cells searched on each side

    @classmethod
    def around(cls, lo, hi, h: float, reach: int, dim: int) -> "CellGrid":
        size = 2.0 * h / reach
        lo = np.array(lo, dtype=float)
        hi = np.array(hi, dtype=float)
        n = [max(1, math.ceil((hi[a] - lo[a]) / size)) for a in range(3)]
        if dim == 2:
            lo[1], n[1] = -0.5 * size, 1
        return cls(lo, size, tuple(n), reach)

    @property
    def ncells(self) -> int:
        return self.shape[0] * self.shape[1] * self.shape[2]

    @property
    def hi(self) -> np.ndarray:
        return self.lo + self.size * np.array(self.shape)

    def args(self):
        """The grid as the flat arguments the kernels take."""
        return (self.lo, 1.0 / self.size, self.shape[0], self.shape[1], self.shape[2], self.reach)


@dataclass
class Periodic:
    """Periodic boundary on ``axis`` (0, 1, 2) between ``lo`` and ``hi`` [m]; every particle
    (boundaries too) must lie in [lo, hi) on that axis."""

    axis: int
    lo: float
    hi: float


@dataclass
class Symmetry:
    """Symmetry plane ``x[axis] = position``; the simulated half is on ``side`` (+1/-1)."""

    axis: int
    position: float
    side: int = 1


@dataclass
class NeighbourList:
    """Sorted neighbour view of the particles (real + halo) and its cell start array."""

    grid: CellGrid
    src: np.ndarray  # (m,) index of the real particle behind each entry
    flip: np.ndarray  # (3, m) +1/-1
    shift: np.ndarray  # (3, m) [m]
    start: np.ndarray  # (4*ncells + 1,) first entry of each (block, cell) key
    pos: np.ndarray  # (3, m) filled by gather_kinematics
    vel: np.ndarray  # (3, m)
    rho: np.ndarray  # (m,) filled by physics.gather_density
    p: np.ndarray  # (m,)
    aliased: bool = False  # no halos: pos, vel, rho *are* the (sorted) state arrays
    w: np.ndarray = field(default_factory=lambda: np.ones(1))  # (m,) axisymmetric: r0/r
    r_min: float = 0.0  # axisymmetric: radius floor of the weights [m]
    pairs: tuple = ()  # (off, idx): interaction list of the fluid targets (pairlist)
    ghost_pairs: tuple = ()  # (off, idx): ghost list of the boundary particles (mDBC)
    slots: np.ndarray = None  # the interaction list's runs of targets (pairlist.target_slots)
    slot_rows: np.ndarray = None  # the rows each run writes (pairlist.slot_rows)

    @property
    def nb(self) -> int:
        """Number of real boundary entries (they come first)."""
        return int(self.start[self.grid.ncells])

    @property
    def fluid_halos(self) -> int:
        """First fluid-halo entry (the last block)."""
        return int(self.start[3 * self.grid.ncells])

    def refresh(self, particles: Particles) -> None:
        """Copy the current positions and velocities into the view."""
        if not self.aliased:
            gather_kinematics(self.src, self.flip, self.shift, particles.pos, particles.vel,
                              self.pos, self.vel)
        if particles.r0 is not None:
            if self.w.shape[0] != self.src.shape[0]:
                self.w = np.empty(self.src.shape[0])
            meridian_weights(self.src, particles.pos, particles.r0, self.r_min, self.w)


@njit(cache=True, parallel=True)
def cell_keys(pos, nb, lo, inv, ncx, ncy, ncz, keys):
    """keys[i] = block*ncells + cell of particle i; returns how many lie outside the grid."""
    nc = ncx * ncy * ncz
    nout = 0
    for i in prange(pos.shape[1]):
        ix = int(math.floor((pos[0, i] - lo[0]) * inv))
        iy = int(math.floor((pos[1, i] - lo[1]) * inv))
        iz = int(math.floor((pos[2, i] - lo[2]) * inv))
        if ix < 0 or ix >= ncx or iy < 0 or iy >= ncy or iz < 0 or iz >= ncz:
            nout += 1
            ix = min(max(ix, 0), ncx - 1)
            iy = min(max(iy, 0), ncy - 1)
            iz = min(max(iz, 0), ncz - 1)
        keys[i] = (0 if i < nb else nc) + ix + ncx * (iy + ncy * iz)
    return nout


@njit(cache=True)
def counting_sort(keys, nkeys):
    """Stable counting sort: returns (perm, start) with keys[perm] sorted and
    start[k] the first position of key k (start[nkeys] = len(keys))."""
    start = np.zeros(nkeys + 1, np.int64)
    for k in keys:
        start[k + 1] += 1
    for k in range(nkeys):
        start[k + 1] += start[k]
    fill = start[:-1].copy()
    perm = np.empty(keys.shape[0], np.int64)
    for i in range(keys.shape[0]):
        k = keys[i]
        perm[fill[k]] = i
        fill[k] += 1
    return perm, start


@njit(cache=True, parallel=True)
def gather_kinematics(src, flip, shift, pos, vel, npos, nvel):
    for k in prange(src.shape[0]):
        i = src[k]
        for d in range(3):
            npos[d, k] = flip[d, k] * pos[d, i] + shift[d, k]
            nvel[d, k] = flip[d, k] * vel[d, i]


@njit(cache=True, inline="always")
def cell_of(x, y, z, lo, inv, ncx, ncy, ncz):
    """Integer cell coordinates of a point, clipped to the grid."""
    ix = min(max(int(math.floor((x - lo[0]) * inv)), 0), ncx - 1)
    iy = min(max(int(math.floor((y - lo[1]) * inv)), 0), ncy - 1)
    iz = min(max(int(math.floor((z - lo[2]) * inv)), 0), ncz - 1)
    return ix, iy, iz


@njit(cache=True, inline="always")
def strip(x, y, z, cy, cz, lo, inv, ncx, ncy, r2max):
    """Cell range [c_lo, c_hi) of the x-row (cy, cz) that can hold points within
    sqrt(r2max) of (x, y, z): the row is trimmed to the sphere's chord at the row's
    closest y-z distance (empty when the row misses the sphere)."""
    size = 1.0 / inv
    y0, z0 = lo[1] + cy * size, lo[2] + cz * size
    dy = max(y0 - y, y - y0 - size, 0.0)
    dz = max(z0 - z, z - z0 - size, 0.0)
    rem = r2max - dy * dy - dz * dz
    if rem <= 0.0:
        return 0, 0
    w = math.sqrt(rem)
    row = ncx * (cy + ncy * cz)
    c_lo = max(int(math.floor((x - w - lo[0]) * inv)), 0)
    c_hi = min(int(math.floor((x + w - lo[0]) * inv)), ncx - 1)
    return row + c_lo, row + c_hi + 1


def sort_particles(particles: Particles, grid: CellGrid):
    """Reorder the state by (block, cell); returns (particles outside the grid, perm with
    new[i] = old[perm[i]], cell start array of the sorted state)."""
    keys = np.empty(particles.n, np.int64)
    nout = cell_keys(particles.pos, particles.nb, *grid.args()[:-1], keys)
    perm, start = counting_sort(keys, 2 * grid.ncells)
    particles.permute(perm)
    return nout, perm, start


@njit(cache=True)
def _append_images(src, flip, shift, side, axis, factor, offsets):
    """The entries (src, flip, shift), then the images of those with bit 0 of ``side`` set,
    then of those with bit 1: coordinate ``axis`` of an image is factor*x + offsets[bit]
    (x = flip*pos[src] + shift; factor -1 mirrors, +1 shifts)."""
    m = src.shape[0]
    count = 0
    for k in range(m):
        count += (side[k] & 1) + ((side[k] >> 1) & 1)
    out_src = np.empty(m + count, src.dtype)
    out_flip = np.empty((3, m + count))
    out_shift = np.empty((3, m + count))
    out_src[:m] = src
    out_flip[:, :m] = flip
    out_shift[:, :m] = shift
    e = m
    for bit in range(2):
        for k in range(m):
            if (side[k] >> bit) & 1:
                out_src[e] = src[k]
                for d in range(3):
                    out_flip[d, e] = flip[d, k]
                    out_shift[d, e] = shift[d, k]
                out_flip[axis, e] = factor * flip[axis, k]
                out_shift[axis, e] = factor * shift[axis, k] + offsets[bit]
                e += 1
    return out_src, out_flip, out_shift


def _halos(particles: Particles, reach: float, periodic, symmetry):
    """Affine images (src, flip, shift) of the real particles, halos included: for each
    periodic plane the entries within ``reach`` [m] of its low end shifted by +period, then
    those within ``reach`` of its high end by -period; then for each symmetry plane the
    mirror images of the entries within ``reach`` of it."""
    n = particles.n
    src = np.arange(n)
    flip = np.ones((3, n))
    shift = np.zeros((3, n))
    for pl in periodic:
        a, length = pl.axis, pl.hi - pl.lo
        x = flip[a] * particles.pos[a, src] + shift[a]
        side = (x < pl.lo + reach).astype(np.int8) | ((x >= pl.hi - reach).astype(np.int8) << 1)
        src, flip, shift = _append_images(src, flip, shift, side, a, 1.0, np.array([length, -length]))
    for sp in symmetry:
        a = sp.axis
        x = flip[a] * particles.pos[a, src] + shift[a]
        side = (np.abs(x - sp.position) < reach).astype(np.int8)
        src, flip, shift = _append_images(src, flip, shift, side, a, -1.0,
                                          np.array([2.0 * sp.position, 0.0]))
    return src, flip, shift


def build(particles: Particles, grid: CellGrid, h: float, start, periodic=(),
          symmetry=(), r_min: float = 0.0, skin: float = 0.0) -> NeighbourList:
    """Sorted neighbour view (real particles, and halos within 2h + ``skin`` [m] of their
    planes) of a state sorted by sort_particles (``start`` is its cell start array), without
    its pair lists (:func:`pairlist.pair_lists`); ``r_min`` [m]: radius floor of the
    axisymmetric weights."""
    src, flip, shift = _halos(particles, 2.0 * h + skin, periodic, symmetry)
    m, n, nc = src.shape[0], particles.n, grid.ncells
    if m == n:  # no halos: the view is the state itself
        start = np.concatenate([start, np.full(2 * nc, n, np.int64)])  # empty halo blocks
        nl = NeighbourList(grid, src, flip, shift, start, particles.pos, particles.vel,
                           particles.rho, np.empty(m), aliased=True, r_min=r_min)
    else:
        pos, vel = np.empty((3, m)), np.empty((3, m))
        gather_kinematics(src, flip, shift, particles.pos, particles.vel, pos, vel)
        keys = np.empty(m, np.int64)
        cell_keys(pos, 0, *grid.args()[:-1], keys)  # nb = 0: every key in block 1 ...
        keys -= np.where(src < particles.nb, nc, 0)  # ... boundary entries to block 0,
        keys[n:] += 2 * nc  # ... and halos to blocks 2 and 3, after every real particle
        perm, start = counting_sort(keys, 4 * nc)
        nl = NeighbourList(grid, src[perm], take_columns(flip, perm), take_columns(shift, perm),
                           start, pos, vel, np.empty(m), np.empty(m), r_min=r_min)
    nl.refresh(particles)
    return nl
