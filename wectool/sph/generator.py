"""Particle generation: fluid fills and boundary layers for boxes, cylinders and meshes.

All particles sit on one global lattice, cell-centred ``origin + (i + 1/2)*dp`` by default
(``centring="cell"``), or on the nodes ``origin + i*dp`` (``centring="node"``, the points of
DualSPHysics' GenCase, which puts boundary particles on the drawn surface and the mDBC
interface dp/2 in front of them: draw the walls dp/2 further out to get its positions).
A wall whose interface lies half-way between two lattice planes (on a multiple of dp for
"cell", on an odd multiple of dp/2 for "node") has its fluid at dp/2 inside and its
boundary layers at dp/2, 3dp/2, ... outside: the mDBC interface is the geometric wall.
Mixing centrings in one case misplaces them by dp/2. Boundary layers are as thick as the
kernel support (ceil(2h/dp) layers: no fluid particle can see past them). Each boundary
particle gets the vector to its mDBC ghost node, the mirror image across the nearest
interface point: ghost = 2*closest(x) - x (edges and corners are mirrored through the
edge or corner point).

Shapes give ``sdf(points)`` (signed distance to the surface, > 0 outside the shape) and
``closest(points)``, both on (m, 3) arrays. A shape used as a tank is solid *outside*.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wectool.domain.errors import SceneError
from wectool.sph.particles import Particles


@dataclass
class Box:
    """Axis-aligned box [lo, hi] [m]; lo_y == hi_y makes it a 2D (x-z) rectangle."""

    lo: tuple
    hi: tuple

    def closest(self, x):
        return np.clip(x, self.lo, self.hi)

    def sdf(self, x):
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        d = np.maximum(lo - x, x - hi)  # > 0 outside along an axis
        if lo[1] == hi[1]:
            d[:, 1] = -np.inf
        outside = np.linalg.norm(np.maximum(d, 0.0), axis=1)
        return np.where(np.all(d <= 0, axis=1), d.max(axis=1), outside)

    def closest_surface(self, x):
        """Closest point on the surface, for points inside or outside."""
        c = self.closest(x)
        inside = np.all(c == x, axis=1)
        if np.any(inside):
            xi = x[inside]
            lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
            d = np.concatenate([xi - lo, hi - xi], axis=1)
            if lo[1] == hi[1]:  # a 2D rectangle has no faces across y
                d[:, [1, 4]] = np.inf
            k = np.argmin(d, axis=1)
            ci = xi.copy()
            rows = np.arange(len(xi))
            ci[rows, k % 3] = np.where(k < 3, lo[k % 3], hi[k % 3])
            c[inside] = ci
        return c


@dataclass
class Cylinder:
    """Cylinder of ``radius`` around the vertical line through ``center`` (x, y), z0 <= z <= z1."""

    center: tuple
    radius: float
    z0: float
    z1: float

    def sdf(self, x):
        rad = np.hypot(x[:, 0] - self.center[0], x[:, 1] - self.center[1]) - self.radius
        ax = np.maximum(self.z0 - x[:, 2], x[:, 2] - self.z1)
        d = np.stack([rad, ax], axis=1)
        return np.where(np.all(d <= 0, axis=1), d.max(axis=1),
                        np.linalg.norm(np.maximum(d, 0.0), axis=1))

    def closest_surface(self, x):
        cx, cy = self.center
        dx, dy = x[:, 0] - cx, x[:, 1] - cy
        r = np.hypot(dx, dy)
        scale = np.where(r > 0, 1.0 / np.maximum(r, 1e-300), 0.0)
        rc = np.minimum(r, self.radius)
        zc = np.clip(x[:, 2], self.z0, self.z1)
        inside = (r <= self.radius) & (x[:, 2] >= self.z0) & (x[:, 2] <= self.z1)
        # inside: nearest of side wall, bottom or top
        d_side, d_bot, d_top = self.radius - r, x[:, 2] - self.z0, self.z1 - x[:, 2]
        to_side = inside & (d_side <= np.minimum(d_bot, d_top))
        rc = np.where(to_side, self.radius, rc)
        zc = np.where(inside & ~to_side, np.where(d_bot < d_top, self.z0, self.z1), zc)
        return np.stack([cx + dx * scale * rc, cy + dy * scale * rc, zc], axis=1)


@dataclass
class Mesh:
    """Closed triangle mesh (a trimesh.Trimesh or a file path readable by trimesh), moved
    by ``offset`` (x, y, z) [m].

    Vertices stored in single precision (binary STL) are read as the decimals they were
    drawn with (:func:`~wectool.domain.meshfiles.float32_decimals`), before the offset, so
    that a face drawn on a lattice plane stays on it and the mesh of a box gives the
    particles of the :class:`Box`. Closest points are found triangle by triangle
    (Ericson's Voronoi-region test), the inside by the generalised winding number (sum of
    the triangles' solid angles / 4pi): O(points x faces), fine for the few-thousand-face
    hulls of a tank case. A point on the surface (closer than 1e-12 of the mesh size, the
    float64 round-off of the closest point) is outside, as on the surface of a Box.
    """

    mesh: object
    offset: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        import trimesh

        from wectool.domain.errors import MeshError
        from wectool.domain.meshfiles import float32_decimals

        if not isinstance(self.mesh, trimesh.Trimesh):
            self.mesh = trimesh.load(self.mesh, force="mesh")
        if not self.mesh.is_watertight:
            raise MeshError("mesh", "the mesh is not closed (watertight); cannot tell inside")
        offset = np.asarray(self.offset, float).reshape(3)
        if not np.all(np.isfinite(offset)):
            raise SceneError("mesh.offset", f"{self.offset!r}; must be finite (x, y, z) [m]")
        vertices = float32_decimals(self.mesh.vertices) + offset
        self.mesh = trimesh.Trimesh(vertices, np.asarray(self.mesh.faces), process=False)
        self.tri = vertices[np.asarray(self.mesh.faces)]
        self.on_surface = 1e-12 * max(float(np.ptp(vertices, axis=0).max()), 1.0)

    def winding(self, x):
        total = np.zeros(len(x))
        for a, b, c in self.tri:
            pa, pb, pc = a - x, b - x, c - x
            la, lb, lc = (np.linalg.norm(v, axis=1) for v in (pa, pb, pc))
            num = np.einsum("ij,ij->i", pa, np.cross(pb, pc))
            den = (la * lb * lc + np.einsum("ij,ij->i", pa, pb) * lc
                   + np.einsum("ij,ij->i", pb, pc) * la + np.einsum("ij,ij->i", pc, pa) * lb)
            total += 2.0 * np.arctan2(num, den)
        return total / (4.0 * np.pi)

    def closest_surface(self, x):
        best, dist = np.zeros_like(x), np.full(len(x), np.inf)
        for a, b, c in self.tri:
            q = _closest_on_triangle(x, a, b, c)
            d = np.linalg.norm(q - x, axis=1)
            closer = d < dist
            best[closer], dist[closer] = q[closer], d[closer]
        return best

    def sdf(self, x):
        d = np.linalg.norm(self.closest_surface(x) - x, axis=1)
        return np.where((d > self.on_surface) & (self.winding(x) > 0.5), -d, d)


def _closest_on_triangle(p, a, b, c):
    """Closest points on triangle abc to the points p (m, 3) (Ericson 2005, 5.1.5)."""
    ab, ac, bc = b - a, c - a, c - b
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = ap @ ab, ap @ ac
    d3, d4 = bp @ ab, bp @ ac
    d5, d6 = cp @ ab, cp @ ac
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        denom = 1.0 / (va + vb + vc)
    conds = [(d1 <= 0) & (d2 <= 0), (d3 >= 0) & (d4 <= d3), (vc <= 0) & (d1 >= 0) & (d3 <= 0),
             (d6 >= 0) & (d5 <= d6), (vb <= 0) & (d2 >= 0) & (d6 <= 0),
             (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0)]
    choices = [a + 0 * p, b + 0 * p, a + t_ab[:, None] * ab, c + 0 * p, a + t_ac[:, None] * ac,
               b + t_bc[:, None] * bc]
    face = a + (vb * denom)[:, None] * ab + (vc * denom)[:, None] * ac
    out = face
    for cond, ch in zip(reversed(conds), reversed(choices)):
        out = np.where(cond[:, None], ch, out)
    return out


CENTRINGS = {"cell": 0.5, "node": 0.0}  # lattice phase: points at origin + (i + phase)*dp


def lattice(lo, hi, dp: float, dim: int, origin=(0.0, 0.0, 0.0), centring: str = "cell") -> np.ndarray:
    """Lattice points origin + (i + 1/2)*dp (``centring="cell"``) or origin + i*dp
    (``"node"``) inside [lo, hi], as (m, 3); y = 0 in 2D."""
    if centring not in CENTRINGS:
        raise SceneError("sph.centring", f"{centring!r}; allowed 'cell' ((i + 1/2)*dp) or 'node' (i*dp)")
    phase = CENTRINGS[centring]
    axes = []
    for a in range(3):
        if dim == 2 and a == 1:
            axes.append(np.zeros(1))
            continue
        i0 = math.ceil((lo[a] - origin[a]) / dp - phase - 1e-9)
        i1 = math.floor((hi[a] - origin[a]) / dp - phase + 1e-9)
        axes.append(origin[a] + (np.arange(i0, i1 + 1) + phase) * dp)
    g = np.meshgrid(*axes, indexing="ij")
    return np.stack([c.ravel() for c in g], axis=1)


def _bbox(shape):
    if hasattr(shape, "bounds"):  # shapes that know their own box (e.g. bodies.hull_shape)
        return tuple(np.asarray(c, float) for c in shape.bounds())
    if isinstance(shape, Box):
        return np.asarray(shape.lo, float), np.asarray(shape.hi, float)
    if isinstance(shape, Cylinder):
        c, r = shape.center, shape.radius
        return np.array([c[0] - r, c[1] - r, shape.z0]), np.array([c[0] + r, c[1] + r, shape.z1])
    b = shape.mesh.bounds
    return b[0].astype(float), b[1].astype(float)


def fluid_fill(shape, dp: float, dim: int, exclude=(), clearance=None, centring: str = "cell") -> np.ndarray:
    """Lattice points inside ``shape`` and at least ``clearance`` (default dp/2) outside
    every shape in ``exclude`` (solids standing in the fluid). Returns (m, 3)."""
    lo, hi = _bbox(shape)
    x = lattice(lo, hi, dp, dim, centring=centring)
    x = x[shape.sdf(x) < 0]
    gap = 0.5 * dp - 1e-9 * dp if clearance is None else clearance
    for s in exclude:
        x = x[s.sdf(x) >= gap]
    return x


def solid_layers(shape, dp: float, dim: int, thickness: float, inside=True, clip=None, centring: str = "cell"):
    """Boundary particles within ``thickness`` of the surface, on the solid side
    (inside the shape, or outside it for a tank), optionally only inside the box
    ``clip = (lo, hi)`` (symmetry planes; required for an unbounded shape such as a
    beach slope). Returns (points, ghost vectors)."""
    if clip is not None and not isinstance(shape, (Box, Cylinder, Mesh)) and not hasattr(shape, "bounds"):
        lo, hi = (np.asarray(c, float) for c in clip)
    else:
        lo, hi = _bbox(shape)
        if not inside:
            lo, hi = lo - thickness, hi + thickness
        if clip is not None:
            lo, hi = np.maximum(lo, clip[0]), np.minimum(hi, clip[1])
    x = lattice(lo, hi, dp, dim, centring=centring)
    d = shape.sdf(x)
    keep = (d < 0) & (d > -thickness) if inside else (d > 0) & (d < thickness)
    x = x[keep]
    ghost = 2.0 * shape.closest_surface(x) - 2.0 * x
    if dim == 2:
        ghost[:, 1] = 0.0
    return x, ghost


def tank_walls(lo, hi, dp: float, dim: int, thickness: float, centring: str = "cell"):
    """Boundary layers (points, ghost vectors) of the walls and floor of an open-top box
    tank with interior [lo, hi] [m] (any length, width and depth; lo_y == hi_y in 2D; the
    walls end at hi_z). Its ``thickness`` [m]: :func:`layers_for`."""
    box = Box(tuple(lo), tuple(hi))
    x, ghost = solid_layers(box, dp, dim, thickness, inside=False, centring=centring)
    keep = x[:, 2] < hi[2]
    return x[keep], ghost[keep]


def paddle_layers(x_face: float, z_lo: float, z_hi: float, dp: float, dim: int, thickness: float,
                  y_range=(0.0, 0.0), centring: str = "cell"):
    """Boundary layers (points, ghost vectors) of a piston paddle whose wetted face is the
    plane x = ``x_face`` [m], from ``z_lo`` to ``z_hi`` (and across ``y_range`` in 3D), on
    the lattice behind the face; the ghosts mirror across the face only (the paddle's
    top and bottom edges are not walls). Move it with a :class:`~wectool.sph.wavemaker.Piston`."""
    pts = lattice((x_face - thickness, y_range[0], z_lo), (x_face, y_range[1], z_hi), dp, dim, centring=centring)
    ghost = np.zeros_like(pts)
    ghost[:, 0] = 2.0 * (x_face - pts[:, 0])
    return pts, ghost


def layers_for(h: float, dp: float) -> float:
    """Boundary thickness [m] covering the kernel support 2h, in whole layers of dp."""
    return math.ceil(2.0 * h / dp - 1e-9) * dp


def hydrostatic(points, surface: float, dp: float, rho0: float, c0: float, g: float):
    """Fluid at rest: Tait density for p = rho0*g*(surface - z) (the weight above each
    lattice point) and z compressed from the block's bottom so that every particle's
    volume m/rho equals its spacing (z' = z_b + int rho0/rho dz). Without the compression
    a lattice at spacing dp holds its particles ~p/(rho0*c0^2) too far apart and the SPH
    pressure gradient comes out that much too weak (2 % at coefsound = 10)."""
    z_b = points[:, 2].min() - 0.5 * dp
    zz = np.linspace(z_b, max(surface, points[:, 2].max()), 4001)
    ratio = (1.0 + 7.0 * g * np.maximum(surface - zz, 0.0) / (c0 * c0)) ** (-1.0 / 7.0)
    zc = z_b + np.concatenate([[0.0], np.cumsum(0.5 * (ratio[1:] + ratio[:-1]) * np.diff(zz))])
    p = rho0 * g * np.maximum(surface - points[:, 2], 0.0)
    out = points.copy()
    out[:, 2] = np.interp(points[:, 2], zz, zc)
    return out, rho0 * (1.0 + 7.0 * p / (rho0 * c0 * c0)) ** (1.0 / 7.0)


@dataclass
class Case:
    """Collects fluid blocks and named boundary groups into one particle set."""

    dim: int
    dp: float
    fluid: list = field(default_factory=list)  # (points, velocities, surface z or None)
    groups: dict = field(default_factory=dict)  # name -> (points, ghost vectors)

    def add_fluid(self, points, velocity=None, surface=None) -> None:
        """Fluid particles; ``surface`` [m]: free-surface height of a fluid at rest, for
        hydrostatic density and compression (see :func:`hydrostatic`)."""
        points = np.asarray(points, float)
        vel = np.zeros_like(points) if velocity is None else np.broadcast_to(velocity, points.shape)
        self.fluid.append((points, np.array(vel, float), surface))

    def add_boundary(self, name: str, points, ghost) -> int:
        """A named boundary group; returns its group id (>= 1)."""
        if name in self.groups:
            raise SceneError("boundary", f"group {name!r} defined twice")
        self.groups[name] = (np.asarray(points, float), np.asarray(ghost, float))
        return len(self.groups)

    @property
    def group_ids(self) -> dict:
        return {name: k + 1 for k, name in enumerate(self.groups)}

    def fluid_height(self) -> float:
        z = np.concatenate([f[0][:, 2] for f in self.fluid])
        return float(z.max() - z.min() + self.dp)

    def particles(self, rho0: float, c0: float, gravity: float) -> Particles:
        """The particle set: boundary first, fluid at hydrostatic density where asked."""
        if not self.fluid:
            raise SceneError("fluid", "the case has no fluid particles")
        bx = [g[0] for g in self.groups.values()]
        bg = [g[1] for g in self.groups.values()]
        bid = [np.full(len(g[0]), k + 1, np.int32) for k, g in enumerate(self.groups.values())]
        fx = [f[0] for f in self.fluid]
        rho_f = []
        for k, (pts, _, surf) in enumerate(self.fluid):
            if surf is None:
                rho_f.append(np.full(len(pts), rho0))
            else:
                fx[k], rho = hydrostatic(pts, surf, self.dp, rho0, c0, gravity)
                rho_f.append(rho)
        pos = np.concatenate(bx + fx).T.copy()
        n, nb = pos.shape[1], sum(len(x) for x in bx)
        vel = np.zeros((3, n))
        vel[:, nb:] = np.concatenate([f[1] for f in self.fluid]).T
        ghost = np.zeros((3, n))
        if nb:
            ghost[:, :nb] = np.concatenate(bg).T
        rho = np.concatenate([np.full(nb, rho0)] + rho_f)
        group = np.concatenate(bid + [np.zeros(n - nb, np.int32)]).astype(np.int32)
        if self.dim == 2:
            pos[1], vel[1], ghost[1] = 0.0, 0.0, 0.0
        return Particles(pos, vel, rho, group, ghost, pos.copy(), np.arange(n), nb,
                         rho0 * self.dp**self.dim)
