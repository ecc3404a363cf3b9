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
