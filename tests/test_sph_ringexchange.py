"""Ring-mass exchange of the axisymmetric mode (wectool.sph.ringexchange).

References: conservation (total ring mass and vertical momentum to round-off, whatever the
weights), the continuum limit (the exchange rate is r*D*laplacian(w), Brookshaw's SPH
Laplacian, for a smooth w field), and that it relaxes heavy rings towards w = 1.
"""

import numpy as np
import pytest

from wectool.sph.generator import Case, lattice
from wectool.sph.ringexchange import exchange_ring_mass
from wectool.sph.runner import Simulation
from wectool.sph.settings import Settings

DP = 0.05


def _block(r0_of, vel=None, ring_diffusion=1e-3, radius=1.0):
    """Still water in r in [0, radius] m, z in [-0.6, 0]: a run whose ring radii are r0_of(pos)."""
    s = Settings(dim=2, dp=DP, axisymmetric=True, coefsound=10.0, coefh=1.0, h_water=0.6,
                 ring_diffusion=ring_diffusion)
    pts = lattice((0.0, 0.0, -0.6), (radius, 0.0, 0.0), DP, 2)
    case = Case(dim=2, dp=DP)
    case.add_fluid(pts, velocity=vel(pts) if vel is not None else None)
    sim = Simulation(case, s)
    sim.particles.r0 = r0_of(sim.particles.pos)
    sim.dt = 1e-3
    return sim


def test_mass_and_vertical_momentum_are_conserved():
    """Random ring weights w in [0.5, 3] and random velocities: sum(r0) (mass/(2 pi m)) and
    sum(r0*v_z) (vertical momentum) unchanged to round-off by 100 exchange steps, while the
    spread of w falls."""
    rng = np.random.default_rng(1)
    sim = _block(lambda pos: pos[0] * rng.uniform(0.5, 3.0, pos.shape[1]),
                 vel=lambda pts: rng.normal(0.0, 0.1, pts.shape), ring_diffusion=5e-3)
    p = sim.particles
    r = np.maximum(p.pos[0], sim.r_min)
    near = p.pos[0] < 2 * sim.settings.h  # where the diffusivity is full (it falls off as (h/r)^2)
    mass0, mom0, spread0 = p.r0.sum(), (p.r0 * p.vel[2]).sum(), np.std((p.r0 / r)[near])
    for _ in range(100):
        exchange_ring_mass(sim)
    assert p.r0.sum() == pytest.approx(mass0, rel=1e-13)
    assert (p.r0 * p.vel[2]).sum() == pytest.approx(mom0, abs=1e-13 * np.abs(p.r0 * p.vel[2]).sum())
    assert np.std((p.r0 / r)[near]) < 2 / 3 * spread0


def test_no_trades_beyond_the_reach():
    """On a block out to r = 3 m (REACH*h = 2.24 m at h = 0.071 m) with random weights: the
    total ring mass is conserved to round-off across the reach (a pair is cut whole, by its
    mean radius), the rings beyond it keep their weights, and those inside it still trade."""
    from wectool.sph.ringexchange import REACH

    rng = np.random.default_rng(3)
    sim = _block(lambda pos: pos[0] * rng.uniform(0.5, 3.0, pos.shape[1]), ring_diffusion=5e-3, radius=3.0)
    p, h = sim.particles, sim.settings.h
    mass0, r0_before = p.r0.sum(), p.r0.copy()
    exchange_ring_mass(sim)
    assert p.r0.sum() == pytest.approx(mass0, rel=1e-13)
    beyond, inside = p.pos[0] > REACH * h + h, p.pos[0] < REACH * h - h
    assert np.array_equal(p.r0[beyond], r0_before[beyond])
    assert np.all(p.r0[inside] != r0_before[inside])


def test_rate_is_the_laplacian_of_the_ring_weight():
    """w = 1 + eps*z^2 (laplacian 2*eps) away from the axis and the block's edges: the
    exchange rate is r*D*2*eps within 5 %, D = ring_diffusion*h*c0*(h/r)^2."""
    eps = 0.5
    sim = _block(lambda pos: pos[0] * (1.0 + eps * pos[2] ** 2))
    p, s = sim.particles, sim.settings
    r0_before = p.r0.copy()
    exchange_ring_mass(sim)
    rate = (p.r0 - r0_before) / sim.dt
    inner = (p.pos[0] > 0.4) & (p.pos[0] < 0.6) & (p.pos[2] < -0.2) & (p.pos[2] > -0.4)
    r = p.pos[0, inner]
    expected = r * s.ring_diffusion * s.h * sim.c0 * (s.h / r) ** 2 * 2 * eps
    assert np.allclose(rate[inner] / expected, 1.0, atol=0.05), (rate[inner] / expected).round(3)


def test_pair_lists_see_every_exchange_pair():
    """The exchange runs over the step's interaction lists (pair-symmetric, mirror images
    one-sided): on a jittered block with random weights and velocities its rates equal the
    sum over every pair within 2h, mirror images across the axis included, written out
    pair by pair (1e-12)."""
    from wectool.sph.kernels import wendland_f
    from wectool.sph.physics import FK

    rng = np.random.default_rng(2)
    sim = _block(lambda pos: pos[0] * rng.uniform(0.5, 3.0, pos.shape[1]),
                 vel=lambda pts: rng.normal(0.0, 0.1, pts.shape) * [1, 0, 1], ring_diffusion=5e-3)
    p, s = sim.particles, sim.settings
    p.pos[...] = np.abs(p.pos + rng.normal(0.0, 0.1 * DP, p.pos.shape) * [[1.0], [0.0], [1.0]])
    sim._rebuild()
    r0, vel, pos = p.r0.copy(), p.vel.copy(), p.pos.copy()
    exchange_ring_mass(sim)
    h, fk, diffusivity = s.h, sim.cst[FK], s.ring_diffusion * s.h * sim.c0
    r = np.maximum(pos[0], sim.r_min)
    rate, mom = np.zeros(p.n), np.zeros((2, p.n))
    for i in range(p.nb, p.n):
        for sign in (1.0, -1.0):  # the partner, or its mirror image across the axis
            d2 = (pos[0, i] - sign * pos[0]) ** 2 + (pos[2, i] - pos[2]) ** 2
            for k in np.flatnonzero((d2 < 4 * h * h) & (d2 > 1e-18)):
                q = diffusivity * (h / max(0.5 * (r[i] + r[k]), h)) ** 2 * DP * DP * (r[i] + r[k]) \
                    * -wendland_f(np.sqrt(d2[k]) / h, fk) * (r0[k] / r[k] - r0[i] / r[i])
                donor = k if q > 0.0 else i
                rate[i] += q
                mom[:, i] += q * vel[[0, 2], donor]
    np.testing.assert_allclose(sim.ring_rate, rate, rtol=0, atol=1e-12 * np.abs(rate).max())
    np.testing.assert_allclose(sim.ring_momentum[[0, 2]], mom, rtol=0, atol=1e-12 * np.abs(mom).max())
