"""Particle shifting (wectool.sph.shifting).

References: div r = dim for a complete kernel (the divergence of the position vector),
the lattice as the even spread (no shift inside it, nor next to the axis when the mirror
images complete the kernel there), the restoring direction of the shift for a particle
moved off its lattice site, and the free surface, which is left alone.
"""

import math

import numpy as np
import pytest

from wectool.sph.generator import Case, lattice
from wectool.sph.runner import Simulation
from wectool.sph.settings import Settings
from wectool.sph.shifting import free_surface_div, shift_particles

DP = 0.05


def _block(axisymmetric=False, moved=None, speed=1.0, coefh=1.0, dim=2):
    """Fluid on the dp lattice over r (or x) in [0, 0.6] m, z in [-0.6, 0] m (in 3D also y
    in [0, 0.6] m, z in [-0.4, 0] m), moving at ``speed`` [m/s] along z (the shift scales
    with |v|); ``moved``: (index, offset) of a particle moved off its site. Returns the
    simulation (forces evaluated) and the lattice."""
    s = Settings(dim=dim, dp=DP, axisymmetric=axisymmetric, coefsound=10.0, coefh=coefh, h_water=0.6,
                 shifting=2.0)
    pts = lattice((0.0, 0.0, -0.6), (0.6, 0.0, 0.0), DP, 2) if dim == 2 else \
        lattice((0.0, 0.0, -0.4), (0.6, 0.6, 0.0), DP, 3)
    if moved is not None:
        pts[moved[0]] += moved[1]
    vel = np.zeros_like(pts)
    vel[:, 2] = speed
    case = Case(dim=dim, dp=DP)
    case.add_fluid(pts, velocity=vel)
    return Simulation(case, s), pts


def _gradient(sim):
    """grad C and div r of the fluid particles at the current state: the interaction pass of
    an evaluation whose view a step's shift reads (the symplectic corrector's)."""
    sim._evaluate(corrector=True)
    return sim.shift_grad, sim.shift_divr


def _inside(pos, margin):
    """Particles whose kernel (2h) lies within the block, away from its open sides."""
    return (pos[0] > margin) & (pos[0] < 0.6 - margin) & (pos[2] > -0.6 + margin) & (pos[2] < -margin)


@pytest.mark.parametrize("axisymmetric", [False, True])
def test_even_lattice_is_not_shifted(axisymmetric):
    """Inside the lattice div r = 2 (1 %) and grad C = 0; in the r-z mode also in the first
    columns, where the axis' mirror images complete the kernel; at the free surface div r
    falls below the threshold, so the surface is not spread."""
    sim, _ = _block(axisymmetric)
    p, h = sim.particles, sim.settings.h
    grad, divr = _gradient(sim)
    pos = p.pos[:, p.nb:]
    inner = _inside(pos, 2.0 * h) if not axisymmetric else \
        (pos[0] < 0.6 - 2 * h) & (pos[2] > -0.6 + 2 * h) & (pos[2] < -2 * h)
    assert np.abs(divr[inner] - 2.0).max() < 0.02, divr[inner].min()
    assert np.abs(grad[:, inner]).max() < 1e-6 / DP
    surface = pos[2] > -DP
    assert divr[surface].max() < free_surface_div(2, round(h / DP, 6))
    if axisymmetric:
        axis = inner & (pos[0] < h)
        assert axis.sum() >= 5  # the first column is in the checks above
    before = p.pos.copy()
    shift_particles(sim, 1e-3)
    assert np.abs(p.pos - before)[:, p.nb:][:, inner | surface].max() < 1e-9


def _row_below_a_flat_surface(dim, h_over_dp, depth):
    """(div r, |grad C|*dp) of the lattice row ``depth`` rows below a flat free surface
    (depth 1: the surface row), summed directly over the half-space lattice in units of
    dp with unit volumes and the 2D/3D Wendland C2 kernel written out here,
    W = alpha_d (1 - q/2)^4 (2q + 1), grad W = -5 alpha_d/h^2 (1 - q/2)^3 r_vec."""
    h = h_over_dp
    reach = math.ceil(2 * h) + 1
    axis = np.arange(-reach, reach + 1, dtype=float)
    zs = -0.5 - np.arange(depth + 2 * reach)  # the rows, z = -1/2, -3/2, ... below the surface z = 0
    grids = np.meshgrid(axis, zs, indexing="ij") if dim == 2 else np.meshgrid(axis, axis, zs, indexing="ij")
    sites = np.column_stack([g.ravel() for g in grids])
    d = np.zeros(dim)
    d[-1] = zs[depth - 1]
    d = d - sites  # r_ab from every site b to the row's particle a
    r = np.linalg.norm(d, axis=1)
    q = r / h
    near = (r > 0) & (q < 2)
    alpha = 7 / (4 * math.pi * h**2) if dim == 2 else 21 / (16 * math.pi * h**3)
    f = -5 * alpha / h**2 * (1 - q[near] / 2) ** 3
    return -(f * r[near] ** 2).sum(), abs((f * d[near, -1]).sum())


@pytest.mark.parametrize("dim, coefh, depth, left_alone",
                         [(2, 1.0, 2, True), (2, 1.5, 2, True), (2, 1.5, 3, True), (2, 1.2, 3, False),
                          (3, 1.0, 2, True), (3, 1.0, 3, False), (3, 1.5 * math.sqrt(2.0 / 3.0), 3, True)])
def test_the_rows_below_the_surface_are_left_alone(dim, coefh, depth, left_alone):
    """The rows below the surface row whose kernel the surface cuts, so grad C points into
    the fluid there and the shift would lift them into the surface, are left alone: the
    second row at h/dp = 1.41 (coefh 1.0 in 2D), the second and third at the axisymmetric
    presets' 2.12 (coefh 1.5); in 3D the second at 1.73 (coefh 1.0) and the third at 2.12.
    The third row at 1.70 in 2D and at 1.73 in 3D, whose kernel is nearly whole (|grad C|
    about 0.002/dp), is shifted. The runner's div r and grad C of the row match
    the direct lattice sum of the kernel over the half-space (2 %: the densities of the
    settled column differ from rho0 by the hydrostatic compression)."""
    sim, _ = _block(coefh=coefh, dim=dim)
    p = sim.particles
    grad, divr = _gradient(sim)
    pos = p.pos[:, p.nb:]
    h = sim.settings.h
    row = (pos[2] < -(depth - 1) * DP) & (pos[2] > -depth * DP) & (pos[0] > 2 * h) & (pos[0] < 0.6 - 2 * h)
    if dim == 3:
        row &= (pos[1] > 2 * h) & (pos[1] < 0.6 - 2 * h)
    assert row.sum() >= 1
    expected_div, expected_grad = _row_below_a_flat_surface(dim, h / DP, depth)
    assert divr[row] == pytest.approx(expected_div, rel=0.02)
    assert np.abs(grad[2, row]) * DP == pytest.approx(expected_grad, rel=0.02)
    assert (grad[2, row] < 0).all()  # C grows downwards, into the fluid: the shift -grad C is up
    before = p.pos.copy()
    shift_particles(sim, 1e-3)
    moved = np.abs(p.pos - before)[2, p.nb:][row]
    assert (moved.max() == 0.0) if left_alone else (moved.min() > 1e-9)


@pytest.mark.parametrize("axisymmetric", [False, True])
def test_a_particle_off_its_site_is_shifted_back(axisymmetric):
    """A particle moved 0.3 dp off its site, towards its neighbour, is shifted back along
    the offset: by A*h*|v|*dt*|grad C|, with grad C along the offset and its size that of
    the kernel's second derivative over the lattice (checked against the same sum taken
    by finite differences of C over the untouched lattice, 5 %)."""
    from wectool.sph.kernels import alpha_d, wendland

    base = lattice((0.0, 0.0, -0.6), (0.6, 0.0, 0.0), DP, 2)
    k = int(np.argmin(np.hypot(base[:, 0] - 0.3, base[:, 2] + 0.3)))
    offset = np.array([0.3 * DP, 0.0, 0.0])
    sim, pts = _block(axisymmetric, moved=(k, offset))
    p, s = sim.particles, sim.settings
    i = int(np.flatnonzero(np.isclose(p.pos[0], pts[k, 0]) & np.isclose(p.pos[2], pts[k, 2]))[0])
    grad, _ = _gradient(sim)
    g = grad[:, i - p.nb]
    # C(x) = sum_b V_b W(x - x_b) over the lattice without particle k, V_b = dp^2 (rho0 and
    # the rings' w = 1 at r0 = r), differentiated at the moved position
    others = np.delete(pts, k, axis=0)
    if axisymmetric:
        others = np.concatenate([others, others * [-1, 1, 1]])  # the axis' mirror images

    def conc(x):
        q = np.hypot(others[:, 0] - x[0], others[:, 2] - x[2]) / s.h
        return (DP * DP * wendland(np.minimum(q, 2.0), alpha_d(s.h, 2))).sum()

    e = 1e-5
    x = pts[k]
    fd = (conc(x + [e, 0, 0]) - conc(x - [e, 0, 0])) / (2 * e)
    rho = p.rho[p.nb:].mean()
    assert g[0] * rho / 1000.0 == pytest.approx(fd, rel=0.05)
    assert abs(g[2]) < 0.05 * abs(g[0]) and g[0] > 0.0
    before = p.pos[:, i].copy()
    dt = 1e-3
    shift_particles(sim, dt)
    moved = p.pos[:, i] - before
    assert moved[0] == pytest.approx(-s.shifting * s.h * 1.0 * dt * g[0], rel=1e-9)
    assert moved[0] < 0.0


def test_shift_scales_with_speed_and_stops_at_rest():
    """Still fluid is not shifted (D = A*h*|v|*dt): the shift is a numerical regularisation
    that follows the flow, not a relaxation of water at rest."""
    base = lattice((0.0, 0.0, -0.6), (0.6, 0.0, 0.0), DP, 2)
    k = int(np.argmin(np.hypot(base[:, 0] - 0.3, base[:, 2] + 0.3)))
    sim, _ = _block(moved=(k, np.array([0.3 * DP, 0.0, 0.0])), speed=0.0)
    before = sim.particles.pos.copy()
    assert shift_particles(sim, 1e-3) == 0.0
    assert np.array_equal(sim.particles.pos, before)
