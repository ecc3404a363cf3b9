"""Ring splitting of the axisymmetric (r-z) mode: a ring grown too heavy becomes two.

A particle of an r-z run is a ring of mass M = 2*pi*r0*m with meridian area m*w/rho,
w = r0/r (see :mod:`axisymmetric`). A ring carried towards the axis keeps its volume, so
its meridian area grows by w, while an SPH particle of fixed smoothing length stays
isotropic and of one size. Under the heaving float of Case130 the rings that reach the
column on the axis become heavy (w = 3-10 at dp 0.04 m by 18 s) and cluster there; each
pushes its lighter neighbours w times harder than they push back, until fluid is pressed
into the float's bottom. The ring-mass exchange of :mod:`ringexchange` evens w out
between neighbours but cannot lighten a cluster of heavy rings.

So a fluid ring whose w exceeds ``ring_split`` (2 by default) is split into two rings of
half its mass (r0/2 each, so w/2 each) with its density and velocity: mass, momentum and
the mass-weighted centre of the pair are those of the parent, and so are the particles'
densities (so the pressures); the kernel sums around it are smoothed over the children's
offset (~h/2), the heavy ring's peak spread over two.
The two sit at z +- d above and below the parent, d = (dp/2)*sqrt(w/2) (for w = 2 the
children are dp apart, the spacing of rings of w = 1): along the axis, as a real ring
carried towards it is stretched. (Not radially: children at r +- d would have weights
(r0/2)/(r +- d), whose sum exceeds w by (d/r)^2, 8 % of the meridian density at r = 3.5 d,
where heavy rings are.) They split only if both children lie at least ``CLEARANCE*dp``
from every other particle and from the axis' mirror images; a ring without room waits for
a later step. The room is looked up over all particles for each ring above ``ring_split``
only (a few per step), not through the cell lists: a split comes before the step's
neighbour build, which sorts the new particles in. The particle count grows by one per
split; new particles take the next free ids, after all existing ones.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

CLEARANCE = 0.5  # a child's least distance to any other particle, in dp


@njit(cache=True)
def _clears(pos, parent, x, z, dmin2):
    """Whether the point (r = x, z) lies at least sqrt(dmin2) from every particle but
    ``parent`` and from every particle's mirror image across the axis."""
    if x <= 0.0:
        return False
    for j in range(pos.shape[1]):
        if j == parent:
            continue
        dz = z - pos[2, j]
        dz2 = dz * dz
        if dz2 >= dmin2:
            continue
        dx = x - pos[0, j]
        if dx * dx + dz2 < dmin2:
            return False
        dx = x + pos[0, j]
        if dx * dx + dz2 < dmin2:
            return False
    return True


@njit(cache=True)
def plan_splits(pos, r0, nb, r_min, w_split, dp, clearance):
    """The splits to make now: (parents, offsets) with offsets[k] the vertical offset [m] of
    the upper child of parents[k] (the lower one is at minus it). A ring splits if its
    w = r0/max(r, r_min) exceeds w_split and both children clear (module doc)."""
    parents = np.empty(pos.shape[1], np.int64)
    offsets = np.empty(pos.shape[1])
    dmin2 = (clearance * dp) ** 2
    n = 0
    for i in range(nb, pos.shape[1]):
        w = r0[i] / max(pos[0, i], r_min)
        if w <= w_split:
            continue
        d = 0.5 * dp * math.sqrt(0.5 * w)
        if _clears(pos, i, pos[0, i], pos[2, i] + d, dmin2) and \
                _clears(pos, i, pos[0, i], pos[2, i] - d, dmin2):
            parents[n] = i
            offsets[n] = d
            n += 1
    return parents[:n], offsets[:n]


def split_heavy_rings(sim) -> int:
    """Split the fluid rings of ``sim`` heavier than ``settings.ring_split`` (module doc);
    returns the number of splits. The new particles are appended after the fluid (the next
    neighbour build sorts them in); every per-particle array of the run grows with them."""
    p, s = sim.particles, sim.settings
    parents, offsets = plan_splits(p.pos, p.r0, p.nb, sim.r_min, s.ring_split, s.dp, CLEARANCE)
    k = parents.shape[0]
    if k == 0:
        return 0
    p.append(parents)
    new = np.arange(p.n - k, p.n)
    p.ids[new] = p.ids.max() + 1 + np.arange(k)
    p.r0[parents] *= 0.5
    p.r0[new] = p.r0[parents]
    p.pos[2, parents] -= offsets
    p.pos[2, new] += offsets
    sim.grow(parents)
    return k
