"""CUDA kernels of one force evaluation: neighbour view, cell sort, mDBC, interactions.

The pair terms are those of :mod:`wectool.sph.pairs` and :mod:`wectool.sph.kernels`
(Wendland), compiled here as device functions from the same Python source
(:func:`device_functions`): one copy of the physics for the CPU loops and the device.

Neighbour structure (built every evaluation, on the device): the entries of the
neighbour view (real particles and their periodic / symmetry halos, entry k the image
flip*x[src[k]] + shift of a real particle, see :mod:`wectool.sph.neighbours`) get the key
of their cell of edge 2h (clipped to the grid, which is 1-Lipschitz: a pair within 2h is
always in neighbouring cells), are counted per cell (atomics), the counts scanned into
the cell start array, the entries scattered and each cell's entries ordered by entry
index (a deterministic order). Sorted copies of position, velocity, density and Tait
pressure follow. The kernels then gather, one thread per target, over the 3^dim cells
around it (contiguous x-rows of three cells):

- :func:`mdbc`: boundary particle b (active: fluid within 2h at the last evaluation)
  gets the density extrapolated from its ghost node's corrected sums
  (pairs.ghost_sums, pairs.ghost_extrapolation, English et al. 2022), kept >= rho0;
- :func:`interact`: every real target (fluid: all entries; boundary: fluid entries) sums
  momentum, continuity and delta-SPH (pairs.momentum, continuity, diffusion; Monaghan
  viscosity, Fourtakas et al. 2019 diffusion), the maximum |mu| and the fluid neighbour
  count. A boundary target's sum is the reaction the CPU's pair-symmetric loop gives it
  (the pair terms are antisymmetric in r_ab, symmetric in v_ab.r_ab).

Units as in :mod:`wectool.sph.physics` (SI; ace [m/s^2] without gravity, drho
[kg/m^3/s]).
"""

from __future__ import annotations

import math
import types

from numba import cuda, float64, int32
from numba.core.registry import CPUDispatcher

from wectool.sph import kernels as _kernels
from wectool.sph import pairs as _pairs
from wectool.sph.pairs import AD, DELTA2HC, ETA2, FK, MASS, RHO0, B, H

THREADS = 128  # threads per block
SCAN_CHUNK = 256  # cells per thread of the start-array scan


def device_functions(*modules, names=None) -> dict:
    """{name: device function} of every numba function defined in ``modules`` (or of those
    in ``names``), compiled from its Python source with a namespace in which the other
    functions are the device versions (a function that calls another calls the device one)."""
    namespace = {}
    for m in modules:
        namespace.update(vars(m))
    out = {}
    for m in modules:
        for name, obj in vars(m).items():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == m.__name__ \
                    and (names is None or name in names):
                f = obj.py_func
                out[name] = cuda.jit(device=True)(types.FunctionType(f.__code__, namespace, name, f.__defaults__,
                                                                     f.__closure__))
    namespace.update(out)
    return out


_D = device_functions(_pairs, _kernels)
tait, support, viscosity_constants, hydrostatic_constant = (_D["tait"], _D["support"], _D["viscosity_constants"],
                                                            _D["hydrostatic_constant"])
momentum, fourtakas_k, diffusion, continuity = _D["momentum"], _D["fourtakas_k"], _D["diffusion"], _D["continuity"]
clear_ghost_sums, ghost_sums, ghost_extrapolation = _D["clear_ghost_sums"], _D["ghost_sums"], _D["ghost_extrapolation"]
wendland, wendland_f = _D["wendland"], _D["wendland_f"]


def blocks(n: int) -> int:
    """Blocks of THREADS threads for n threads (at least one)."""
    return max(1, (n + THREADS - 1) // THREADS)


@cuda.jit(device=True)
def _cell(x, lo, inv, nc):
    """Cell coordinate of x on one axis, clipped to [0, nc)."""
    return min(max(int(math.floor((x - lo) * inv)), 0), nc - 1)


@cuda.jit(device=True)
def cell_window(x, y, z, lo, inv, ncx, ncy, ncz):
    """(x0, x1, y0, y1, z0, z1): the cells, inclusive, of the 3x3x3 block around the cell
    of (x, y, z), clipped to the grid; a kernel walks rows cz in z0..z1, cy in y0..y1 and,
    on each, the sorted entries of cells x0..x1 (cells of size >= 2h hold every partner)."""
    ix, iy, iz = _cell(x, lo[0], inv, ncx), _cell(y, lo[1], inv, ncy), _cell(z, lo[2], inv, ncz)
    return max(ix - 1, 0), min(ix + 1, ncx - 1), max(iy - 1, 0), min(iy + 1, ncy - 1), \
        max(iz - 1, 0), min(iz + 1, ncz - 1)


# -- the neighbour view and its cell sort ---------------------------------------------------

@cuda.jit
def view_keys(m, src, flip, shift, pos, vel, vpos, vvel, lo, inv, ncx, ncy, ncz, keys, count):
    """View entry k = flip*state[src[k]] + shift (positions; velocities flipped), its cell
    key, and the count of its cell (count[key + 1], zeroed by the caller)."""
    k = cuda.grid(1)
    if k >= m:
        return
    i = src[k]
    for d in range(3):
        vpos[d, k] = flip[d, k] * pos[d, i] + shift[d, k]
        vvel[d, k] = flip[d, k] * vel[d, i]
    key = _cell(vpos[0, k], lo[0], inv, ncx) + ncx * (_cell(vpos[1, k], lo[1], inv, ncy)
                                                      + ncy * _cell(vpos[2, k], lo[2], inv, ncz))
    keys[k] = key
    cuda.atomic.add(count, key + 1, 1)


@cuda.jit
def scan_chunks(count, nkeys, sums):
    """sums[c + 1] = the total of count[1 + c*SCAN_CHUNK ...] (a chunk of the scan)."""
    c = cuda.grid(1)
    k0 = 1 + c * SCAN_CHUNK
    if k0 > nkeys:
        return
    s = 0
    for k in range(k0, min(k0 + SCAN_CHUNK, nkeys + 1)):
        s += count[k]
    sums[c + 1] = s


@cuda.jit
def scan_totals(sums, nchunks):
    """Inclusive scan of the chunk totals (one thread; nchunks = cells/SCAN_CHUNK):
    sums[c] = the entries of the chunks before chunk c."""
    if cuda.grid(1) == 0:
        sums[0] = 0
        for c in range(nchunks):
            sums[c + 1] += sums[c]


@cuda.jit
def scan_cells(count, nkeys, sums, start, fill):
    """start[key] = first sorted slot of cell key (start[nkeys] = entries), fill = start."""
    c = cuda.grid(1)
    k0 = 1 + c * SCAN_CHUNK
    if k0 > nkeys:
        return
    s = sums[c]
    if c == 0:
        start[0] = 0
        fill[0] = 0
    for k in range(k0, min(k0 + SCAN_CHUNK, nkeys + 1)):
        s += count[k]
        start[k] = s
        if k < nkeys:
            fill[k] = s


@cuda.jit
def scatter(m, keys, fill, order):
    """order[slot] = k for every entry k, into its cell's slots (in arrival order)."""
    k = cuda.grid(1)
    if k < m:
        order[cuda.atomic.add(fill, keys[k], 1)] = k


@cuda.jit
def order_cells(nkeys, start, order):
    """Each cell's entries by increasing entry index (insertion sort: a cell holds tens)."""
    c = cuda.grid(1)
    if c >= nkeys:
        return
    for a in range(start[c] + 1, start[c + 1]):
        v = order[a]
        b = a - 1
        while b >= start[c] and order[b] > v:
            order[b + 1] = order[b]
            b -= 1
        order[b + 1] = v


@cuda.jit
def sorted_copies(m, order, src, vpos, vvel, rho, cst, spos, svel, srho, sp, ssrc):
    """The sorted view: position, velocity, density, Tait pressure and real particle of
    each slot."""
    s = cuda.grid(1)
    if s >= m:
        return
    k = order[s]
    i = src[k]
    for d in range(3):
        spos[d, s] = vpos[d, k]
        svel[d, s] = vvel[d, k]
    r = rho[i]
    srho[s] = r
    sp[s] = tait(r, cst[RHO0], cst[B])
    ssrc[s] = i


# -- the pair loops ------------------------------------------------------------------------

@cuda.jit
def mdbc(nb, pos, ghost, active, spos, srho, ssrc, start, lo, inv, ncx, ncy, ncz, cst, dim, rho):
    """mDBC density of the active boundary particles b < nb from the fluid entries within
    2h of their ghost nodes (see module doc)."""
    b = cuda.grid(1)
    if b >= nb or not active[b]:
        return
    h, m, fk, ad, rho0 = cst[H], cst[MASS], cst[FK], cst[AD], cst[RHO0]
    h2x4, invh = support(h)
    a = cuda.local.array((4, 4), float64)
    rhs = cuda.local.array(4, float64)
    xg, yg, zg = pos[0, b] + ghost[0, b], pos[1, b] + ghost[1, b], pos[2, b] + ghost[2, b]
    clear_ghost_sums(a, rhs)
    x0, x1, y0, y1, z0, z1 = cell_window(xg, yg, zg, lo, inv, ncx, ncy, ncz)
    for cz in range(z0, z1 + 1):
        for cy in range(y0, y1 + 1):
            row = ncx * (cy + ncy * cz)
            for e in range(start[row + x0], start[row + x1 + 1]):
                if ssrc[e] < nb:
                    continue
                dx, dy, dz = spos[0, e] - xg, spos[1, e] - yg, spos[2, e] - zg
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= h2x4:
                    continue
                q = math.sqrt(r2) * invh
                v = m / srho[e]
                ghost_sums(a, rhs, dx, dy, dz, wendland(q, ad) * v, -wendland_f(q, fk) * v, srho[e])
    if a[0, 0] <= 0.0:
        return
    rho[b] = max(ghost_extrapolation(a, rhs, dim, ghost[0, b], ghost[1, b], ghost[2, b]), rho0)


@cuda.jit
def interact(m, n, nb, order, spos, svel, srho, sp, ssrc, start, lo, inv, ncx, ncy, ncz, cst, gz,
             ace, drho, viscmax, nfluid):
    """Interactions of the real target in sorted slot s (gather; see module doc): ace
    (3, n) [m/s^2; a fluid target's with gravity gz (z) added], drho (n,), viscmax (n,) =
    max |mu_ab| [m/s], nfluid (n,) = fluid entries within 2h."""
    s = cuda.grid(1)
    if s >= m:
        return
    i = order[s]
    if i >= n:  # a halo: no target
        return
    h, mass, fk, rho0, d2hc, eta2 = cst[H], cst[MASS], cst[FK], cst[RHO0], cst[DELTA2HC], cst[ETA2]
    h2x4, invh = support(h)
    visc, visc_wall = viscosity_constants(cst)
    hydro = hydrostatic_constant(cst)
    fluid_i = i >= nb
    xi, yi, zi = spos[0, s], spos[1, s], spos[2, s]
    ui, vi, wi = svel[0, s], svel[1, s], svel[2, s]
    rhoi = srho[s]
    invri = 1.0 / rhoi
    pi = sp[s]
    ki = fourtakas_k(rho0, invri)
    ax = ay = az = dr = vmax = 0.0
    cnt = int32(0)
    x0, x1, y0, y1, z0, z1 = cell_window(xi, yi, zi, lo, inv, ncx, ncy, ncz)
    for cz in range(z0, z1 + 1):
        for cy in range(y0, y1 + 1):
            row = ncx * (cy + ncy * cz)
            for e in range(start[row + x0], start[row + x1 + 1]):
                fluid_j = ssrc[e] >= nb
                if not (fluid_i or fluid_j) or e == s:
                    continue
                dx, dy, dz = xi - spos[0, e], yi - spos[1, e], zi - spos[2, e]
                r2 = dx * dx + dy * dy + dz * dz
                if r2 >= h2x4 or r2 < 1e-18:
                    continue
                both = fluid_i and fluid_j
                f = wendland_f(math.sqrt(r2) * invh, fk)
                vr = (ui - svel[0, e]) * dx + (vi - svel[1, e]) * dy + (wi - svel[2, e]) * dz
                rhoj = srho[e]
                invrj = 1.0 / rhoj
                inv_r2 = 1.0 / (r2 + eta2)
                coef, mu = momentum(f, pi, sp[e], rhoi, rhoj, invri, invrj, vr, inv_r2, visc if both else visc_wall)
                vmax = max(vmax, -h * mu)
                ddiff = 0.0
                if fluid_j:
                    cnt += 1
                    if both:
                        ddiff = diffusion(rhoi, rhoj, ki, fourtakas_k(rho0, invrj), dz, f, r2, inv_r2, d2hc, hydro)
                ax -= mass * coef * dx
                ay -= mass * coef * dy
                az -= mass * coef * dz
                dr += continuity(mass, f, vr, ddiff, invrj)
    if fluid_i:
        az += gz
    ace[0, i], ace[1, i], ace[2, i] = ax, ay, az
    drho[i] = dr
    viscmax[i] = vmax
    nfluid[i] = cnt
