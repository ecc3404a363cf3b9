"""Output: probes, force time series (HDF5, flushed as the run goes) and snapshots.

Probes interpolate the fluid with the SPH kernel at a point: the kernel sum
S = sum_j V_j W (1 inside the fluid, 0 far outside) and Shepard averages p = sum V p W / S,
v = sum V v W / S. The elevation at (x, y) is the highest z where S crosses 0.5 along the
vertical through the probe (the kernel-sum surface; a splash drop reaches S < 0.5 and
is ignored), found on a dp/4 grid and refined linearly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit, prange

from wectool.domain.errors import SceneError
from wectool.sph.kernels import wendland
from wectool.sph.neighbours import cell_of, strip
from wectool.sph.physics import AD, AXI, MASS, H

KINDS = {"pressure": 1, "velocity": 3, "elevation": 1}


@dataclass
class Probe:
    """A named probe: kind "pressure" [Pa], "velocity" [m/s] or "elevation" [m] at point."""

    name: str
    kind: str
    point: tuple

    def __post_init__(self):
        if self.kind not in KINDS:
            raise SceneError(f"probe {self.name}", f"kind {self.kind!r}; allowed {', '.join(KINDS)}")


@njit(cache=True, parallel=True)
def interpolate(points, npos, nvel, nrho, npres, nw, start, lo, inv, ncx, ncy, ncz, slack, cst, out):
    """out[k] = (kernel sum, p, u, v, w) at points[k] (Shepard averages of the fluid;
    axisymmetric runs weigh neighbour j by nw[j]); the view's entries may lie up to
    ``slack`` [m] from their cells (Simulation.cell_slack)."""
    h, m, ad = cst[H], cst[MASS], cst[AD]
    axi = cst[AXI] != 0.0
    nc = ncx * ncy * ncz
    rc = 2.0 * h + slack  # cells searched
    reach = int(math.ceil(rc * inv - 1e-9))
    for k in prange(points.shape[0]):
        x, y, z = points[k, 0], points[k, 1], points[k, 2]
        ix, iy, iz = cell_of(x, y, z, lo, inv, ncx, ncy, ncz)
        acc = np.zeros(5)
        for cz in range(max(iz - reach, 0), min(iz + reach, ncz - 1) + 1):
            for cy in range(max(iy - reach, 0), min(iy + reach, ncy - 1) + 1):
                c_lo, c_hi = strip(x, y, z, cy, cz, lo, inv, ncx, ncy, rc * rc)
                for blk in range(1, 4, 2):  # fluid: real and halo blocks
                    for j in range(start[blk * nc + c_lo], start[blk * nc + c_hi]):
                        r2 = (npos[0, j] - x) ** 2 + (npos[1, j] - y) ** 2 + (npos[2, j] - z) ** 2
                        if r2 >= 4.0 * h * h:
                            continue
                        w = wendland(np.sqrt(r2) / h, ad) * m / nrho[j]
                        if axi:
                            w *= nw[j]
                        acc[0] += w
                        acc[1] += w * npres[j]
                        acc[2] += w * nvel[0, j]
                        acc[3] += w * nvel[1, j]
                        acc[4] += w * nvel[2, j]
        out[k, 0] = acc[0]
        for c in range(1, 5):
            out[k, c] = acc[c] / acc[0] if acc[0] > 0 else 0.0


def kernel_sums(sim, points) -> np.ndarray:
    """(len(points), 5) of :func:`interpolate` at ``points`` (k, 3) [m] of the Simulation
    ``sim`` now, on its live thread count."""
    if getattr(sim, "device", None) is not None:  # the CUDA backend: the probes' sums from the device
        return sim.device.kernel_sums(sim, points)
    nl = sim.neighbours
    out = np.empty((len(points), 5))
    with sim.live_threads():
        interpolate(np.ascontiguousarray(points, dtype=float), nl.pos, nl.vel, nl.rho, nl.p, nl.w,
                    nl.start, *nl.grid.args()[:-1], sim.cell_slack(), sim.cst, out)
    return out


def column_sums(sim, x: float, z, y: float = 0.0) -> np.ndarray:
    """Fluid kernel sums (the fraction of the kernel filled with water) at heights ``z``
    of the vertical through (x, y)."""
    return kernel_sums(sim, np.column_stack([np.full_like(z, x), np.full_like(z, y), z]))[:, 0]


def surface_height(sum_w, z) -> float:
    """Highest z (z ascending) where the kernel sum crosses 0.5; nan if never."""
    above = sum_w >= 0.5
    if not above.any():
        return float("nan")
    k = np.flatnonzero(above)[-1]
    if k + 1 >= len(z):
        return float(z[-1])
    s0, s1 = sum_w[k], sum_w[k + 1]
    return float(z[k] + (s0 - 0.5) / (s0 - s1) * (z[k + 1] - z[k]))


def sample(sim, probes) -> dict:
    """Current probe values {name: array}."""
    values = {}
    lo, hi = sim.grid.lo, sim.grid.hi
    dz = 0.25 * sim.settings.dp
    zcol = np.arange(lo[2] + 0.5 * dz, hi[2], dz)
    for pr in probes:
        pt = np.asarray(pr.point, float)
        if pr.kind == "elevation":
            values[pr.name] = np.array([surface_height(column_sums(sim, pt[0], zcol, pt[1]), zcol)])
        else:
            row = kernel_sums(sim, pt[None, :])[0]
            values[pr.name] = row[1:2].copy() if pr.kind == "pressure" else row[2:5].copy()
    return values


class SeriesWriter:
    """Appends rows of named columns to an HDF5 file and flushes after each row, so a
    killed run keeps what it wrote. Datasets: /time (n,), /<name> (n, width).

    ``resume_at`` [s]: reopen the existing file of a run restored from a checkpoint at
    that time and drop its rows after it (written after the checkpoint)."""

    def __init__(self, path, widths: dict, attrs: dict | None = None, resume_at: float | None = None):
        import h5py

        if resume_at is not None:
            self._reopen(Path(path), widths, resume_at)
            return
        self.file = h5py.File(Path(path), "w")
        self.file.create_dataset("time", (0,), maxshape=(None,), dtype="f8", chunks=(256,))
        for name, w in widths.items():
            self.file.create_dataset(name, (0, w), maxshape=(None, w), dtype="f8",
                                     chunks=(256, w))
        for k, v in (attrs or {}).items():
            self.file.attrs[k] = v
        self.n = 0

    def _reopen(self, path: Path, widths: dict, t: float) -> None:
        import h5py

        try:
            self.file = h5py.File(path, "a")
            self.n = int(np.searchsorted(self.file["time"][()], t, side="right"))
        except (OSError, KeyError) as exc:
            raise SceneError("--resume", f"the series file {path} cannot be continued ({exc}); "
                             "start over with --overwrite") from None
        missing = [name for name in widths if name not in self.file]
        if missing:
            self.file.close()
            raise SceneError("--resume", f"the series file {path} has no column {missing[0]}")
        self.file["time"].resize((self.n,))
        for name, w in widths.items():
            self.file[name].resize((self.n, w))
        self.file.flush()

    def append(self, t: float, values: dict) -> None:
        self.n += 1
        self.file["time"].resize((self.n,))
        self.file["time"][-1] = t
        for name, v in values.items():
            ds = self.file[name]
            ds.resize((self.n, ds.shape[1]))
            ds[-1] = v
        self.file.flush()

    def close(self) -> None:
        self.file.close()


def snapshot_fields(sim) -> dict:
    """Per-particle fields in original particle order."""
    p = sim.particles
    order = np.argsort(p.ids)
    return {"pos": p.pos[:, order].T, "vel": p.vel[:, order].T, "rho": p.rho[order],
            "p": sim.pressure()[order], "group": p.group[order]}


def write_snapshot_h5(path, sim) -> None:
    """Append the particle state as group /snap_<k> (attribute t) to an HDF5 file."""
    import h5py

    with h5py.File(Path(path), "a") as f:
        g = f.create_group(f"snap_{len(f):05d}")
        g.attrs["t"] = sim.t
        for name, v in snapshot_fields(sim).items():
            g.create_dataset(name, data=v)


def write_vtu(path, sim) -> None:
    """Particle state as a VTK unstructured grid of vertices (ParaView)."""
    import meshio

    f = snapshot_fields(sim)
    n = f["rho"].shape[0]
    cells = [("vertex", np.arange(n).reshape(-1, 1))]
    meshio.write(Path(path), meshio.Mesh(f["pos"], cells, point_data={
        "velocity": f["vel"], "density": f["rho"], "pressure": f["p"],
        "group": f["group"].astype(np.int32)}))
