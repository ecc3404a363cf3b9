"""Hull mesh files: STL and OBJ (via trimesh), other meshio formats, and WAMIT .gdf.

A WAMIT geometric data file (.gdf, low-order) is plain text:

    line 1   header (free text)
    line 2   ULEN GRAV
    line 3   ISX ISY          (1 = the geometry is mirrored about x = 0 / y = 0)
    line 4   NPAN
    then     4 vertices (x y z) per panel, 12 numbers per panel in free format

Triangles are written as quads with a repeated last vertex, as WAMIT does.

Binary STL (and other single-precision files) store float32 vertices: 0.1 m comes back as
0.10000000149 m. :func:`float32_decimals` maps each such coordinate to the shortest decimal
that rounds to the same float32 (0.1), the number the geometry was drawn with, so that a
face drawn on a particle-lattice plane stays on it; it moves a vertex by at most half a
float32 unit in the last place (6e-8 relative).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wectool.domain.errors import MeshError
from wectool.domain.hull import MeshHull


def read_mesh(path: str | Path) -> MeshHull:
    """Read a hull mesh (STL, OBJ, GDF or another meshio format) into a checked MeshHull."""
    path = Path(path)
    if not path.is_file():
        raise MeshError(str(path), "mesh file not found")
    suffix = path.suffix.lower()
    try:
        if suffix == ".gdf":
            vertices, faces = _read_gdf(path)
        elif suffix in (".stl", ".obj", ".ply", ".off"):
            vertices, faces = _read_trimesh(path)
        else:
            vertices, faces = _read_meshio(path)
    except MeshError:
        raise
    except Exception as exc:  # parser failures on a user's file
        raise MeshError(str(path), f"could not be read as a {suffix or 'mesh'} file ({exc.__class__.__name__}: {exc})") from None
    vertices, faces = merge_vertices(float32_decimals(vertices), faces)
    return MeshHull(vertices, faces, name=str(path))


def float32_decimals(vertices) -> np.ndarray:
    """Vertices (float64) with every coordinate replaced by the shortest decimal that
    rounds to the same float32, where all of them are float32 values (read from a
    single-precision file); otherwise the vertices as they are."""
    v = np.asarray(vertices, float)
    if not np.all(np.isfinite(v)) or not np.array_equal(v, v.astype(np.float32).astype(float)):
        return v
    values, inverse = np.unique(v.astype(np.float32), return_inverse=True)
    short = np.array([float(np.format_float_scientific(c, unique=True)) for c in values])
    return short[inverse.reshape(v.shape)]


def _read_trimesh(path: Path):
    import trimesh

    mesh = trimesh.load(path, force="mesh", process=False)
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(str(path), "contains no triangle faces")
    return np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)


def _read_meshio(path: Path):
    import meshio

    m = meshio.read(path)
    tris = []
    for block in m.cells:
        if block.type == "triangle":
            tris.append(block.data)
        elif block.type == "quad":
            q = block.data
            tris.append(np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]]))
    if not tris:
        raise MeshError(str(path), "contains no triangle or quad cells")
    return np.asarray(m.points[:, :3], float), np.concatenate(tris).astype(np.int64)


def _read_gdf(path: Path):
    lines = path.read_text().splitlines()
    if len(lines) < 5:
        raise MeshError(str(path), "GDF file is shorter than its 4 header lines plus panels")
    try:
        ulen = float(lines[1].split()[0])
        isx, isy = (int(float(s)) for s in lines[2].split()[:2])
        npan = int(lines[3].split()[0])
        numbers = np.array(" ".join(lines[4:]).split(), dtype=float)
    except (ValueError, IndexError) as exc:
        raise MeshError(str(path), f"GDF header or panel data is malformed ({exc})") from None
    if npan <= 0:
        raise MeshError(str(path), f"GDF NPAN must be positive, got {npan}")
    if numbers.size < npan * 12:
        raise MeshError(str(path), f"GDF declares {npan} panels but holds data for {numbers.size // 12}")
    quads = numbers[: npan * 12].reshape(npan, 4, 3) * (ulen if ulen > 0 else 1.0)
    for flag, axis in ((isx, 0), (isy, 1)):
        if flag:
            mirror = quads[:, ::-1].copy()  # reversed order keeps normals outward
            mirror[..., axis] *= -1
            quads = np.concatenate([quads, mirror])
    vertices = quads.reshape(-1, 3)
    idx = np.arange(len(vertices)).reshape(-1, 4)
    tris = np.concatenate([idx[:, [0, 1, 2]], idx[:, [0, 2, 3]]])
    return vertices, tris


def merge_vertices(vertices: np.ndarray, faces: np.ndarray, tol: float = 1e-7):
    """Merge coincident vertices (relative tolerance) and drop faces that collapse."""
    scale = max(float(np.ptp(vertices, axis=0).max()), 1e-12)
    key = np.round(vertices / (tol * scale)).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    new_faces = inverse[faces]
    ok = (new_faces[:, 0] != new_faces[:, 1]) & (new_faces[:, 1] != new_faces[:, 2]) & (new_faces[:, 0] != new_faces[:, 2])
    return vertices[first], new_faces[ok]


def write_gdf(path: str | Path, vertices: np.ndarray, faces: np.ndarray, header: str = "wectool mesh", g: float = 9.81):
    """Write triangles (or (n, 4) quads) as a WAMIT low-order .gdf file."""
    faces = np.asarray(faces)
    if faces.shape[1] == 3:
        faces = np.concatenate([faces, faces[:, 2:3]], axis=1)
    quads = np.asarray(vertices)[faces]
    with open(path, "w") as fh:
        fh.write(f"{header}\n1.0 {g}\n0 0\n{len(quads)}\n")
        for q in quads:
            fh.write("\n".join(" ".join(f"{c:.10g}" for c in v) for v in q) + "\n")


def write_mesh(path: str | Path, hull: MeshHull) -> None:
    """Write a MeshHull to STL/OBJ (trimesh) or GDF, chosen by the suffix."""
    path = Path(path)
    if path.suffix.lower() == ".gdf":
        write_gdf(path, hull.vertices, hull.faces, header=hull.name)
        return
    import trimesh

    trimesh.Trimesh(hull.vertices, hull.faces, process=False).export(path)
