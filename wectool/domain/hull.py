"""Hull geometry and its exact hydrostatics.

SI units, z up, still water at z = 0. A hull is described in its own body frame at its
design position; a heave offset ``z`` moves the body up by ``z``, so the water surface
cuts the body-frame hull at ``z_cut = -z``.

Two kinds of hull:

* :class:`AxisymmetricHull`: a meridian profile, a polyline of (r, z) points that runs from
  the axis at the top, outward and down, back to the axis at the bottom. Every quantity is
  exact for the polyline (frusta of cones).
* :class:`MeshHull`: a closed (or waterline-open) triangle mesh with outward normals, e.g.
  read from STL, OBJ or WAMIT .gdf. Quantities come from the divergence theorem over the
  wetted triangles, clipped exactly at the cut plane.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wectool.domain.errors import MeshError

# 3-point Gauss-Legendre on [0, 1]: exact for polynomials of degree 5.
_GL_T = np.array([0.5 - np.sqrt(0.15), 0.5, 0.5 + np.sqrt(0.15)])
_GL_W = np.array([5.0, 8.0, 5.0]) / 18.0


@dataclass(frozen=True)
class AxisymmetricHull:
    """Hull of revolution about the z axis from a meridian polyline ``profile[(r, z)]``."""

    profile: np.ndarray
    name: str = "axisymmetric hull"

    def __post_init__(self):
        p = np.asarray(self.profile, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
            raise MeshError("hull.profile", "expected at least 3 (r, z) points")
        if not np.all(np.isfinite(p)):
            raise MeshError("hull.profile", "contains non-finite values")
        if np.any(p[:, 0] < 0):
            raise MeshError("hull.profile", "radii must be >= 0")
        if p[0, 0] != 0 or p[-1, 0] != 0:
            raise MeshError("hull.profile", "must start and end on the axis (r = 0)")
        seg = np.hypot(*np.diff(p, axis=0).T)
        if np.any(seg <= 0):
            raise MeshError("hull.profile", "has repeated consecutive points")
        object.__setattr__(self, "profile", p)
        if self._signed_volume_below(np.inf) <= 0:
            raise MeshError(
                "hull.profile",
                "encloses no volume: points must run from the top of the axis outward and down",
            )

    # --- exact integrals over the frusta -------------------------------------------------
    def _clipped_segments(self, z_cut: float):
        """Segments of the profile clipped to z <= z_cut: arrays r1, z1, r2, z2."""
        p = self.profile
        r1, z1, r2, z2 = p[:-1, 0], p[:-1, 1], p[1:, 0], p[1:, 1]
        lo = np.minimum(z1, z2)
        hi = np.maximum(z1, z2)
        keep = lo < z_cut
        r1, z1, r2, z2, hi = r1[keep], z1[keep], r2[keep], z2[keep], hi[keep]
        cut = hi > z_cut
        if np.any(cut):
            dz = z2 - z1
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(dz != 0, (z_cut - z1) / np.where(dz == 0, 1, dz), 0.0)
            rc = r1 + t * (r2 - r1)
            up1 = cut & (z1 > z_cut)  # the first end is above the cut
            up2 = cut & (z2 > z_cut)
            r1 = np.where(up1, rc, r1)
            z1 = np.where(up1, z_cut, z1)
            r2 = np.where(up2, rc, r2)
            z2 = np.where(up2, z_cut, z2)
        return r1, z1, r2, z2

    def _moments_below(self, z_cut: float):
        """(volume, first moment in z) of the solid below z_cut, exact."""
        r1, z1, r2, z2 = self._clipped_segments(z_cut)
        vol = np.pi * np.sum((r1**2 + r1 * r2 + r2**2) * (z1 - z2)) / 3.0
        # int pi r(z)^2 z dz along each segment, r and z linear in t: degree 3, Gauss exact
        t = _GL_T[:, None]
        r = r1 + t * (r2 - r1)
        z = z1 + t * (z2 - z1)
        mz = np.pi * np.sum(_GL_W[:, None] * r**2 * z * (z1 - z2))
        return vol, mz

    def _signed_volume_below(self, z_cut: float) -> float:
        return self._moments_below(z_cut)[0]

    def submerged_volume(self, z: float = 0.0) -> float:
        """Displaced volume [m^3] with the body raised by heave offset z [m]."""
        return float(max(self._moments_below(-z)[0], 0.0))

    def waterplane_area(self, z: float = 0.0) -> float:
        """Waterplane area [m^2] at heave offset z: pi * sum(+-r^2) at the crossings."""
        zc = -z
        p = self.profile
        z1, z2 = p[:-1, 1], p[1:, 1]
        r1, r2 = p[:-1, 0], p[1:, 0]
        cross = (np.minimum(z1, z2) < zc) & (np.maximum(z1, z2) >= zc) & (z1 != z2)
        t = (zc - z1[cross]) / (z2[cross] - z1[cross])
        rc = r1[cross] + t * (r2[cross] - r1[cross])
        sign = np.sign(z1[cross] - z2[cross])  # a downward segment adds area
        return float(np.pi * np.sum(sign * rc**2))

    def center_of_buoyancy(self, z: float = 0.0) -> np.ndarray:
        """Centre of buoyancy (x, y, z) [m] in the body frame at heave offset z."""
        vol, mz = self._moments_below(-z)
        if vol <= 0:
            raise MeshError("hull", f"no submerged volume at heave offset {z:g} m")
        return np.array([0.0, 0.0, mz / vol])

    @property
    def draft(self) -> float:
        return float(-self.profile[:, 1].min())

    @property
    def max_radius(self) -> float:
        return float(self.profile[:, 0].max())

    @property
    def z_top(self) -> float:
        return float(self.profile[:, 1].max())

    def radius_at(self, z) -> np.ndarray:
        """Outer radius of the hull at body-frame height z (0 outside the hull)."""
        zz = np.atleast_1d(np.asarray(z, dtype=float))
        p = self.profile
        out = np.zeros_like(zz)
        for (ra, za), (rb, zb) in zip(p[:-1], p[1:]):
            if za == zb:
                continue
            lo, hi = min(za, zb), max(za, zb)
            inside = (zz >= lo) & (zz <= hi)
            t = (zz[inside] - za) / (zb - za)
            out[inside] = np.maximum(out[inside], ra + t * (rb - ra))
        return out

    def to_triangles(self, n_theta: int = 64, max_edge: float | None = None) -> "MeshHull":
        """A closed triangle mesh of revolution (outward normals) for export or checks."""
        p = self.profile
        if max_edge is not None:
            pts = [p[0]]
            for a, b in zip(p[:-1], p[1:]):
                n = max(1, int(np.ceil(np.hypot(*(b - a)) / max_edge)))
                pts.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
            p = np.array(pts)
        th = np.linspace(0.0, 2 * np.pi, n_theta, endpoint=False)
        verts, index = [], []
        for r, z in p:
            if r == 0:
                index.append([len(verts)] * n_theta)
                verts.append((0.0, 0.0, z))
            else:
                index.append(list(range(len(verts), len(verts) + n_theta)))
                verts.extend(zip(r * np.cos(th), r * np.sin(th), np.full(n_theta, z)))
        faces = []
        for i in range(len(p) - 1):
            a, b = index[i], index[i + 1]
            for j in range(n_theta):
                j2 = (j + 1) % n_theta
                # profile runs top -> bottom, outward normal needs (a_j, b_j, b_j2) order
                tri1 = (a[j], b[j], b[j2])
                tri2 = (a[j], b[j2], a[j2])
                for t in (tri1, tri2):
                    if len(set(t)) == 3:
                        faces.append(t)
        return MeshHull(np.array(verts), np.array(faces, dtype=np.int64), name=self.name)


@dataclass(frozen=True)
class MeshHull:
    """Triangle-mesh hull in the body frame, outward normals.

    ``closed`` is False for a mesh of the wetted surface only, open along z = 0.
    """

    vertices: np.ndarray
    faces: np.ndarray
    name: str = "mesh hull"
    closed: bool = field(default=True)

    def __post_init__(self):
        v = np.asarray(self.vertices, dtype=float)
        f = np.asarray(self.faces, dtype=np.int64)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)
        check_triangle_mesh(v, f, self.name)
        object.__setattr__(self, "closed", _boundary_edges(f).size == 0)

    def _clipped(self, z_cut: float):
        """Triangles of the mesh clipped to z <= z_cut, as an (n, 3, 3) array."""
        tri = self.vertices[self.faces]
        below = tri[:, :, 2] <= z_cut
        nb = below.sum(axis=1)
        out = [tri[nb == 3]]
        for k in np.nonzero((nb == 1) | (nb == 2))[0]:
            poly = _clip_polygon(tri[k], z_cut)
            for j in range(1, len(poly) - 1):
                out.append(np.array([[poly[0], poly[j], poly[j + 1]]]))
        return np.concatenate(out) if out else np.zeros((0, 3, 3))

    def _integrals(self, z_cut: float):
        t = self._clipped(z_cut)
        if len(t) == 0:
            return 0.0, np.zeros(3), 0.0
        if not self.closed and z_cut > 1e-9:
            raise MeshError(
                self.name,
                f"mesh is open at the waterline: its volume above z = 0 is unknown "
                f"(asked for a cut at {z_cut:g} m)",
            )
        cross = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]) / 2.0  # area * normal
        nz_a = cross[:, 2]
        # quadrature exact for degree 2 on a triangle: edge midpoints, weights 1/3
        mids = 0.5 * (t + np.roll(t, -1, axis=1))
        x, y, z = mids[..., 0], mids[..., 1], mids[..., 2]
        zr = z - z_cut
        vol = np.sum(nz_a * zr.mean(axis=1))
        mx = np.sum(nz_a * (x * zr).mean(axis=1))
        my = np.sum(nz_a * (y * zr).mean(axis=1))
        mz = np.sum(nz_a * (0.5 * (z**2 - z_cut**2)).mean(axis=1))
        awp = -np.sum(nz_a)
        return vol, np.array([mx, my, mz]), awp

    def submerged_volume(self, z: float = 0.0) -> float:
        return float(max(self._integrals(-z)[0], 0.0))

    def waterplane_area(self, z: float = 0.0) -> float:
        return float(self._integrals(-z)[2])

    def center_of_buoyancy(self, z: float = 0.0) -> np.ndarray:
        vol, m, _ = self._integrals(-z)
        if vol <= 0:
            raise MeshError(self.name, f"no submerged volume at heave offset {z:g} m")
        return m / vol

    @property
    def draft(self) -> float:
        return float(-self.vertices[:, 2].min())

    @property
    def max_radius(self) -> float:
        return float(np.hypot(self.vertices[:, 0], self.vertices[:, 1]).max())

    @property
    def z_top(self) -> float:
        return float(self.vertices[:, 2].max())


def _clip_polygon(poly: np.ndarray, z_cut: float) -> list:
    """Sutherland-Hodgman clip of a polygon to the half-space z <= z_cut."""
    out = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        ina, inb = a[2] <= z_cut, b[2] <= z_cut
        if ina:
            out.append(a)
        if ina != inb:
            t = (z_cut - a[2]) / (b[2] - a[2])
            out.append(a + t * (b - a))
    return out


def _boundary_edges(faces: np.ndarray) -> np.ndarray:
    """Edges used by exactly one face, as (n, 2) sorted vertex pairs."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    return uniq[count == 1]


def _candidate_pairs(tri: np.ndarray) -> np.ndarray:
    """Face pairs (i < j) whose bounding boxes overlap: faces binned into a uniform grid of
    cell size = the largest box edge (each face then spans at most 2 cells per axis)."""
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    size = max(float(np.max(hi - lo)), 1e-300)
    ilo = np.floor((lo - lo.min(axis=0)) / size).astype(np.int64)
    ihi = np.floor((hi - lo.min(axis=0)) / size).astype(np.int64)
    dims = ihi.max(axis=0) + 2
    face, key = [], []
    for d in np.ndindex(2, 2, 2):
        c = ilo + np.array(d)
        keep = np.all(c <= ihi, axis=1)
        face.append(np.flatnonzero(keep))
        key.append((c[keep, 0] * dims[1] + c[keep, 1]) * dims[2] + c[keep, 2])
    face, key = np.concatenate(face), np.concatenate(key)
    order = np.argsort(key, kind="stable")
    face, key = face[order], key[order]
    pairs = []
    for k in range(1, len(key)):
        same = key[k:] == key[:-k]
        if not same.any():
            break
        pairs.append(np.stack([face[:-k][same], face[k:][same]], axis=1))
    if not pairs:
        return np.zeros((0, 2), np.int64)
    pairs = np.sort(np.concatenate(pairs), axis=1)
    n = np.int64(len(tri))
    code = np.sort(pairs[pairs[:, 0] != pairs[:, 1]] @ np.array([n, 1], np.int64))
    code = code[np.r_[True, code[1:] != code[:-1]]]
    pairs = np.stack([code // n, code % n], axis=1)
    overlap = np.all((lo[pairs[:, 0]] <= hi[pairs[:, 1]]) & (lo[pairs[:, 1]] <= hi[pairs[:, 0]]), axis=1)
    return pairs[overlap]


def self_intersections(vertices: np.ndarray, faces: np.ndarray, block: int = 20000) -> int:
    """Number of face pairs that share no vertex yet touch or cross: the separating-axis
    test (face normals, the 9 edge-edge cross products, and the in-plane edge normals for
    coplanar faces) on the pairs whose bounding boxes overlap."""
    tri = vertices[faces]
    pairs = _candidate_pairs(tri)
    shared = (faces[pairs[:, 0]][:, :, None] == faces[pairs[:, 1]][:, None, :]).any(axis=(1, 2))
    pairs = pairs[~shared]
    tol = 1e-9 * float(np.ptp(vertices, axis=0).max())
    hits = 0
    for k in range(0, len(pairs), block):
        a, b = tri[pairs[k:k + block, 0]], tri[pairs[k:k + block, 1]]
        ea, eb = a[:, [1, 2, 0]] - a, b[:, [1, 2, 0]] - b
        na, nb = np.cross(ea[:, 0], ea[:, 1]), np.cross(eb[:, 0], eb[:, 1])
        axes = np.concatenate([na[:, None], nb[:, None], np.cross(ea[:, :, None], eb[:, None, :]).reshape(-1, 9, 3),
                               np.cross(na[:, None], ea), np.cross(nb[:, None], eb)], axis=1)
        pa, pb = np.einsum("pkd,pvd->pkv", axes, a), np.einsum("pkd,pvd->pkv", axes, b)
        gap = tol * np.linalg.norm(axes, axis=2)
        apart = (pa.max(axis=2) < pb.min(axis=2) - gap) | (pb.max(axis=2) < pa.min(axis=2) - gap)
        hits += int(np.sum(~apart.any(axis=1)))
    return hits


def check_triangle_mesh(vertices: np.ndarray, faces: np.ndarray, name: str) -> None:
    """Raise MeshError naming ``name`` when a hull mesh is unusable.

    Checks: finite vertices, valid indices, no degenerate faces, manifold edges, a boundary
    (if any) only along the waterline z = 0, consistent winding, outward normals, a
    non-empty submerged part, and no self-intersection (faces crossing faces they share no
    vertex with).
    """
    if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 3:
        raise MeshError(name, "needs at least 3 vertices with 3 coordinates")
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise MeshError(name, "has no triangle faces")
    if not np.all(np.isfinite(vertices)):
        raise MeshError(name, "has non-finite vertex coordinates")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise MeshError(name, "has face indices outside the vertex list")
    tri = vertices[faces]
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    scale = np.ptp(vertices, axis=0).max()
    if np.any(area2 <= 1e-14 * scale**2):
        raise MeshError(name, f"has {int(np.sum(area2 <= 1e-14 * scale**2))} degenerate (zero-area) faces")
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    und = np.sort(edges, axis=1)
    uniq, inv, count = np.unique(und, axis=0, return_inverse=True, return_counts=True)
    if np.any(count > 2):
        raise MeshError(name, f"is non-manifold: {int(np.sum(count > 2))} edges shared by more than two faces")
    # winding: each interior edge must appear once in each direction
    directed = {tuple(e) for e in edges.tolist()}
    if len(directed) != len(edges):
        raise MeshError(name, "has inconsistent face orientation (an edge is traversed twice in the same direction)")
    boundary = uniq[count == 1]
    if len(boundary):
        zb = vertices[boundary.ravel(), 2]
        if np.max(np.abs(zb)) > 1e-6 * max(scale, 1.0):
            raise MeshError(
                name,
                f"is not watertight: {len(boundary)} open edges, not all on the waterline z = 0 "
                f"(highest open edge at z = {zb.max():g} m)",
            )
    # volume sign (closed with a lid at z = 0 if open): outward normals give a positive volume
    cz = tri[:, :, 2].mean(axis=1)
    nz_a = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 2] / 2.0
    vol = float(np.sum(cz * nz_a))
    if vol < 0:
        raise MeshError(name, "has inward-pointing normals (negative enclosed volume); flip the face winding")
    if vertices[:, 2].min() >= 0:
        raise MeshError(name, "has no submerged part: every vertex is at or above z = 0")
    crossing = self_intersections(vertices, faces)
    if crossing:
        raise MeshError(name, f"is self-intersecting: {crossing} pairs of faces cross each other")
