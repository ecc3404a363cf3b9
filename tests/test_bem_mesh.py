"""Panel meshes of wectool.bem.mesh: geometry against the hull's exact hydrostatics."""

import numpy as np
import pytest

import wectool
from wectool.bem import solve
from wectool.bem.mesh import panel_mesh
from wectool.domain.errors import SceneError


def test_axisymmetric_mesh_reproduces_hydrostatics():
    dev = wectool.wavebot()
    hs = dev.hydrostatics()
    m = panel_mesh(dev.hull, panel_size=0.05)
    body = ~m.is_lid
    # divergence theorem over body + lid: V = int z n_z dS; waterplane = -int n_z dS (body)
    vol = np.sum(m.centroids[body, 2] * m.normals[body, 2] * m.areas[body])
    assert vol == pytest.approx(hs.volume, rel=2e-3)
    assert -np.sum(m.normals[body, 2] * m.areas[body]) == pytest.approx(hs.waterplane_area, rel=1e-6)
    assert np.all(m.normals[m.is_lid, 2] < -0.999)  # the lid looks into the body
    assert np.all(m.vertices[..., 2] <= 1e-12)  # the dry freeboard is not panelled
    # symmetry as data: sector s is sector 0 turned by 2 pi s / N
    N, M = m.n_sectors, m.n_strip
    th = 2 * np.pi / N * 3
    rot = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    assert np.allclose(m.centroids[3 * M:4 * M], m.centroids[:M] @ rot.T)


def test_refinement_toward_waterline_and_corners():
    dev = wectool.wavebot()
    m = panel_mesh(dev.hull, panel_size=0.1, lid=False)
    strip = m.vertices[: m.n_strip]
    lengths = np.linalg.norm(strip[:, 1] - strip[:, 0], axis=1)
    z_top = strip[:, 0, 2]
    assert lengths[0] < 0.35 * 0.1  # first panel at the waterline
    knuckle = np.argmin(np.abs(z_top + 0.16))  # panel starting at the knuckle z = -0.16
    assert lengths[knuckle] < 0.35 * 0.1 and lengths.max() <= 0.1 + 1e-9


def test_mesh_errors():
    dev = wectool.wavebot()
    with pytest.raises(SceneError, match="panel_size"):
        panel_mesh(dev.hull, panel_size=5.0)
    with pytest.raises(SceneError, match="n_theta"):
        panel_mesh(dev.hull, n_theta=2)
    with pytest.raises(SceneError, match="lid_depth"):
        panel_mesh(dev.hull, lid_depth=2.0)


def test_imported_triangle_mesh_agrees_with_axisymmetric_solution():
    """The WaveBot as a closed triangle mesh (freeboard included): clipped at z = 0, fan lid,
    no symmetry; A33, B33, |X3| within 3 % of the axisymmetric mesh."""
    dev = wectool.wavebot()
    tri = dev.hull.to_triangles(n_theta=24, max_edge=0.12)
    mdev = wectool.Device(tri, mass=858.0)
    om = [2 * np.pi * 0.6]
    a = solve(mdev, om, infinite_frequency=False, lid_panel_size=0.3)
    b = solve(dev, om, panel_size=0.1, infinite_frequency=False)
    assert a.mesh["sectors"] == 1 and a.mesh["lid_panels"] > 0
    assert np.all(a.mesh["panels"] > 0)
    for x, y in ((a.added_mass, b.added_mass), (a.radiation_damping, b.radiation_damping),
                 (np.abs(a.excitation_force), np.abs(b.excitation_force))):
        assert x[0, 0, 0] == pytest.approx(y[0, 0, 0], rel=0.03)
