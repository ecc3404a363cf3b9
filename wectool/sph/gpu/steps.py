"""CUDA kernels of the time step around the force evaluation: integration, reductions,
group sums, boundary placement, damping, periodic and symmetry planes, kernel sums.

The per-particle updates are the functions of :mod:`wectool.sph.integrators`
(``predict_particle``, ``correct_particle``, ``verlet_particle``) and
:mod:`wectool.sph.damping` (``damp_particle``), compiled for the device from their Python
source (:func:`device.device_functions`): the CPU loops run the same functions. The
reductions return a few numbers each (one small copy to the host):

- :func:`cfl_sums`: max |f_a|^2 (gravity included) and max |mu_ab| over the fluid, the
  inputs of :func:`integrators.cfl_limit`;
- :func:`drift`: the largest squared displacement of a particle and of an mDBC ghost node
  since the last neighbour build and the particles outside the cell grid (what
  :func:`pairlist.drift` returns on the CPU);
- :func:`extremes`: the non-finite fluid particles, max speed^2, min and max fluid
  density (:func:`stability.fluid_extremes`);
- :func:`group_partials` + :func:`group_totals`: per boundary group sum_k a_k and
  sum_k x_k x a_k [m/s^2, m^2/s^2] (times the particle mass: the fluid force and its moment
  about the origin), summed in chunks of GROUP_CHUNK particles in index order and the
  chunks in order (a fixed order: the same sums every run).

Maxima and counts are exact in any order (atomics); sums are not, so they are ordered.
Units SI as in :mod:`wectool.sph.physics`.
"""

from __future__ import annotations

import math

from numba import cuda, float64

from wectool.sph import damping as _damping
from wectool.sph import integrators as _integrators
from wectool.sph import pairlist as _pairlist
from wectool.sph import stability as _stability
from wectool.sph.gpu import simulator
from wectool.sph.gpu.device import cell_window, device_functions, wendland
from wectool.sph.pairs import AD, MASS, H

# threads of a reduction (grid-stride, then one atomic per thread; one block in the simulator,
# which runs each thread in Python)
REDUCE_THREADS = 128 * (1 if simulator() else 256)
GROUP_CHUNK = 1024  # particles per partial sum of a group

_F = device_functions(_integrators, _damping, names=("predict_particle", "correct_particle", "verlet_particle",
                                                     "damp_particle"))
predict_particle, correct_particle, verlet_particle, damp_particle = (
    _F["predict_particle"], _F["correct_particle"], _F["verlet_particle"], _F["damp_particle"])
particle_drift = device_functions(_pairlist, names=("particle_drift",))["particle_drift"]
particle_health = device_functions(_stability, names=("particle_health",))["particle_health"]


@cuda.jit
def fill(out, a, b, c, d):
    """out[:4] = a, b, c, d (the start values of a reduction, set on the device)."""
    if cuda.grid(1) == 0:
        out[0], out[1], out[2], out[3] = a, b, c, d


# -- integration ---------------------------------------------------------------------------

@cuda.jit
def predict(n, pos, vel, rho, ace, drho, dt, rho0, nb, pos0, vel0, rho_0):
    i = cuda.grid(1)
    if i < n:
        predict_particle(i, pos, vel, rho, ace, drho, dt, rho0, nb, pos0, vel0, rho_0)


@cuda.jit
def correct(n, pos, vel, rho, ace, drho, dt, rho0, nb, pos0, vel0, rho_0):
    i = cuda.grid(1)
    if i < n:
        correct_particle(i, pos, vel, rho, ace, drho, dt, rho0, nb, pos0, vel0, rho_0)


@cuda.jit
def verlet(n, pos, vel, rho, ace, drho, dt, k, euler, rho0, nb, vel_old, rho_old):
    i = cuda.grid(1)
    if i < n:
        verlet_particle(i, pos, vel, rho, ace, drho, dt, k, euler, rho0, nb, vel_old, rho_old)


@cuda.jit
def damp(n, nb, pos, vel, origin, normal, length, s_max, rate_dt, factor):
    """A damping zone on the fluid particles (see :mod:`wectool.sph.damping`)."""
    i = nb + cuda.grid(1)
    if i < n:
        damp_particle(i, pos, vel, origin, normal, length, s_max, rate_dt, factor)


@cuda.jit
def scale_fluid(n, nb, vel, factor):
    """vel[:, nb:] *= factor (the velocity damping of Simulation.settle)."""
    i = nb + cuda.grid(1)
    if i < n:
        for d in range(3):
            vel[d, i] *= factor


@cuda.jit
def planes(n, nb, pos, vel, periodic, symmetry):
    """Fluid particles wrapped into the periodic intervals (rows: axis, lo, hi; numpy's
    float mod) and mirrored back across the symmetry planes they crossed (rows: axis,
    position, side), as Simulation._wrap_periodic / _reflect_symmetry."""
    i = nb + cuda.grid(1)
    if i >= n:
        return
    for k in range(periodic.shape[0]):
        a, lo, span = int(periodic[k, 0]), periodic[k, 1], periodic[k, 2] - periodic[k, 1]
        r = math.fmod(pos[a, i] - lo, span)
        if r != 0.0 and (r < 0.0) != (span < 0.0):
            r += span
        elif r == 0.0:
            r = 0.0
        pos[a, i] = lo + r
    for k in range(symmetry.shape[0]):
        a, x0, side = int(symmetry[k, 0]), symmetry[k, 1], symmetry[k, 2]
        if side * (pos[a, i] - x0) < 0.0:
            pos[a, i] = 2.0 * x0 - pos[a, i]
            vel[a, i] = -vel[a, i]


# -- reductions ----------------------------------------------------------------------------

@cuda.jit
def cfl_sums(n, nb, ace, viscmax, out):
    """out[0] = max |ace|^2, out[1] = max viscmax over the fluid (out zeroed before)."""
    f2 = vm = 0.0
    for i in range(nb + cuda.grid(1), n, cuda.gridsize(1)):
        f2 = max(f2, ace[0, i] * ace[0, i] + ace[1, i] * ace[1, i] + ace[2, i] * ace[2, i])
        vm = max(vm, viscmax[i])
    cuda.atomic.max(out, 0, f2)
    cuda.atomic.max(out, 1, vm)


@cuda.jit
def drift(n, nb, pos, pos0, ghost, gnode0, lo, inv, ncx, ncy, ncz, out):
    """out[0] = max squared displacement since the build, out[1] = the ghost nodes',
    out[2] = the particles outside the grid (out zeroed before)."""
    dmax = gmax = 0.0
    nout = 0.0
    for i in range(cuda.grid(1), n, cuda.gridsize(1)):
        d, gd, outside = particle_drift(i, pos, pos0, ghost, gnode0, nb, lo, inv, ncx, ncy, ncz)
        dmax, gmax = max(dmax, d), max(gmax, gd)
        nout += outside
    cuda.atomic.max(out, 0, dmax)
    cuda.atomic.max(out, 1, gmax)
    cuda.atomic.add(out, 2, nout)


@cuda.jit
def extremes(n, nb, vel, rho, out):
    """out = (non-finite fluid particles, max speed^2, min rho, max rho) over the fluid
    (out set to 0, 0, inf, -inf before)."""
    bad = v2max = 0.0
    rmin, rmax = math.inf, -math.inf
    for i in range(nb + cuda.grid(1), n, cuda.gridsize(1)):
        finite, v2 = particle_health(i, vel, rho)
        if not finite:
            bad += 1.0
        else:
            v2max = max(v2max, v2)
            rmin = min(rmin, rho[i])
            rmax = max(rmax, rho[i])
    cuda.atomic.add(out, 0, bad)
    cuda.atomic.max(out, 1, v2max)
    cuda.atomic.min(out, 2, rmin)
    cuda.atomic.max(out, 3, rmax)


@cuda.jit
def group_partials(index, offsets, nchunks, pos, ace, partial):
    """partial[g, c] = (sum a, sum x x a) over chunk c of group g's particles
    index[offsets[g]:offsets[g + 1]] (one thread per group and chunk, in index order)."""
    t = cuda.grid(1)
    g, c = t // nchunks, t % nchunks
    if g >= offsets.shape[0] - 1:
        return
    s = cuda.local.array(6, float64)
    for q in range(6):
        s[q] = 0.0
    for j in range(offsets[g] + c * GROUP_CHUNK, min(offsets[g] + (c + 1) * GROUP_CHUNK, offsets[g + 1])):
        i = index[j]
        ax, ay, az = ace[0, i], ace[1, i], ace[2, i]
        x, y, z = pos[0, i], pos[1, i], pos[2, i]
        s[0] += ax
        s[1] += ay
        s[2] += az
        s[3] += y * az - z * ay
        s[4] += z * ax - x * az
        s[5] += x * ay - y * ax
    for q in range(6):
        partial[g, c, q] = s[q]


@cuda.jit
def group_totals(partial, out):
    """out[g] = the chunks of group g summed in order."""
    g = cuda.grid(1)
    if g >= out.shape[0]:
        return
    for q in range(6):
        s = 0.0
        for c in range(partial.shape[1]):
            s += partial[g, c, q]
        out[g, q] = s


# -- moving boundaries ---------------------------------------------------------------------

@cuda.jit
def place(m, index, ref, ghost0, prm, rotate, ax, ay, az, pos, vel, ghost):
    """Rigid placement of the particles index[:m] of one group. Translation (``rotate``
    false): x = x_ref + prm[0:3], v = prm[3:6] on the axes flagged (ax, ay, az).
    Rotation: arm = R (x_ref - X0), x = X + arm, v = V + W x arm, ghost = R ghost0
    (prm = X, V, W, X0, R row by row; ghost0 (3, m) in the order of index)."""
    j = cuda.grid(1)
    if j >= m:
        return
    i = index[j]
    if not rotate:
        if ax:
            pos[0, i], vel[0, i] = ref[0, i] + prm[0], prm[3]
        if ay:
            pos[1, i], vel[1, i] = ref[1, i] + prm[1], prm[4]
        if az:
            pos[2, i], vel[2, i] = ref[2, i] + prm[2], prm[5]
        return
    ux, uy, uz = ref[0, i] - prm[9], ref[1, i] - prm[10], ref[2, i] - prm[11]
    a0 = prm[12] * ux + prm[13] * uy + prm[14] * uz
    a1 = prm[15] * ux + prm[16] * uy + prm[17] * uz
    a2 = prm[18] * ux + prm[19] * uy + prm[20] * uz
    pos[0, i], pos[1, i], pos[2, i] = prm[0] + a0, prm[1] + a1, prm[2] + a2
    vel[0, i] = prm[3] + prm[7] * a2 - prm[8] * a1
    vel[1, i] = prm[4] + prm[8] * a0 - prm[6] * a2
    vel[2, i] = prm[5] + prm[6] * a1 - prm[7] * a0
    gx, gy, gz = ghost0[0, j], ghost0[1, j], ghost0[2, j]
    ghost[0, i] = prm[12] * gx + prm[13] * gy + prm[14] * gz
    ghost[1, i] = prm[15] * gx + prm[16] * gy + prm[17] * gz
    ghost[2, i] = prm[18] * gx + prm[19] * gy + prm[20] * gz


# -- probes --------------------------------------------------------------------------------

@cuda.jit
def kernel_sums(npts, pts, nb, spos, svel, srho, sp, ssrc, start, lo, inv, ncx, ncy, ncz, cst, out):
    """out[k] = (kernel sum, p, u, v, w) at pts[:, k] over the fluid entries of the sorted
    view (Shepard averages, as :func:`output.interpolate`)."""
    k = cuda.grid(1)
    if k >= npts:
        return
    h, m, ad = cst[H], cst[MASS], cst[AD]
    x, y, z = pts[0, k], pts[1, k], pts[2, k]
    s0 = s1 = s2 = s3 = s4 = 0.0
    x0, x1, y0, y1, z0, z1 = cell_window(x, y, z, lo, inv, ncx, ncy, ncz)
    for cz in range(z0, z1 + 1):
        for cy in range(y0, y1 + 1):
            row = ncx * (cy + ncy * cz)
            for e in range(start[row + x0], start[row + x1 + 1]):
                if ssrc[e] < nb:
                    continue
                r2 = (spos[0, e] - x) ** 2 + (spos[1, e] - y) ** 2 + (spos[2, e] - z) ** 2
                if r2 >= 4.0 * h * h:
                    continue
                w = wendland(math.sqrt(r2) / h, ad) * m / srho[e]
                s0 += w
                s1 += w * sp[e]
                s2 += w * svel[0, e]
                s3 += w * svel[1, e]
                s4 += w * svel[2, e]
    out[0, k] = s0
    if s0 > 0.0:
        out[1, k], out[2, k], out[3, k], out[4, k] = s1 / s0, s2 / s0, s3 / s0, s4 / s0
    else:
        out[1, k] = out[2, k] = out[3, k] = out[4, k] = 0.0
