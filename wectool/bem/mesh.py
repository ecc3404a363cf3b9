"""Panel meshes of the wetted hull (z <= 0) for the BEM solver.

SI units, z up, still water at z = 0. A mesh is a set of flat panels, each stored as four
vertices (a triangle repeats its last vertex) ordered counter-clockwise about the normal,
which points out of the body into the fluid (into the body for the interior lid).

Rotational symmetry is kept as data: an axisymmetric hull gives one meridian strip of
``n_strip`` panels (body panels, then lid panels) in the sector 0 <= theta <= 2*pi/n_sectors,
and panel ``s*n_strip + j`` is strip panel ``j`` turned by ``s*2*pi/n_sectors``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wectool.domain.errors import MeshError, SceneError
from wectool.domain.hull import AxisymmetricHull, MeshHull


def _quad_gauss(v, order):
    """order x order Gauss-Legendre points (P, order^2, 3) and weights of the bilinear map
    of each quadrilateral (a triangle is a quad with a repeated vertex)."""
    x, w = np.polynomial.legendre.leggauss(order)
    x, w = 0.5 * (x + 1), 0.5 * w
    pts = np.empty((len(v), order * order, 3))
    wts = np.empty((len(v), order * order))
    k = 0
    for s, ws in zip(x, w):
        for t, wt in zip(x, w):
            pts[:, k] = (1 - s) * (1 - t) * v[:, 0] + s * (1 - t) * v[:, 1] + s * t * v[:, 2] + (1 - s) * t * v[:, 3]
            ds = (1 - t) * (v[:, 1] - v[:, 0]) + t * (v[:, 2] - v[:, 3])
            dt = (1 - s) * (v[:, 3] - v[:, 0]) + s * (v[:, 2] - v[:, 1])
            wts[:, k] = ws * wt * np.linalg.norm(np.cross(ds, dt), axis=1)
            k += 1
    return pts, wts



WAVE_RESOLUTION = 4.0  # largest K*size of a panel at the surface: constant-strength panels
# follow the wave part of the Green function, which varies on the scale 1/K (measured on the
# WaveBot at 0.05 m panels: B33 within 0.4 % of its peak of Haskind's k|X|^2/(4 rho g Cg)
# up to K*size = 6, 1.1 % at 7.4)


@dataclass(frozen=True)
class PanelMesh:
    """Flat panels: vertices (P, 4, 3), normals, centroids, areas, sizes (largest diagonal),
    2x2 and 4x4 Gauss points and weights."""

    vertices: np.ndarray
    is_lid: np.ndarray
    n_sectors: int = 1
    name: str = "mesh"

    def __post_init__(self):
        v = np.ascontiguousarray(self.vertices, dtype=float)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "is_lid", np.asarray(self.is_lid, dtype=bool))
        d1 = v[:, 2] - v[:, 0]
        d2 = v[:, 3] - v[:, 1]
        cr = np.cross(d1, d2)
        area = 0.5 * np.linalg.norm(cr, axis=1)
        if np.any(area <= 0):
            raise MeshError(self.name, f"has {int(np.sum(area <= 0))} zero-area panels")
        object.__setattr__(self, "areas", area)
        object.__setattr__(self, "normals", cr / (2 * area[:, None]))
        # area centroid from the two triangles (0, 1, 2) and (0, 2, 3)
        a1 = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
        a2 = 0.5 * np.linalg.norm(np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 0]), axis=1)
        c1 = v[:, :3].mean(axis=1)
        c2 = (v[:, 0] + v[:, 2] + v[:, 3]) / 3.0
        cen = (a1[:, None] * c1 + a2[:, None] * c2) / (a1 + a2)[:, None]
        object.__setattr__(self, "centroids", cen)
        diag = np.maximum(np.linalg.norm(d1, axis=1), np.linalg.norm(d2, axis=1))
        object.__setattr__(self, "sizes", diag)
        # 2x2 and 4x4 Gauss points of the bilinear map of the (planar) quad, weights |J| w
        for name, order in (("gauss", 2), ("gauss4", 4)):
            pts, wts = _quad_gauss(v, order)
            wts *= (area / wts.sum(axis=1))[:, None]  # exact panel area
            object.__setattr__(self, f"{name}_points", pts)
            object.__setattr__(self, f"{name}_weights", wts)
        if len(v) % self.n_sectors:
            raise MeshError(self.name, "panel count is not a multiple of the sector count")

    @property
    def n_panels(self) -> int:
        return len(self.vertices)

    @property
    def n_strip(self) -> int:
        return self.n_panels // self.n_sectors

    @property
    def n_body(self) -> int:
        return int(np.sum(~self.is_lid))

    def max_wavenumber(self, limit: float = WAVE_RESOLUTION) -> float:
        """The largest deep-water wavenumber K [1/m] the panels resolve: every panel keeps
        K*size*exp(K*z_top) <= ``limit``, the wave's change across the panel (size: its
        largest diagonal, z_top: its highest point) weighted by the wave's decay from the
        surface down to the panel. A panel whose peak size/(e|z_top|) stays below the limit
        never binds; otherwise its bound is the smaller root, found by bisection."""
        s = self.sizes
        z = np.minimum(self.vertices[..., 2].max(axis=1), 0.0)
        binds = s > limit * math.e * np.abs(z)
        s, z = s[binds], z[binds]
        lo, hi = np.zeros_like(s), limit / s  # K s e^{Kz} <= K s: the root lies below limit/s
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            over = mid * s * np.exp(mid * z) > limit
            hi, lo = np.where(over, mid, hi), np.where(over, lo, mid)
        return float(lo.min()) if lo.size else math.inf

    def without_symmetry(self) -> "PanelMesh":
        """The same panels with the symmetry dropped (one sector), e.g. for checks."""
        return PanelMesh(self.vertices, self.is_lid, 1, self.name)

    def summary(self) -> dict:
        return {"name": self.name, "panels": int(self.n_panels), "body_panels": self.n_body,
                "lid_panels": int(self.n_panels - self.n_body), "sectors": int(self.n_sectors),
                "strip_panels": int(self.n_strip),
                "symmetry": f"rotational, {self.n_sectors} sectors" if self.n_sectors > 1 else "none",
                "wetted_area": float(self.areas[~self.is_lid].sum()),
                "max_panel_size": float(self.sizes.max())}


# --------------------------------------------------------------------------------------
def _graded_nodes(length: float, size: float, start: float, end: float, ratio: float = 1.25):
    """Nodes in [0, 1] along a segment: spacing grows geometrically (``ratio``) from
    ``start`` and ``end`` [m] at the two ends to at most ``size`` [m]."""
    s = [0.0]
    while s[-1] < length:
        x = s[-1]
        h = min(size, start + (ratio - 1.0) * x, end + (ratio - 1.0) * max(length - x, 0.0))
        s.append(x + max(h, 1e-6 * length))
    s = np.array(s)
    n = max(1, len(s) - 1)
    if s[-1] - length > 0.5 * (s[-1] - s[-2]) and n > 1:
        s = s[:-1]
        n -= 1
    return s / s[-1]


def _wetted_meridian(profile: np.ndarray):
    """The part of the meridian at z <= 0, from the waterline (or the axis) to the bottom."""
    pts = []
    for a, b in zip(profile[:-1], profile[1:]):
        za, zb = a[1], b[1]
        if za == 0 and zb == 0:
            continue  # deck at the waterline: dry
        if za <= 0 and zb <= 0:
            pts.extend([a, b])
        elif za > 0 and zb <= 0:
            t = za / (za - zb)
            pts.extend([a + t * (b - a), b])
        elif za <= 0 < zb:
            raise MeshError("hull.profile", "the wetted meridian must run downward from the waterline (re-entrant hull at z = 0)")
    if not pts:
        raise MeshError("hull.profile", "has no part below the waterline z = 0")
    out = [pts[0]]
    for p in pts[1:]:
        if np.hypot(*(p - out[-1])) > 1e-12:
            out.append(p)
    return np.array(out)


def _meridian_nodes(mer: np.ndarray, size: float, fine: float) -> np.ndarray:
    """Nodes along the wetted meridian: smooth stretches between corners (turn > 15 deg)
    are re-parametrised by arc length; spacing ``fine`` at the waterline and corners,
    growing to ``size``."""
    seg = np.diff(mer, axis=0)
    ang = np.arctan2(seg[:, 1], seg[:, 0])
    turn = np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi)
    breaks = [0] + [k + 1 for k in np.nonzero(turn > np.radians(15))[0]] + [len(mer) - 1]
    at_waterline = abs(mer[0, 1]) < 1e-12 and mer[0, 0] > 0
    nodes = [mer[0]]
    for n, (i0, i1) in enumerate(zip(breaks[:-1], breaks[1:])):
        piece = mer[i0:i1 + 1]
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(piece, axis=0).T))])
        first = fine if (n > 0 or at_waterline) else size
        last = fine if n < len(breaks) - 2 else size  # the last point is on the axis
        t = _graded_nodes(s[-1], size, first, last) * s[-1]
        # keep the piece's own vertices near a node so that its shape is represented
        pts = np.stack([np.interp(t, s, piece[:, 0]), np.interp(t, s, piece[:, 1])], axis=1)
        nodes.extend(pts[1:])
    return np.array(nodes)


def axisymmetric_mesh(hull: AxisymmetricHull, panel_size: float | None = None, n_theta: int | None = None,
                      refine: float = 0.3, lid: bool = True, lid_depth: float | None = None,
                      lid_max_depth: float | None = None, lid_panel_size: float | None = None,
                      equal_area: bool = True, name: str | None = None) -> PanelMesh:
    """Panels of an axisymmetric hull from its meridian.

    ``panel_size`` [m] is the largest meridian panel length (default draft/12), refined to
    ``refine*panel_size`` toward the waterline and sharp corners (turn > 15 deg);
    ``n_theta`` sectors (default: azimuthal length about panel_size at the largest radius,
    a multiple of 4, at least 16). ``lid``: an interior lid on the waterplane for
    irregular-frequency removal, at the first meridian node below the waterline
    (``refine*panel_size`` deep, or ``lid_max_depth`` if that is less) or at z = -lid_depth,
    in rings of width ``lid_panel_size`` (default panel_size). ``equal_area``: put the
    vertices on the polygon of the same area as each circle of the hull (default), not on
    the inscribed one.
    The layer above the lid has its first sloshing resonance above K = 1/depth, so the
    solver passes lid_max_depth = 0.3/K_max.
    """
    mer = _wetted_meridian(hull.profile)
    draft = -mer[:, 1].min()
    rmax = mer[:, 0].max()
    if panel_size is None:
        panel_size = max(draft, rmax) / 12.0
    if not (panel_size > 0 and math.isfinite(panel_size)):
        raise SceneError("bem.panel_size", f"{panel_size!r} m; must be > 0")
    if panel_size > max(draft, rmax):
        raise SceneError("bem.panel_size", f"{panel_size:g} m is larger than the hull ({max(draft, rmax):g} m)")
    if n_theta is None:
        n_theta = max(16, 4 * math.ceil(2 * math.pi * rmax / panel_size / 4))
    if int(n_theta) != n_theta or n_theta < 3:
        raise SceneError("bem.n_theta", f"{n_theta!r}; must be an integer >= 3")
    n_theta = int(n_theta)
    nodes = _meridian_nodes(mer, panel_size, refine * panel_size)
    lid = lid and abs(nodes[0, 1]) < 1e-12 and nodes[0, 0] > 0  # only a surface-piercing hull has one
    if lid and lid_depth is None and lid_max_depth is not None and lid_max_depth < -nodes[1, 1]:
        lid_depth = lid_max_depth
    if lid and lid_depth is not None:
        if not 0 < lid_depth < draft:
            raise SceneError("bem.lid_depth", f"{lid_depth:g} m; must be in (0, {draft:g}) m")
        k = int(np.argmax(nodes[:, 1] <= -lid_depth))
        if abs(nodes[k, 1] + lid_depth) > 1e-9 * draft:
            t = (-lid_depth - nodes[k - 1, 1]) / (nodes[k, 1] - nodes[k - 1, 1])
            nodes = np.insert(nodes, k, nodes[k - 1] + t * (nodes[k] - nodes[k - 1]), axis=0)
        lid_node = k
    else:
        lid_node = 1
    dth = 2 * math.pi / n_theta
    strip = []
    for (r1, z1), (r2, z2) in zip(nodes[:-1], nodes[1:]):
        strip.append([(r1, 0.0, z1), (r2, 0.0, z2), (r2, dth, z2), (r1, dth, z1)])
    n_body = len(strip)
    if lid:
        # the lid meets the hull at a meridian node (a clean edge junction: no collocation
        # point lies on the lid's edge); the thin layer above it has its first sloshing
        # resonance near K = 1/lid_depth, far above the frequencies of interest
        zl, r_lid = nodes[lid_node, 1], nodes[lid_node, 0]
        nr = max(1, math.ceil(r_lid / (lid_panel_size or panel_size)))
        rr = np.linspace(r_lid, 0.0, nr + 1)
        for r1, r2 in zip(rr[:-1], rr[1:]):
            # normal down (into the body): order (r1, 0), (r2, 0), (r2, dth), (r1, dth)
            strip.append([(r1, 0.0, zl), (r2, 0.0, zl), (r2, dth, zl), (r1, dth, zl)])
    strip = np.array(strip)  # (M, 4, 3) in (r, theta, z)
    verts = np.empty((n_theta, len(strip), 4, 3))
    # vertices on the equal-area polygon: its sections have the circles' areas (the
    # inscribed polygon loses 2 pi^2/(3 N^2) of them), so volume and waterplane are kept
    scale = math.sqrt(dth / math.sin(dth)) if equal_area else 1.0
    for s in range(n_theta):
        th = strip[..., 1] + s * dth
        verts[s, ..., 0] = scale * strip[..., 0] * np.cos(th)
        verts[s, ..., 1] = scale * strip[..., 0] * np.sin(th)
        verts[s, ..., 2] = strip[..., 2]
    is_lid = np.tile(np.arange(len(strip)) >= n_body, n_theta)
    return PanelMesh(verts.reshape(-1, 4, 3), is_lid, n_theta, name or hull.name)


def triangle_mesh(hull: MeshHull, lid: bool = True, lid_depth: float | None = None,
                  lid_panel_size: float | None = None, name: str | None = None) -> PanelMesh:
    """Panels of an imported mesh hull, clipped at z = 0 and checked (no symmetry).

    With the lid, the wetted triangles are also cut at z = -lid_depth (default 1 % of the
    draft) so that the lid meets the hull along panel edges; the lid is a fan from the
    centroid of that cut loop, each fan triangle split into rings of width
    ``lid_panel_size`` (default: the median hull panel). It needs a single,
    star-shaped waterline."""
    tri = hull._clipped(0.0)
    scale = max(hull.draft, hull.max_radius)
    tri = tri[_tri_area(tri) > 1e-12 * scale**2]
    if len(tri) == 0:
        raise MeshError(hull.name, "has no wetted panels below z = 0")
    lid_quads = np.zeros((0, 4, 3))
    if lid:
        zl = -(0.01 * hull.draft if lid_depth is None else lid_depth)
        if not 0 < -zl < hull.draft:
            raise SceneError("bem.lid_depth", f"{-zl:g} m; must be in (0, {hull.draft:g}) m")
        below, above = [], []
        for t in tri:
            for part, keep in ((below, True), (above, False)):
                poly = _split_polygon(t, zl, keep)
                part.extend([poly[0], poly[j], poly[j + 1]] for j in range(1, len(poly) - 1))
        below, above = np.array(below), np.array(above).reshape(-1, 3, 3)
        lid_quads = _fan_lid(below, zl, lid_panel_size, hull.name)
        tri = np.concatenate([below, above])
        tri = tri[_tri_area(tri) > 1e-12 * scale**2]
    verts = np.concatenate([np.concatenate([tri, tri[:, 2:3]], axis=1), lid_quads])
    is_lid = np.arange(len(verts)) >= len(tri)
    return PanelMesh(verts, is_lid, 1, name or hull.name)


def _tri_area(tri):
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def _split_polygon(poly, z_cut, below):
    """Sutherland-Hodgman clip of a polygon to z <= z_cut (below) or z >= z_cut."""
    out = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        ina = a[2] <= z_cut if below else a[2] >= z_cut
        inb = b[2] <= z_cut if below else b[2] >= z_cut
        if ina:
            out.append(a)
        if ina != inb:
            t = (z_cut - a[2]) / (b[2] - a[2])
            q = a + t * (b - a)
            q[2] = z_cut
            out.append(q)
    return out if len(out) >= 3 else [poly[0]] * 3


def _fan_lid(tri: np.ndarray, zl: float, size, name: str) -> np.ndarray:
    """Lid quads (normal down) on the loop of the triangles' open edges at z = zl."""
    scale = np.ptp(tri.reshape(-1, 3), axis=0).max()
    tol = 1e-7 * scale
    edges = {}
    for t in tri:
        for i in range(3):
            a, b = t[i], t[(i + 1) % 3]
            if abs(a[2] - zl) < tol and abs(b[2] - zl) < tol and np.hypot(*(b - a)[:2]) > tol:
                edges[(tuple(np.round(a[:2] / tol)), tuple(np.round(b[:2] / tol)))] = (a, b)
    bnd = [v for k, v in edges.items() if (k[1], k[0]) not in edges]
    if not bnd:
        return np.zeros((0, 4, 3))
    ua = np.array([e[0][:2] for e in bnd])
    ub = np.array([e[1][:2] for e in bnd])
    c = 0.5 * (ua + ub).mean(axis=0)
    u, w = ua - c, ub - c
    sense = np.sign(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    if np.any(sense != sense[0]):
        raise MeshError(name, "waterline is not a single star-shaped loop: the lid cannot be built; pass lid=False")
    if size is None:  # the typical hull panel
        size = float(np.median(np.sqrt(2 * _tri_area(tri))))
    out = []
    for a, b in zip(ua, ub):
        if sense[0] > 0:  # counter-clockwise loop seen from above: reverse for a downward normal
            a, b = b, a
        n = max(1, math.ceil(max(np.hypot(*(a - c)), np.hypot(*(b - c))) / size))
        for k in range(n):
            t0, t1 = k / n, (k + 1) / n
            p = [c + t1 * (a - c), c + t1 * (b - c), c + t0 * (b - c), c + t0 * (a - c)]
            if k == 0:
                p[3] = p[2]  # the innermost piece is a triangle
            out.append([(q[0], q[1], zl) for q in p])
    return np.array(out)


def panel_mesh(hull, symmetry: bool = True, **options) -> PanelMesh:
    """The panel mesh of a Device hull: axisymmetric hulls from the meridian, mesh hulls
    clipped. ``symmetry=False`` drops the rotational symmetry (for checks/benchmarks)."""
    if isinstance(hull, AxisymmetricHull):
        m = axisymmetric_mesh(hull, **options)
    elif isinstance(hull, MeshHull):
        options.pop("lid_max_depth", None)
        bad = set(options) - {"lid", "lid_depth", "lid_panel_size", "name"}
        if bad:
            raise SceneError("bem", f"options {sorted(bad)} apply to axisymmetric hulls only")
        m = triangle_mesh(hull, **options)
    else:
        raise SceneError("device.hull", f"unsupported hull type {type(hull).__name__}")
    return m if symmetry else m.without_symmetry()
