"""Hydrostatics of the WaveBot against the analytic cylinder + cone formulas."""

import math

import numpy as np
import pytest

from wectool import MeshError, wavebot
from wectool.domain.meshfiles import read_mesh, write_gdf, write_mesh
from wectool.validation import references

R, R_BOT, Z_WALL, DRAFT = 0.88, 0.35, -0.16, 0.53


def analytic_volume(z_cut: float) -> float:
    """Volume of the WaveBot below body-frame height z_cut (cylinder over cone frustum)."""
    h_cone = DRAFT + Z_WALL  # 0.37 m of cone

    def r_cone(z):  # radius on the cone, z in [-0.53, -0.16]
        return R_BOT + (R - R_BOT) * (z + DRAFT) / h_cone

    zc = min(z_cut, Z_WALL)
    if zc <= -DRAFT:
        return 0.0
    a, b = R_BOT, r_cone(zc)
    v = math.pi * (zc + DRAFT) / 3 * (a * a + a * b + b * b)
    if z_cut > Z_WALL:
        v += math.pi * R**2 * (z_cut - Z_WALL)
    return v


def test_wavebot_hydrostatics_exact():
    dev = wavebot()
    hs = dev.hydrostatics()
    assert hs.volume == pytest.approx(analytic_volume(0.0), rel=1e-12)
    paper = references.wavebot_study()["device"]
    assert hs.volume == pytest.approx(paper["displaced_volume_m3"], rel=3e-3)  # given to 3 figures
    assert hs.waterplane_area == pytest.approx(math.pi * R**2, rel=1e-12)
    assert hs.stiffness == pytest.approx(1000 * 9.81 * math.pi * R**2, rel=1e-12)
    # centre of buoyancy from the analytic first moments of cylinder + frustum
    zs = np.linspace(-DRAFT, 0.0, 200001)
    area = np.pi * np.interp(zs, [-DRAFT, Z_WALL, 0.0], [R_BOT, R, R]) ** 2
    zb = np.trapezoid(area * zs, zs) / np.trapezoid(area, zs)
    assert hs.center_of_buoyancy[2] == pytest.approx(zb, rel=1e-6)


@pytest.mark.parametrize("z", [-0.15, -0.05, 0.0, 0.1, 0.16, 0.2, 0.3, 0.45, 0.52])
def test_submerged_volume_vs_heave(z):
    dev = wavebot(freeboard=0.2)
    assert dev.submerged_volume(z) == pytest.approx(analytic_volume(-z), rel=1e-10, abs=1e-14)


def test_waterplane_area_narrows_below_the_wall():
    hull = wavebot().hull
    assert hull.waterplane_area(0.1) == pytest.approx(math.pi * R**2)
    # raised by 0.3 m: the water cuts the cone at z = -0.3
    r = R_BOT + (R - R_BOT) * (-0.3 + DRAFT) / 0.37
    assert hull.waterplane_area(0.3) == pytest.approx(math.pi * r * r, rel=1e-12)
    # the exact restoring force is the derivative of buoyancy: dF/dz = -rho g A_wp
    dev = wavebot()
    dz = 1e-6
    slope = (dev.restoring_force(0.3 + dz) - dev.restoring_force(0.3 - dz)) / (2 * dz)
    assert slope == pytest.approx(-1000 * 9.81 * math.pi * r * r, rel=1e-6)


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".gdf"])
def test_mesh_file_hydrostatics(tmp_path, suffix):
    exact = wavebot().hydrostatics()
    mesh = wavebot().hull.to_triangles(n_theta=256, max_edge=0.02)
    path = tmp_path / f"wavebot{suffix}"
    write_mesh(path, mesh)
    hull = read_mesh(path)
    assert hull.closed
    assert hull.submerged_volume(0.0) == pytest.approx(exact.volume, rel=1e-3)
    assert hull.waterplane_area(0.0) == pytest.approx(exact.waterplane_area, rel=1e-3)
    assert hull.center_of_buoyancy(0.0)[2] == pytest.approx(exact.center_of_buoyancy[2], rel=1e-3)
    assert hull.submerged_volume(0.3) == pytest.approx(analytic_volume(-0.3), rel=1e-3)


def test_gdf_symmetry_flags_and_open_waterline(tmp_path):
    """A half-hull GDF with ISY = 1, wetted part only (open at z = 0), gives the full volume."""
    mesh = wavebot().hull.to_triangles(n_theta=128, max_edge=0.02)
    tri = mesh.vertices[mesh.faces]
    keep = (tri[:, :, 1].min(axis=1) >= -1e-12) & (tri[:, :, 2].max(axis=1) <= 1e-12)
    faces = mesh.faces[keep]
    path = tmp_path / "half.gdf"
    write_gdf(path, mesh.vertices, faces)
    text = path.read_text().splitlines()
    text[2] = "0 1"
    path.write_text("\n".join(text))
    hull = read_mesh(path)
    assert not hull.closed
    assert hull.submerged_volume(0.0) == pytest.approx(wavebot().hydrostatics().volume, rel=1e-3)
    with pytest.raises(MeshError, match="open at the waterline"):
        hull.submerged_volume(-0.1)
