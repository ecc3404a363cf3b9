"""Particle generation (cylinders, meshes) and prescribed boundary motion."""

import math

import numpy as np
import pytest
import trimesh
from sph_cases import tank_case

from wectool import sph


def test_mesh_box_matches_analytic_box():
    dp, th = 0.05, 0.15
    box = sph.Box((0.0, 0.0, 0.0), (0.5, 0.4, 0.3))
    mesh = sph.Mesh(trimesh.creation.box(extents=(0.5, 0.4, 0.3)).apply_translation((0.25, 0.2, 0.15)))
    xb, gb = sph.solid_layers(box, dp, 3, th)
    xm, gm = sph.solid_layers(mesh, dp, 3, th)
    order_b, order_m = np.lexsort(xb.T), np.lexsort(xm.T)
    np.testing.assert_allclose(xm[order_m], xb[order_b], atol=1e-12)
    # ghost = mirror across the nearest face (ties between faces may pick either)
    np.testing.assert_allclose(np.linalg.norm(gm[order_m], axis=1),
                               np.linalg.norm(gb[order_b], axis=1), atol=1e-9)
    filled = sph.fluid_fill(mesh, dp, 3)
    assert len(filled) == 10 * 8 * 6


@pytest.mark.parametrize("dim, centring, lo, hi", [
    (3, "cell", (0.1, -0.1, -0.1), (0.4, 0.2, 0.1)),  # faces half-way between lattice planes
    (3, "node", (0.1, -0.1, -0.1), (0.4, 0.2, 0.1)),  # faces on lattice planes: particles on them
    (3, "node", (0.125, -0.125, -0.125), (0.425, 0.225, 0.125)),
    (2, "cell", (0.1, 0.0, -0.1), (0.4, 0.0, 0.1)),
])
def test_binary_stl_box_gives_the_particles_of_the_box(tmp_path, dim, centring, lo, hi):
    """A box written to a binary STL (float32 vertices) and read back is the analytic Box:
    the same boundary particles and ghost vectors, fluid fill and mass properties."""
    dp, th = 0.05, 0.15
    ext, mid = np.subtract(hi, lo), 0.5 * np.add(hi, lo)
    if dim == 2:
        ext[1] = 1.0  # a prism across the 2D plane y = 0
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=ext).apply_translation(mid).export(path)
    stored = trimesh.load(path, force="mesh").vertices
    assert np.any(stored != np.round(stored, 6))  # single precision: 0.1 is 0.10000000149
    box, mesh = sph.Box(lo, hi), sph.Mesh(path)
    xb, gb = sph.solid_layers(box, dp, dim, th, centring=centring)
    xm, gm = sph.solid_layers(mesh, dp, dim, th, centring=centring)
    ob, om = np.lexsort(xb.T), np.lexsort(xm.T)
    assert len(xm) == len(xb) > 0
    np.testing.assert_array_equal(xm[om], xb[ob])
    # each ghost is the mirror image across the nearest face: |g| = 2*distance to the surface
    np.testing.assert_allclose(np.linalg.norm(gb, axis=1), -2.0 * box.sdf(xb), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(gm[om], axis=1), np.linalg.norm(gb[ob], axis=1), atol=1e-12)
    fb, fm = sph.fluid_fill(box, dp, dim, centring=centring), sph.fluid_fill(mesh, dp, dim, centring=centring)
    np.testing.assert_array_equal(fm[np.lexsort(fm.T)], fb[np.lexsort(fb.T)])
    for qb, qm in zip(sph.mass_properties(box, dp, dim, 500.0, centring),
                      sph.mass_properties(mesh, dp, dim, 500.0, centring)):
        np.testing.assert_array_equal(qm, qb)


def test_mesh_cylinder_mass_properties_converge_to_the_exact_integrals(tmp_path):
    """Cylinder r, L from a binary STL: m = rho pi r^2 L, CoG on the axis, I_zz = m r^2/2,
    I_xx = I_yy = m (3 r^2 + L^2)/12; the lattice-cell sums converge at O(dp/r)."""
    rho, r, length, c = 700.0, 0.1, 0.3, np.array([0.5037, 0.2113, 0.0])
    path = tmp_path / "cylinder.stl"
    trimesh.creation.cylinder(radius=r, height=length, sections=64).apply_translation(c).export(path)
    mesh = sph.Mesh(path)
    m0 = rho * math.pi * r * r * length  # the 64-gon holds 0.16 % less
    i_zz, i_xx = m0 * r * r / 2, m0 * (3 * r * r + length**2) / 12
    for dp in (0.03, 0.015, 0.0075):
        m, cog, inertia = sph.mass_properties(mesh, dp, 3, rho)
        assert abs(m / m0 - 1) < 0.4 * dp / r
        assert np.abs(cog - c).max() < 0.2 * dp
        assert abs(inertia[2, 2] / i_zz - 1) < 0.8 * dp / r
        np.testing.assert_allclose(np.diag(inertia)[:2] / i_xx - 1, 0.0, atol=0.8 * dp / r)


def test_cylinder_layers_and_ghosts():
    dp, r, th = 0.02, 0.2, 0.06
    cyl = sph.Cylinder((0.0, 0.0), r, -0.3, 0.1)
    x, g = sph.solid_layers(cyl, dp, 3, th)
    shell = math.pi * (r**2 - (r - th) ** 2) * (0.4 - 2 * th) + 2 * math.pi * r**2 * th
    assert len(x) * dp**3 == pytest.approx(shell, rel=0.05)
    side = (x[:, 2] > -0.3 + th) & (x[:, 2] < 0.1 - th)
    rad = np.hypot(x[side, 0], x[side, 1])
    rad_ghost = np.hypot(*(x[side] + g[side])[:, :2].T)
    np.testing.assert_allclose(rad_ghost - r, r - rad, atol=1e-12)  # mirrored across the wall
    fluid = sph.fluid_fill(sph.Box((-0.4, -0.4, -0.3), (0.4, 0.4, 0.0)), dp, 3, exclude=[cyl])
    assert np.all(np.hypot(fluid[:, 0], fluid[:, 1]) > r)


def test_piston_pushes_fluid():
    """A wall moved by a prescribed motion displaces the fluid: with a level surface the
    fluid's centre of mass moves by half the stroke."""
    dp, length, depth, stroke, t_move = 0.02, 0.4, 0.2, 0.06, 0.6
    case, s = tank_case(2, dp, length, depth)
    x, g = case.groups.pop("tank")
    wall = (x[:, 0] < 0) & (x[:, 2] > 0)
    case.add_boundary("piston", x[wall], g[wall])
    case.add_boundary("tank", x[~wall], g[~wall])
    ramp = lambda t: min(t / t_move, 1.0)  # noqa: E731
    motion = sph.PrescribedMotion(
        case.group_ids["piston"], lambda t: np.array([stroke * ramp(t), 0, 0]),
        lambda t: np.array([stroke / t_move if t < t_move else 0.0, 0, 0]))
    sim = sph.Simulation(case, s, hooks=[motion])
    x0 = sim.particles.pos[0, sim.particles.fluid].mean()
    sim.run(1.2, progress=False)
    p = sim.particles
    idx = sim.group_index("piston")
    np.testing.assert_allclose(p.pos[:, idx], p.ref[:, idx] + [[stroke], [0], [0]], atol=1e-12)
    shift = p.pos[0, p.fluid].mean() - x0
    assert shift == pytest.approx(stroke / 2, rel=0.1)
