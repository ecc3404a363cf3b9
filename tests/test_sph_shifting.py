"""Particle shifting (wectool.sph.shifting).

References: div r = dim for a complete kernel (the divergence of the position vector),
the lattice as the even spread (no shift inside it, nor next to the axis when the mirror
images complete the kernel there), the restoring direction of the shift for a particle
moved off its lattice site, and the free surface, which is left alone.
"""

import math

import numba
import numpy as np
import pytest

from wectool.sph.generator import Case, lattice
from wectool.sph.runner import Simulation
from wectool.sph.settings import Settings
from wectool.sph.shifting import concentration_gradient, free_surface_div, shift_particles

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
    p, nl = sim.particles, sim.neighbours
    grad, divr = np.zeros((3, p.n - p.nb)), np.zeros(p.n - p.nb)
    concentration_gradient(p.nb, p.n, nl.pos, nl.rho, nl.w, *nl.pairs, sim.cst, numba.get_num_threads(),
                           grad, divr)
    return grad, divr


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


@pytest.mark.parametrize("dim, coefh, depth, expected_div, expected_grad, left_alone",
                         [(2, 1.0, 2, 1.852, 0.060, True), (2, 1.5, 2, 1.589, 0.148, True),
                          (2, 1.5, 3, 1.909, 0.0269, True), (2, 1.2, 3, 1.980, 0.0022, False),
                          (3, 1.0, 2, 2.695, 0.109, True), (3, 1.0, 3, 2.986, 0.00215, False),
                          (3, 1.5 * math.sqrt(2.0 / 3.0), 3, 2.918, 0.0233, True)])
def test_the_rows_below_the_surface_are_left_alone(dim, coefh, depth, expected_div, expected_grad, left_alone):
    """The rows below the surface row whose kernel the surface cuts, so grad C points into
    the fluid there and the shift would lift them into the surface: the second row at
    h/dp = 1.41 (coefh 1.0: div r 1.85, |grad C| 0.06/dp) and the second and third at the
    axisymmetric presets' 2.12 (coefh 1.5: 1.59 and 0.15/dp, 1.91 and 0.03/dp) are left
    alone; the third at 1.70 (coefh 1.2), whose kernel is nearly whole (div r 1.98,
    |grad C| 0.002/dp), is shifted (the lattice sums of the 2D Wendland kernel, 2 %). In
    3D the second row at DualSPHysics' 1.73 (coefh 1.0: 2.70, 0.11/dp) is left alone and
    the third (2.99, 0.002/dp) shifted, as with DualSPHysics' threshold 2.75; at 2.12, the
    quarter-domain runs beside the axisymmetric ones, the third (2.92, 0.023/dp) is left
    alone too, which 2.75 did not."""
    sim, _ = _block(coefh=coefh, dim=dim)
    p = sim.particles
    grad, divr = _gradient(sim)
    pos = p.pos[:, p.nb:]
    h = sim.settings.h
    row = (pos[2] < -(depth - 1) * DP) & (pos[2] > -depth * DP) & (pos[0] > 2 * h) & (pos[0] < 0.6 - 2 * h)
    if dim == 3:
        row &= (pos[1] > 2 * h) & (pos[1] < 0.6 - 2 * h)
    assert row.sum() >= 1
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
