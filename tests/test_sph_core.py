"""SPH building blocks against independent references: kernel integrals, neighbour search
against brute force, mDBC first-order consistency, output files."""

import math

import h5py
import numpy as np
import pytest
from sph_cases import tank_case

from wectool import sph
from wectool.sph import boundaries, kernels, output
from wectool.sph.neighbours import Periodic


@pytest.mark.parametrize("dim", [2, 3])
def test_wendland_normalised_and_gradient(dim):
    h = 0.1
    ad = kernels.alpha_d(h, dim)
    r = np.linspace(0, 2 * h, 20001)
    w = np.array([kernels.wendland(x / h, ad) for x in r])
    shell = 2 * np.pi * r if dim == 2 else 4 * np.pi * r**2
    assert np.trapezoid(w * shell, r) == pytest.approx(1.0, rel=1e-6)
    fk = -5 * ad / h**2
    f = np.array([kernels.wendland_f(x / h, fk) for x in r])
    assert np.allclose(f[1:-1] * r[1:-1], np.gradient(w, r)[1:-1], atol=1e-3 * ad / h)


def _brute_kernel_sum(points, pos, h, ad, vol, shifts):
    s = np.zeros(len(points))
    for sh in shifts:
        d = np.linalg.norm(points[:, None, :] - (pos + sh)[None, :, :], axis=2)
        q = d / h
        s += (vol * np.where(q < 2, ad * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)).sum(axis=1)
    return s


@pytest.mark.parametrize("periodic", [False, True])
def test_cell_list_matches_brute_force(periodic):
    """Kernel sums at random points over disordered fluid: cell list == all pairs,
    periodic images included."""
    dp, length = 0.02, 0.3
    case, s = tank_case(2, dp, length, 0.2)
    rng = np.random.default_rng(1)
    pts, vel, surf = case.fluid[0]
    case.fluid[0] = (pts + rng.uniform(-0.3, 0.3, pts.shape) * dp * [1, 0, 1], vel, None)
    planes = [Periodic(0, 0.0, length)] if periodic else []
    if periodic:
        x = case.groups["tank"][0]
        floor = (x[:, 2] < 0) & (x[:, 0] >= 0) & (x[:, 0] < length)  # one period of floor
        case.groups["tank"] = tuple(a[floor] for a in case.groups["tank"])
    sim = sph.Simulation(case, s, periodic=planes)
    p = sim.particles
    probe = np.column_stack([rng.uniform(0, length, 200), np.zeros(200), rng.uniform(0, 0.25, 200)])
    got = output.kernel_sums(sim, probe)[:, 0]
    fluid = p.pos[:, p.fluid].T
    shifts = [np.zeros(3)] + ([np.array([length, 0, 0]), np.array([-length, 0, 0])] if periodic else [])
    want = _brute_kernel_sum(probe, fluid, s.h, kernels.alpha_d(s.h, 2), p.mass / p.rho[p.fluid],
                             shifts)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_mdbc_reproduces_linear_density(dim):
    """First-order corrected ghost interpolation: a linear density field is extrapolated
    to the boundary particles exactly (to round-off), walls, floor and corners alike."""
    dp = 0.05 if dim == 3 else 0.02
    case, s = tank_case(dim, dp, 0.5 if dim == 3 else 0.4, 0.3)
    sim = sph.Simulation(case, s)
    p, nl = sim.particles, sim.neighbours
    grad = np.array([3.0, 2.0 if dim == 3 else 0.0, -5.0])
    p.rho[:] = 1000.0 + grad @ p.pos
    boundaries.mdbc_density(p.pos, p.ghost, np.ones(p.nb, bool), p.nb, nl.pos, nl.rho, nl.w,
                            *nl.ghost_pairs, sim.cst, dim, p.rho)
    b = slice(0, p.nb)
    ghost = p.pos[:, b] + p.ghost[:, b]
    near = (ghost[2] < 0.15) & np.all(ghost >= -1e-9, axis=0)  # ghost inside the fluid block
    want = np.maximum(1000.0 + grad @ p.pos[:, b], 1000.0)
    assert near.sum() > 50
    np.testing.assert_allclose(p.rho[b][near], want[near], rtol=0, atol=1e-6)


def _all_pairs_rates(p, s, c0):
    """Accelerations (no gravity), continuity rates and fluid-neighbour counts by the
    formulas of :mod:`physics`, every pair of particles evaluated directly (numpy)."""
    h, m, rho0 = s.h, s.mass, s.rho0
    x, v, rho = p.pos.T, p.vel.T, p.rho
    prs = c0 * c0 * rho0 / 7 * ((rho / rho0) ** 7 - 1)
    r = x[:, None, :] - x[None, :, :]
    r2 = (r**2).sum(axis=2)
    q = np.sqrt(r2) / h
    fluid = np.arange(p.n) >= p.nb
    pair = (q < 2) & (r2 > 1e-18) & (fluid[:, None] | fluid[None, :])  # no boundary-boundary
    f = np.where(pair, -5 * kernels.alpha_d(h, s.dim) / h**2 * np.clip(1 - q / 2, 0, 1) ** 3, 0)
    vr = ((v[:, None, :] - v[None, :, :]) * r).sum(axis=2)
    eta2 = 0.01 * h * h
    rho_ab = (rho[:, None] + rho[None, :]) / 2
    visc = np.where(vr < 0, -s.alpha * c0 * h * vr / (r2 + eta2) / rho_ab, 0)
    coef = m * f * ((prs[:, None] + prs[None, :]) / np.outer(rho, rho) + visc)
    ace = -(coef[:, :, None] * r).sum(axis=1)
    ff = pair & fluid[:, None] & fluid[None, :]
    k = (rho0 / rho) ** 5  # Tait hydrostatic density gradient, second order over the pair
    hydro = -s.gravity / c0**2 * rho0 * (k[:, None] + k[None, :]) / 2
    psi = rho[None, :] - rho[:, None] + hydro * r[:, :, 2]
    diff = 2 * s.delta * h * c0 * psi * f * r2 / (r2 + eta2) * m / rho[None, :]
    drho = (m * f * vr).sum(axis=1) - np.where(ff, diff, 0).sum(axis=1)
    return ace.T, drho, (pair & fluid[None, :]).sum(axis=1)


@pytest.mark.parametrize("threads", [1, 2])
def test_pair_symmetric_interactions_match_all_pairs(threads):
    """The pair-symmetric kernel (each pair once, reactions to both particles through
    per-thread accumulators) against every pair evaluated directly: disordered, moving
    fluid in a DBC tank."""
    case, s = tank_case(2, 0.02, 0.3, 0.2, boundary="dbc", threads=threads)
    rng = np.random.default_rng(5)
    pts, _, surf = case.fluid[0]
    case.fluid[0] = (pts + rng.uniform(-0.2, 0.2, pts.shape) * 0.02 * [1, 0, 1],
                     rng.normal(0, 0.1, pts.shape) * [1, 0, 1], surf)
    sim = sph.Simulation(case, s)
    p = sim.particles
    ace, drho, nfluid = _all_pairs_rates(p, s, sim.c0)
    got = sim.ace.copy()
    got[:, p.fluid] -= sim.gravity[:, None]
    np.testing.assert_allclose(got, ace, rtol=0, atol=1e-9 * np.abs(ace).max())
    np.testing.assert_allclose(sim.drho, drho, rtol=0, atol=1e-9 * np.abs(drho).max())
    assert np.array_equal(sim.nfluid, nfluid)


def test_time_series_and_snapshots(tmp_path):
    case, s = tank_case(2, 0.04, 0.4, 0.2)
    probes = [sph.Probe("p", "pressure", (0.2, 0, 0.05)), sph.Probe("eta", "elevation", (0.2, 0, 0)),
              sph.Probe("u", "velocity", (0.2, 0, 0.1))]
    sim = sph.Simulation(case, s, probes=probes)
    sim.run(0.05, output=tmp_path / "ts.h5", every=0.01, snapshots=tmp_path / "snap",
            snapshot_every=0.025, progress=False)
    with h5py.File(tmp_path / "ts.h5") as f:
        assert f["time"].shape[0] == f["p"].shape[0] >= 5
        assert f["u"].shape[1] == 3 and f["force/tank"].shape[1] == 3
        # still water: hydrostatic pressure 0.15 m down (5 %: the pressure noise of the
        # unsettled lattice), the level at 0.2 m, no flow (1 % of sqrt(g*depth))
        assert f["p"][:, 0].mean() == pytest.approx(1000 * 9.81 * (0.2 - 0.05), rel=0.05)
        assert abs(f["eta"][-1, 0] - 0.2) < 0.02
        assert np.abs(f["u"][:]).max() < 0.01 * math.sqrt(9.81 * 0.2)
        # the floor carries the water's weight
        assert f["force/tank"][-1, 2] == pytest.approx(-1000 * 9.81 * 0.4 * 0.2, rel=0.03)
    with h5py.File(tmp_path / "snap.h5") as f:
        assert len(f) >= 2 and f["snap_00000/pos"].shape == (sim.particles.n, 3)
    import meshio

    m = meshio.read(tmp_path / "snap_0001.vtu")
    assert m.points.shape[0] == sim.particles.n and "pressure" in m.point_data


def test_settings_errors():
    from wectool.domain.errors import SceneError

    with pytest.raises(SceneError, match="sph.boundary"):
        sph.Settings(boundary="free")
    with pytest.raises(SceneError, match="sph.dim"):
        sph.Settings(dim=4)
    with pytest.raises(SceneError, match="sph.visco_bound"):
        sph.Settings(visco_bound=-0.5)


def _channel(u0, **settings):
    """Water 0.1 m deep flowing at u0 [m/s] over a flat floor in a 2D channel, periodic
    over 0.2 m (dp 0.01 m), with a pressure probe 0.03 m above the floor."""
    dp, length, depth = 0.01, 0.2, 0.1
    case, s = tank_case(2, dp, length, depth, **settings)
    x, g = case.groups["tank"]
    floor = (x[:, 2] < 0) & (x[:, 0] >= 0) & (x[:, 0] < length)
    case.groups["tank"] = (x[floor], g[floor])
    pts, _, surf = case.fluid[0]
    case.fluid[0] = (pts, np.tile([u0, 0, 0], (len(pts), 1)), surf)
    return sph.Simulation(case, s, periodic=[Periodic(0, 0.0, length)],
                          probes=[sph.Probe("p", "pressure", (0.1, 0, 0.03))])


def test_periodic_channel_uniform_flow():
    """Uniform flow over a flat floor in a periodic channel: particles wrap around, the
    flow stays uniform along the channel (no seam at the period) and hydrostatic; it only
    slows by the floor's (artificial-viscosity) friction."""
    length, depth, u0 = 0.2, 0.1, 0.2
    sim = _channel(u0)
    ids0 = np.sort(sim.particles.ids)
    sim.run(0.6, progress=False)  # the fluid travels 0.12 m: most particles wrapped
    p = sim.particles
    assert np.array_equal(np.sort(p.ids), ids0)
    assert p.pos[0, p.fluid].min() >= 0 and p.pos[0, p.fluid].max() < length
    u, x = p.vel[0, p.fluid], p.pos[0, p.fluid]
    assert u.mean() == pytest.approx(u0, rel=0.06) and np.abs(p.vel[2, p.fluid]).max() < 0.05 * u0
    bins = [u[(x >= a) & (x < a + length / 4)].mean() for a in np.arange(4) * length / 4]
    assert np.ptp(bins) < 0.02 * u0
    assert sim.sample()["p"][0] == pytest.approx(1000 * 9.81 * (depth - 0.03), rel=0.03)


def test_free_slip_floor_keeps_the_channel_flow():
    """visco_bound = 0 (DualSPHysics' ViscoBoundFactor): the floor exerts no shear, so the
    channel's streamwise momentum is conserved (to 1e-3 over 1.2 s; the pressure term has
    no mean tangential part over a flat floor), where the artificial viscosity's floor
    friction (visco_bound = 1) takes 5 % of it (a Stokes layer: deficit 3.3 % at 0.6 s, 5.2 %
    at 1.2 s)."""
    u0 = 0.2
    for visco_bound, low, high in ((0.0, -1e-3, 1e-3), (1.0, 0.02, 0.10)):
        sim = _channel(u0, visco_bound=visco_bound)
        sim.run(1.2, progress=False)
        p = sim.particles
        deficit = 1.0 - p.vel[0, p.fluid].mean() / u0
        assert low < deficit < high, (visco_bound, deficit)
