"""Verlet pair lists: the candidates of the pair kernels, kept over many time steps.

The cell strips of :mod:`neighbours` offer ~2.5 candidates per neighbour within 2h. The
lists here are built from them with the radius 2h + skin and hold ~(1 + skin/2h)^3
candidates per neighbour. Two points at least 2h + skin apart at the build are still at
least 2h apart while their displacements since the build sum to at most skin, so a list
holds every pair within 2h while d + max(d, g) <= skin, d and g the largest displacement
of a particle and of an mDBC ghost node (the ghost list's query points) since the build
(:func:`drift`). The runner checks this before every force evaluation; when it fails it
re-sorts the particles by cell and builds view and lists anew. In between, the particle
order stays as sorted at the build and the view is refilled with the current state
(halo images of the current positions; the halos were taken within 2h + skin of their
planes). The kernels test r < 2h themselves: the pairs they evaluate are those of a cell
search of the current positions, only the summation order differs (the order of the last
sort).

Lists are CSR in view indices (``off`` int64, ``idx`` int32), each target's entries in the
strip order of a cell search (z row, y row, block, index), so that with skin 0 (a build
before every evaluation) the sums are those of a direct cell search bit for bit:

  interaction list  fluid target a = nb .. n-1 -> the entries :func:`physics.interact` pairs
                    it with: every boundary entry (real and halo), the real fluid b > a,
                    the fluid halos;
  ghost list        boundary particle b -> the fluid entries (real and halo) near its ghost
                    node (:func:`boundaries.mdbc_density`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from wectool.sph.neighbours import cell_of, strip

# view blocks searched (bit k: block k, see neighbours)
ALL_BLOCKS, FLUID_BLOCKS = 0b1111, 0b1010
CHUNK = 4096  # particles per task of drift


@njit(cache=True, inline="always")
def _scan(x, y, z, first, blocks, npos, start, lo, inv, ncx, ncy, ncz, reach, r2max, out, e, end):
    """Entries of ``blocks`` within sqrt(r2max) of (x, y, z), real fluid (block 1) from index
    ``first`` on, in strip order; written to out[e:end] (end = e + their count) unless out
    is empty. Returns the count. Branch-free on the distance, whose outcome is
    unpredictable: a rejected candidate is written and then overwritten (once the
    segment is full, into out's last slot, which is no segment's)."""
    nc = ncx * ncy * ncz
    ix, iy, iz = cell_of(x, y, z, lo, inv, ncx, ncy, ncz)
    fill = out.shape[0] > 0
    dump = out.shape[0] - 1
    k = e
    for cz in range(max(iz - reach, 0), min(iz + reach, ncz - 1) + 1):
        for cy in range(max(iy - reach, 0), min(iy + reach, ncy - 1) + 1):
            c_lo, c_hi = strip(x, y, z, cy, cz, lo, inv, ncx, ncy, r2max)
            for blk in range(4):
                if (blocks >> blk) & 1 == 0:
                    continue
                j0 = start[blk * nc + c_lo]
                if blk == 1:
                    j0 = max(j0, first)
                j1 = start[blk * nc + c_hi]
                if fill:
                    for j in range(j0, j1):
                        dx, dy, dz = x - npos[0, j], y - npos[1, j], z - npos[2, j]
                        out[k if k < end else dump] = j
                        k += np.int64(dx * dx + dy * dy + dz * dz < r2max)
                else:
                    for j in range(j0, j1):
                        dx, dy, dz = x - npos[0, j], y - npos[1, j], z - npos[2, j]
                        k += np.int64(dx * dx + dy * dy + dz * dz < r2max)
    return k - e


@njit(cache=True, parallel=True)
def _lists(query, q0, q1, pairwise, blocks, npos, start, lo, inv, ncx, ncy, ncz, reach, r2max):
    """CSR list (off, idx) of the entries near the query points query[:, q0:q1]; with
    ``pairwise`` the query points are view entries and real fluid only pairs with later ones."""
    nq = q1 - q0
    off = np.zeros(nq + 1, np.int64)
    none = np.empty(0, np.int32)
    for q in prange(nq):
        i = q0 + q
        off[q + 1] = _scan(query[0, i], query[1, i], query[2, i], i + 1 if pairwise else 0,
                           blocks, npos, start, lo, inv, ncx, ncy, ncz, reach, r2max, none, 0, 0)
    for q in range(nq):
        off[q + 1] += off[q]
    idx = np.empty(off[nq] + 1, np.int32)  # (+ the rejected candidates' last slot)
    for q in prange(nq):
        i = q0 + q
        _scan(query[0, i], query[1, i], query[2, i], i + 1 if pairwise else 0, blocks, npos,
              start, lo, inv, ncx, ncy, ncz, reach, r2max, idx, off[q], off[q + 1])
    return off, idx


def pair_lists(nl, n: int, nb: int, radius: float, ghost_nodes=None):
    """Interaction list of the fluid targets nb..n-1 and, given the (3, nb) ``ghost_nodes``
    [m], the ghost list, both with ``radius`` [m] (2h + skin), of a freshly built view
    ``nl`` (:func:`neighbours.build`). Returns ((off, idx), (off, idx) or ())."""
    g = nl.grid
    reach = max(1, math.ceil(radius / g.size - 1e-9))
    args = (nl.start, g.lo, 1.0 / g.size, *g.shape, reach, radius * radius)
    inter = _lists(nl.pos, nb, n, True, ALL_BLOCKS, nl.pos, *args)
    ghost = () if ghost_nodes is None else _lists(ghost_nodes, 0, nb, False, FLUID_BLOCKS,
                                                    nl.pos, *args)
    return inter, ghost


@njit(cache=True, inline="always")
def particle_drift(i, pos, pos0, ghost, gnode0, nb, lo, inv, ncx, ncy, ncz):
    """Particle i's squared displacement since the build [m^2], its ghost node's (0 for a
    fluid particle) and 1 if it lies outside the cell grid (else 0); the CPU loop
    (:func:`drift`) and the CUDA kernel share it."""
    dx, dy, dz = pos[0, i] - pos0[0, i], pos[1, i] - pos0[1, i], pos[2, i] - pos0[2, i]
    d2 = dx * dx + dy * dy + dz * dz
    g2 = 0.0
    if i < nb:
        dx, dy, dz = dx + ghost[0, i], dy + ghost[1, i], dz + ghost[2, i]
        dx, dy, dz = dx + pos0[0, i] - gnode0[0, i], dy + pos0[1, i] - gnode0[1, i], dz + pos0[2, i] - gnode0[2, i]
        g2 = dx * dx + dy * dy + dz * dz
    x, y, z = (pos[0, i] - lo[0]) * inv, (pos[1, i] - lo[1]) * inv, (pos[2, i] - lo[2]) * inv
    outside = 0 if (0.0 <= x < ncx and 0.0 <= y < ncy and 0.0 <= z < ncz) else 1
    return d2, g2, outside


@njit(cache=True, parallel=True)
def drift(pos, pos0, ghost, gnode0, nb, lo, inv, ncx, ncy, ncz):
    """One pass over the state: (largest particle displacement since the build [m], largest
    ghost-node displacement [m] (ghost node = pos + ghost of a boundary particle), number
    of particles outside the cell grid)."""
    n = pos.shape[1]
    chunks = (n + CHUNK - 1) // CHUNK
    d2, g2 = np.zeros(chunks + 1), np.zeros(chunks + 1)
    nout = 0
    for c in prange(chunks):
        dmax = gmax = 0.0
        for i in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            d, gd, outside = particle_drift(i, pos, pos0, ghost, gnode0, nb, lo, inv, ncx, ncy, ncz)
            dmax, gmax = max(dmax, d), max(gmax, gd)
            nout += outside
        d2[c], g2[c] = dmax, gmax
    return math.sqrt(d2.max()), math.sqrt(g2.max()), nout


def target_slots(off, slots: int) -> np.ndarray:
    """Bounds (slots + 1,) int64 that split the targets of the CSR list ``off`` into
    ``slots`` runs of consecutive targets with about equal numbers of entries (list
    positions: target k of the list is bounds[s] <= k < bounds[s + 1] for slot s)."""
    entries = off[-1]
    cuts = np.searchsorted(off, entries * np.arange(1, slots) / slots, side="left")
    return np.concatenate(([0], np.minimum(cuts, off.shape[0] - 1), [off.shape[0] - 1])).astype(np.int64)


@njit(cache=True, parallel=True)
def slot_rows(off, idx, bounds, src, nb, n):
    """(slots, 4) int64: the rows [b0, b1) of the boundary and [f0, f1) of the fluid that
    slot s of a pair-symmetric kernel over the interaction list (off, idx) can write
    (its targets, the real particles of its boundary entries and halos, its real fluid
    partners; a fluid halo's reaction goes to nobody): the kernel clears and the slot sum
    reads those rows only. Of the 3D dam break's 136k particles a slot writes 45-62 %,
    most of its tank walls being out of the fluid's reach."""
    slots = bounds.shape[0] - 1
    rows = np.empty((slots, 4), np.int64)
    for s in prange(slots):
        b0, b1 = nb, 0
        f0, f1 = nb + bounds[s], nb + bounds[s + 1]
        for e in range(off[bounds[s]], off[bounds[s + 1]]):
            jj = idx[e]
            k = jj if jj < n else src[jj]
            if k < nb:
                b0, b1 = min(b0, k), max(b1, k + 1)
            elif jj < n:
                f1 = max(f1, jj + 1)
        if b1 <= b0:
            b0 = b1 = 0
        rows[s, 0], rows[s, 1], rows[s, 2], rows[s, 3] = b0, b1, f0, f1
    return rows


@njit(cache=True, inline="always")
def writes(rows, t, i) -> bool:
    """Slot t (:func:`slot_rows`) writes row i."""
    return (rows[t, 0] <= i < rows[t, 1]) or (rows[t, 2] <= i < rows[t, 3])


@njit(cache=True, parallel=True)
def sum_slots(acc):
    """Per-slot accumulators acc (slots, n, c) of a pair-symmetric kernel over the
    interaction lists, summed over the slots in slot order: (n, c). The sums depend on the
    slots, not on how many threads ran them."""
    out = np.empty((acc.shape[1], acc.shape[2]))
    for k in prange(acc.shape[1]):
        for c in range(acc.shape[2]):
            total = 0.0
            for t in range(acc.shape[0]):
                total += acc[t, k, c]
            out[k, c] = total
    return out
