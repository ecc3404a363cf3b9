"""Water at rest on one pre-compressed lattice: the ``fill = "compressed"`` tanks.

A weakly compressible (Tait) column at rest whose free surface settles at z = 0 is filled to
the uncompressed height H that hydrostatic compression (p = rho0*g*(mass above)) brings to
the depth D:  D = 7/(6a)*((1 + a*H)^(6/7) - 1),  a = 7g/c0^2  (the integral of
rho0/rho(p) dz over the column). The floor is moved by less than dp/2 so that the column
holds a whole number of layers. Fluid and the solids standing in it (piston block, beach,
bodies) are cut from the same lattice at the heights the compression gives them, so the
spacing is dp across every fluid-solid contact, as in DualSPHysics' GenCase (Crespo et al.
2015, Comput. Phys. Commun. 187, 204-216); the mDBC ghosts carry the exact geometry.
"""

from __future__ import annotations

import numpy as np

from wectool.sph.generator import lattice, layers_for
from wectool.sph.settings import Settings


def compressed_height(a: float, h: float) -> float:
    """Height [m] of a Tait fluid column at rest whose uncompressed height is h [m]."""
    return 7.0 / (6.0 * a) * ((1.0 + a * h) ** (6.0 / 7.0) - 1.0)


def uncompressed_height(a: float, depth: float) -> float:
    """Inverse of :func:`compressed_height`."""
    return ((1.0 + 6.0 * a * depth / 7.0) ** (7.0 / 6.0) - 1.0) / a


def _column(settings: Settings, depth: float):
    """(a, layers, z_floor) of the compressed column of nominal ``depth`` [m]."""
    s = settings
    a = 7.0 * s.gravity / s.sound_speed(depth) ** 2
    n_layers = max(2, round(uncompressed_height(a, depth) / s.dp))
    return a, n_layers, -compressed_height(a, n_layers * s.dp)


def floor_height(settings: Settings, depth: float) -> float:
    """z [m] of the floor of the compressed column (within dp/2 of -``depth``)."""
    return _column(settings, depth)[2]


def still_water(settings: Settings, depth: float, lo_xy, hi_xy, solids=(), top: float = 0.0):
    """Fluid at rest over [lo_xy, hi_xy] whose free surface settles at z = 0, its floor and
    the particles of the solids standing in it, all on one lattice.

    The lattice is the uncompressed one; a point at lattice height z sits, once the fluid is
    compressed hydrostatically, at zc = z_f + C(s - z_f) - C(s - z) (C:
    :func:`compressed_height`, s the uncompressed surface; zc = z - s above it). Fluid and
    solids are told apart at zc; the fluid is returned uncompressed (the generator
    compresses it for the hydrostatic ``surface`` s), each solid's particles (inside it,
    within the boundary thickness of its surface) at zc, with their ghost vectors; a
    lattice point inside two solids belongs to the first. ``top`` [m]: highest solid point
    to generate. Returns a dict: fluid, surface, floor, floor_ghost, solids [(points,
    ghosts) per solid], z_floor.
    """
    s, dim = settings, settings.dim
    dp = s.dp
    a, n_layers, z_f = _column(s, depth)
    surface = z_f + n_layers * dp
    origin = (0.0, 0.0, z_f)
    thick = layers_for(s.h, dp)
    pts = lattice((lo_xy[0], lo_xy[1], z_f), (hi_xy[0], hi_xy[1], max(surface, surface + top)), dp, dim, origin)
    zc = pts.copy()
    below = pts[:, 2] <= surface
    zc[:, 2] = np.where(below, z_f + compressed_height(a, surface - z_f)
                        - compressed_height(a, np.maximum(surface - pts[:, 2], 0.0)), pts[:, 2] - surface)
    out = {"surface": surface, "z_floor": z_f, "solids": []}
    free = np.ones(len(pts), bool)  # not yet claimed by a solid (the first one wins)
    for solid in solids:
        d = solid.sdf(zc)
        x = zc[free & (d < 0) & (d > -thick)]
        ghost = 2.0 * (solid.closest_surface(x) - x)
        if dim == 2:
            ghost[:, 1] = 0.0
        out["solids"].append((x, ghost))
        free &= d >= 0
    out["fluid"] = pts[below & free]
    floor = lattice((lo_xy[0], lo_xy[1], z_f - thick), (hi_xy[0], hi_xy[1], z_f), dp, dim, origin)
    ghost = np.zeros_like(floor)
    ghost[:, 2] = 2.0 * (z_f - floor[:, 2])
    out["floor"], out["floor_ghost"] = floor, ghost
    return out
