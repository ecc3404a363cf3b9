"""Ring splitting of the axisymmetric mode (wectool.sph.ringsplit).

References: conservation (ring mass, momentum and the mass-weighted centre exactly), the
placement rule (no child closer than CLEARANCE*dp to any particle), and a run that
splits on its own and continues with every per-particle array grown.
"""

import numpy as np
import pytest

from wectool.sph.generator import Case, lattice
from wectool.sph.ringsplit import CLEARANCE, split_heavy_rings
from wectool.sph.runner import Simulation
from wectool.sph.settings import Settings

DP = 0.05


def _tank(ring_split=2.0):
    """Still water in r in [0, 1] m, z in [-0.6, 0] on the dp lattice, but for a patch near
    the axis (r < 0.3 m, -0.45 < z < -0.15 m) filled with heavy rings (w = 4) on a lattice
    of spacing 2 dp, the area a ring of w = 4 occupies: 9 rings, each 1.5 dp from the plain
    lattice and 2 dp from its mirror image."""
    s = Settings(dim=2, dp=DP, axisymmetric=True, coefsound=10.0, coefh=1.0, h_water=0.6,
                 ring_split=ring_split)
    pts = lattice((0.0, 0.0, -0.6), (1.0, 0.0, 0.0), DP, 2)
    patch = (pts[:, 0] < 0.3) & (pts[:, 2] > -0.45) & (pts[:, 2] < -0.15)
    heavy = lattice((0.0, 0.0, -0.45), (0.3, 0.0, -0.15), 2 * DP, 2, origin=(0.0, 0.0, -0.45))
    pts = np.concatenate([pts[~patch], heavy])
    case = Case(dim=2, dp=DP)
    rng = np.random.default_rng(3)
    case.add_fluid(pts, velocity=rng.normal(0.0, 0.05, pts.shape) * [1, 0, 1])
    sim = Simulation(case, s)
    p = sim.particles
    heavy = (p.pos[0] < 0.3) & (p.pos[2] > -0.45) & (p.pos[2] < -0.15)
    p.r0 = np.where(heavy, 4.0 * p.pos[0], p.r0)
    return sim, heavy


def test_split_conserves_mass_momentum_and_centre():
    sim, heavy = _tank()
    p = sim.particles
    ids0, n0 = p.ids.copy(), p.n
    mass, mom = p.r0.sum(), (p.r0 * p.vel).sum(1)
    centre = (p.r0 * p.pos).sum(1)
    k = split_heavy_rings(sim)
    assert k == heavy.sum() == 9
    assert p.n == n0 + k and sim.ace.shape[1] == p.n and sim.drho.shape[0] == p.n
    assert sorted(set(p.ids)) == sorted(p.ids) and np.all(p.ids[:n0] == ids0)
    assert p.r0.sum() == pytest.approx(mass, rel=1e-14)
    assert np.allclose((p.r0 * p.vel).sum(1), mom, atol=1e-12 * np.abs(p.r0 * p.vel).sum())
    assert np.allclose((p.r0 * p.pos).sum(1), centre, atol=1e-12 * np.abs(p.r0 * p.pos).sum())
    # every child clears all other particles and the mirror images
    new = np.arange(n0, p.n)
    d = np.hypot(p.pos[0][new, None] - p.pos[0][None], p.pos[2][new, None] - p.pos[2][None])
    d[np.arange(k), new] = np.inf
    mirror = np.hypot(p.pos[0][new, None] + p.pos[0][None], p.pos[2][new, None] - p.pos[2][None])
    assert min(d.min(), mirror.min()) >= CLEARANCE * DP * (1 - 1e-12)


def test_run_splits_heavy_rings_and_goes_on():
    """The run splits the patch's rings itself, steps on with every array grown, and keeps
    the total mass; with ring_split = 0 the count stays."""
    sim, heavy = _tank()
    n0, mass = sim.particles.n, sim.particles.r0.sum()
    for _ in range(20):
        sim.step()
    p = sim.particles
    w = p.r0 / np.maximum(p.pos[0], sim.r_min)
    assert p.n >= n0 + heavy.sum()
    assert w.max() <= 2.0 + 0.1
    assert p.r0.sum() == pytest.approx(mass, rel=1e-12)
    off, _ = _tank(ring_split=0.0)
    for _ in range(3):
        off.step()
    assert off.particles.n == n0


def test_checkpoint_of_a_grown_run_resumes_bit_identical(tmp_path):
    """A checkpoint written after splits holds more particles than the case builds: the
    restored run takes them and goes on as the uninterrupted one."""
    from wectool.sph import checkpoint

    def tank():
        sim, _ = _tank()
        sim.settings.threads = 1
        return sim

    whole = tank()
    for _ in range(8):
        whole.step()
    first = tank()
    for _ in range(4):
        first.step()
    path = checkpoint.save(first, tmp_path / "c.h5")
    second, _ = _tank()
    second.settings.threads = 1
    n_built = second.particles.n
    checkpoint.restore(second, path)
    assert second.particles.n == first.particles.n > n_built
    for _ in range(4):
        second.step()
    for name in ("pos", "vel", "rho", "r0", "ids"):
        np.testing.assert_array_equal(getattr(second.particles, name), getattr(whole.particles, name))
