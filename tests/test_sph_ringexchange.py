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


def _block(r0_of, vel=None, ring_diffusion=1e-3):
    """Still water in r in [0, 1] m, z in [-0.6, 0]: a run whose ring radii are r0_of(pos)."""
    s = Settings(dim=2, dp=DP, axisymmetric=True, coefsound=10.0, coefh=1.0, h_water=0.6,
                 ring_diffusion=ring_diffusion)
    pts = lattice((0.0, 0.0, -0.6), (1.0, 0.0, 0.0), DP, 2)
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
