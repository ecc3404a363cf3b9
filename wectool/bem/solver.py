"""Radiation and diffraction by constant-strength source panels.

SI units, z up, still water at z = 0, complex amplitudes of exp(+i*omega*t).

Potential phi = int sigma G~ dS with G~ = -G/(4 pi); on the body (normal n out of the
body) d phi/dn = sigma/2 + int sigma dG~/dn_x dS = V_n, i.e. ``D sigma = V_n`` and
``phi = S sigma``. Interior lid panels (normal into the body) carry d phi/dn = 0, which
removes the irregular frequencies (extended boundary condition; Lee, Newman & Zhu 1996).

* radiation, DOF k, unit velocity: V_n = n_k (generalised normal, moments about the
  reference point); force on DOF j: -(i w A_jk + B_jk) = -i w rho int phi_k n_j dS.
* diffraction, unit wave amplitude, heading beta: phi_0 = (i g/w) Z(z) exp(-i k (x cos b
  + y sin b)), Z = exp(kz) or cosh(k(z+h))/cosh(kh); V_n = -d phi_0/dn; excitation
  F_j = i w rho int (phi_0 + phi_d) n_j dS (Froude-Krylov + diffraction).
* rotational symmetry: with N sectors the matrices are block-circulant; a field in
  azimuthal mode m (exp(2 pi i m s/N) over sectors s) gives the strip system
  (sum_d C_d exp(2 pi i m d/N)) x_m = b_m. Generalised normals of all six DOFs live in
  modes 0 (heave, z-moments) and +-1 (surge, sway, roll, pitch), so only those modes are
  solved; a mesh without symmetry is the case N = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from wectool.bem import green
from wectool.bem.mesh import PanelMesh
from wectool.domain.device import DOF_NAMES
from wectool.domain.errors import SceneError
from wectool.domain.waves import wavenumber

NEAR = 3.0  # 2x2 Gauss points for the wave part within NEAR panel sizes
NEAR_RANKINE = 10.0  # exact Rankine integrals within NEAR_RANKINE panel sizes (centroid rule
# beyond: its relative error in the normal derivative, (size/distance)^2/24, must stay small)


# --------------------------------------------------------------------------------------
# frequency-independent Rankine blocks
# --------------------------------------------------------------------------------------
@njit(cache=True, parallel=True)
def _rankine_block(fc, fn, verts, normals, cents, areas, sizes, imgs):
    """sum_k sign_k int 1/|x'_k - xi| dS and its n_x-derivative, field points fc (normals fn)
    over all panels; image k = (a, b, sign): x' = (x, y, z - b) for a = +1 or (x, y, b - z)
    for a = -1. Exact integrals within NEAR_RANKINE panel sizes, centroid rule beyond."""
    M = fc.shape[0]
    P = verts.shape[0]
    S = np.zeros((M, P))
    D = np.zeros((M, P))
    for i in prange(M):
        xp = np.empty(3)
        for k in range(imgs.shape[0]):
            a_img, b_img, sign = imgs[k, 0], imgs[k, 1], imgs[k, 2]
            xp[0] = fc[i, 0]
            xp[1] = fc[i, 1]
            xp[2] = fc[i, 2] - b_img if a_img > 0 else b_img - fc[i, 2]
            for p in range(P):
                dx = xp[0] - cents[p, 0]
                dy = xp[1] - cents[p, 1]
                dz = xp[2] - cents[p, 2]
                r = math.sqrt(dx * dx + dy * dy + dz * dz)
                if r < NEAR_RANKINE * sizes[p]:
                    phi, g = green.rankine_panel(xp, verts[p], normals[p])
                    gx, gy, gz = g[0], g[1], g[2]
                else:
                    phi = areas[p] / r
                    f = -areas[p] / (r * r * r)
                    gx, gy, gz = f * dx, f * dy, f * dz
                S[i, p] += sign * phi
                D[i, p] += sign * (fn[i, 0] * gx + fn[i, 1] * gy + a_img * fn[i, 2] * gz)
    return S, D


def _images(depth: float, kind: str):
    """Rankine images (a, b, sign) of the Green function: deep finite frequency ("wave"),
    infinite frequency ("inf"); finite depth adds the bottom images."""
    if math.isinf(depth):
        return [(-1.0, 0.0, 1.0)] if kind == "wave" else [(-1.0, 0.0, -1.0)]
    h = depth
    if kind == "wave":
        return [(-1.0, 0.0, 1.0), (-1.0, -2 * h, 1.0), (-1.0, -4 * h, 1.0), (1.0, 2 * h, 1.0), (1.0, -2 * h, 1.0)]
    # infinite frequency, finite depth: phi = 0 on z = 0, d phi/dz = 0 on z = -h; period 4h
    out = [(-1.0, 0.0, -1.0)]
    for n in range(-3, 4):  # image groups are quadrupoles: the tail beyond |n| = 3 is ~1e-5
        if n != 0:
            out.append((1.0, 4 * n * h, 1.0))
        out += [(-1.0, 4 * n * h - 2 * h, 1.0), (1.0, 4 * n * h - 2 * h, -1.0)]
        if n != 0:
            out.append((-1.0, 4 * n * h, -1.0))
    return out


# --------------------------------------------------------------------------------------
# frequency-dependent wave blocks
# --------------------------------------------------------------------------------------
@njit(cache=True, parallel=True)
def _wave_modes(fc, fn, cents, areas, sizes, gpts, gw, g4pts, g4w, K, depth, m0, c, T, N, modes, coef, ES, ED):
    """Wave part of S and D (G~ = -G/(4 pi)) reduced to the azimuthal modes: for mode m,
    sum over sectors d of the strip block C_d times exp(2 pi i m d/N). The strip is
    mirror-symmetric about its mid-plane, so C_{N-d} = C_d: only d <= N/2 is computed and
    weighted with 2 cos(2 pi m d/N) (1 and (-1)^m for d = 0 and d = N/2).

    Quadrature of the wave part: centroid rule far, 2x2 Gauss within NEAR panel sizes or
    where K*size > 0.5 near the surface, 4x4 Gauss where K*size > 1 (the smooth finite-depth
    bottom images always by the centroid rule). Finite depth adds
    sum_k coef[k] (ES, ED)[k] (the fitted basis terms); the deep-water 2K/r1 term of the
    z-derivative is added by the caller (exact image integral)."""
    M = fc.shape[0]
    P = cents.shape[0]
    Ms = P // N
    nm = modes.shape[0]
    Sm = np.zeros((nm, M, Ms), dtype=np.complex128)
    Dm = np.zeros((nm, M, Ms), dtype=np.complex128)
    f = -1.0 / (4.0 * math.pi)
    deep = math.isinf(depth)
    kq = K if deep else max(K, m0)
    nd = N // 2 + 1 if N > 1 else 1
    wgt = np.empty((nd, nm))
    for sec in range(nd):
        for k in range(nm):
            cs = math.cos(2.0 * math.pi * modes[k] * sec / N)
            wgt[sec, k] = f * (cs if (sec == 0 or 2 * sec == N) else 2.0 * cs)
    for i in prange(M):
        x, y, z = fc[i, 0], fc[i, 1], fc[i, 2]
        for p in range(nd * Ms):
            dx = x - cents[p, 0]
            dy = y - cents[p, 1]
            dz = z - cents[p, 2]
            near = dx * dx + dy * dy + dz * dz < (NEAR * sizes[p]) ** 2
            # the wave part oscillates on the scale 1/K near the surface: Gauss points there too
            surf = kq * (z + cents[p, 2]) > -4.0
            fine = surf and kq * sizes[p] > 1.0
            near = near or (surf and kq * sizes[p] > 0.5)
            nq = 16 if fine else (4 if near else 1)
            s = 0j
            d = 0j
            for q in range(nq):
                if fine:
                    qx, qy, qz, w = g4pts[p, q, 0], g4pts[p, q, 1], g4pts[p, q, 2], g4w[p, q]
                elif near:
                    qx, qy, qz, w = gpts[p, q, 0], gpts[p, q, 1], gpts[p, q, 2], gw[p, q]
                else:
                    qx, qy, qz, w = cents[p, 0], cents[p, 1], cents[p, 2], areas[p]
                ex = x - qx
                ey = y - qy
                R = math.sqrt(ex * ex + ey * ey)
                drdn = (fn[i, 0] * ex + fn[i, 1] * ey) / R if R > 1e-12 else 0.0
                if deep:
                    g, gr = green.deep_wave(R, z + qz, K, T)
                    gz = K * g
                else:  # the free-surface image here, the smooth bottom images below
                    g, gr, gz = green.finite_pole(R, z, qz, depth, m0, c, T, 0, 1)
                s += w * g
                d += w * (gr * drdn + gz * fn[i, 2])
            if not deep:
                R = math.sqrt(dx * dx + dy * dy)
                drdn = (fn[i, 0] * dx + fn[i, 1] * dy) / R if R > 1e-12 else 0.0
                g, gr, gz = green.finite_pole(R, z, cents[p, 2], depth, m0, c, T, 1, 4)
                s += areas[p] * g
                d += areas[p] * (gr * drdn + gz * fn[i, 2])
            for k in range(coef.shape[0]):
                s += coef[k] * ES[k, i, p]
                d += coef[k] * ED[k, i, p]
            sec = p // Ms
            j = p - sec * Ms
            for k in range(nm):
                Sm[k, i, j] += wgt[sec, k] * s
                Dm[k, i, j] += wgt[sec, k] * d
    return Sm, Dm


@njit(cache=True, parallel=True)
def _basis_block(fc, fn, cents, areas, sizes, gpts, gw, depth, beta, b, N):
    """Integrals over the panels of the finite-depth basis terms (green.finite_basis) and
    their n_x-derivatives: ES, ED (1 + len(b), M, P') for the first P' = (N//2 + 1) sectors
    (the others are their mirror images, see _wave_modes)."""
    M = fc.shape[0]
    P = cents.shape[0]
    Ms = P // N
    nb = 1 + b.shape[0]
    nd = N // 2 + 1 if N > 1 else 1
    ES = np.zeros((nb, M, nd * Ms))
    ED = np.zeros((nb, M, nd * Ms))
    for i in prange(M):
        out = np.empty((nb, 3))
        x, y, z = fc[i, 0], fc[i, 1], fc[i, 2]
        for p in range(nd * Ms):
            dx = x - cents[p, 0]
            dy = y - cents[p, 1]
            dz = z - cents[p, 2]
            near = dx * dx + dy * dy + dz * dz < (NEAR * sizes[p]) ** 2
            nq = 4 if near else 1
            for q in range(nq):
                if near:
                    qx, qy, qz, w = gpts[p, q, 0], gpts[p, q, 1], gpts[p, q, 2], gw[p, q]
                else:
                    qx, qy, qz, w = cents[p, 0], cents[p, 1], cents[p, 2], areas[p]
                ex = x - qx
                ey = y - qy
                R = math.sqrt(ex * ex + ey * ey)
                drdn = (fn[i, 0] * ex + fn[i, 1] * ey) / R if R > 1e-12 else 0.0
                green.finite_basis(R, z, qz, depth, beta, b, out)
                for k in range(nb):
                    ES[k, i, p] += w * out[k, 0]
                    ED[k, i, p] += w * (out[k, 1] * drdn + out[k, 2] * fn[i, 2])
    return ES, ED


# --------------------------------------------------------------------------------------
@dataclass
class Problem:
    """Everything shared by all frequencies: the mesh, the field points of one strip, the
    generalised normals, the azimuthal modes to solve, the mode-reduced Rankine matrices
    and (finite depth) the basis integrals of the fitted wave part."""

    mesh: PanelMesh
    dofs: tuple
    ref: np.ndarray
    depth: float
    rho: float
    g: float

    def __post_init__(self):
        m = self.mesh
        if not math.isinf(self.depth):
            zmin = m.vertices[..., 2].min()
            if zmin <= -self.depth:
                raise SceneError("depth", f"{self.depth:g} m; the hull reaches z = {zmin:g} m, the water must be deeper")
        M, N = m.n_strip, m.n_sectors
        self.M, self.N = M, N
        self.fc = np.ascontiguousarray(m.centroids[:M])
        self.fn = np.ascontiguousarray(m.normals[:M])
        self.body = ~m.is_lid
        self.nvec = generalised_normals(m, self.ref, self.dofs)  # (ndof, P), zero on the lid
        modes = set()
        for dof in self.dofs:
            modes |= {1 % N, (N - 1) % N} if dof in ("surge", "sway", "roll", "pitch") else {0}
        self.modes = sorted(modes)  # closed under m -> -m (mod N)
        self.weights = self.nvec * m.areas * self.body  # n_j dS
        self.gauss_weights = m.gauss_weights * self.body[:, None]
        self.nvec_gauss = generalised_normals(m, self.ref, self.dofs, points=m.gauss_points) * self.gauss_weights
        self.rankine = self._reduce(*self._rankine("wave"))
        if not math.isinf(self.depth):
            _, _, beta, _, b = green.finite_depth_fit(1.0, self.depth, self.g)  # beta, b: depth only
            self.basis = _basis_block(self.fc, self.fn, m.centroids, m.areas, m.sizes, m.gauss_points,
                                      m.gauss_weights, self.depth, beta, b, N)

    def _reduce(self, *blocks):
        """Mode matrices {m: [sum_d C_d exp(2 pi i m d/N) for each (M, P) block]}."""
        return {m: [self._mode_matrix(C, m) for C in blocks] for m in self.modes}

    def _rankine(self, kind):
        """Sum of the exactly integrated Rankine terms, and the free-surface image alone."""
        m = self.mesh
        imgs = np.array([(1.0, 0.0, 1.0)] + _images(self.depth, kind))
        S, D = _rankine_block(self.fc, self.fn, m.vertices, m.normals, m.centroids, m.areas, m.sizes, imgs)
        S1, _ = _rankine_block(self.fc, self.fn, m.vertices, m.normals, m.centroids, m.areas, m.sizes,
                               np.array([(-1.0, 0.0, 1.0)]))
        return S, D, S1

    # --- block-circulant reduction -------------------------------------------------------
    def _mode_matrix(self, C, m):
        """sum_d C[:, d-th sector block] exp(2 pi i m d / N): (M, M) for one mode."""
        M, N = self.M, self.N
        Cb = C.reshape(M, N, M)
        ph = np.exp(2j * np.pi * m * np.arange(N) / N)
        return np.einsum("idj,d->ij", Cb, ph)

    def _modes_of(self, b, modes):
        """Mode amplitudes (1/N) sum_s b[..., s, :] exp(-2 pi i m s/N) of panel data (..., P)."""
        M, N = self.M, self.N
        bb = b.reshape(b.shape[:-1] + (N, M))
        s = np.arange(N)
        return {m: np.einsum("...sj,s->...j", bb, np.exp(-2j * np.pi * m * s / N) / N) for m in modes}

    def pair(self, mats, rhs, weights):
        """I[r, w] = sum_p phi_r[p] weights[w, p], phi_r the potential for normal velocity
        rhs[r] (lid rows 0), from the mode matrices mats {m: (S_m, D_m)}. Exact when rhs or
        weights lie in self.modes."""
        N = self.N
        neg = [(-m) % N for m in self.modes]
        bm = self._modes_of(np.asarray(rhs), self.modes)
        wm = self._modes_of(np.asarray(weights), neg)
        I = np.zeros((rhs.shape[0], weights.shape[0]), dtype=complex)
        eye = 0.5 * np.eye(self.M)
        for m, mn in zip(self.modes, neg):
            Sm, Dm = mats[m]
            sig = np.linalg.solve(Dm + eye, bm[m].T)  # (M, nr)
            # sum_s sum_i phi_(s,i) w_(s,i) = N sum_m sum_i phi_m,i w_{-m},i
            I += N * (Sm @ sig).T @ wm[mn].T
        return I

    # --- matrices --------------------------------------------------------------------------
    def matrices(self, omega):
        """Mode matrices {m: (S_m, D_m)} (M, M) for one frequency (G~ = -G/(4 pi))."""
        m = self.mesh
        T = green.deep_table()
        K = omega**2 / self.g
        m0 = c = 0.0
        coef, ES, ED = _NO_BASIS
        if not math.isinf(self.depth):
            m0, c, _, a, _ = green.finite_depth_fit(omega, self.depth, self.g)
            coef = np.concatenate([[2 * K - c], a])
            ES, ED = self.basis
        modes = np.array(self.modes, dtype=np.int64)
        Sw, Dw = _wave_modes(self.fc, self.fn, m.centroids, m.areas, m.sizes, m.gauss_points, m.gauss_weights,
                             m.gauss4_points, m.gauss4_weights, K, self.depth, m0, c, T, self.N, modes, coef, ES, ED)
        f = -1.0 / (4 * np.pi)
        out = {}
        for k, mode in enumerate(self.modes):
            S0, D0, S1 = self.rankine[mode]
            D = f * D0 + Dw[k]
            if math.isinf(self.depth):
                D = D + f * 2.0 * K * S1 * self.fn[:, 2:3]
            out[mode] = (f * S0 + Sw[k], D)
        return out

    def matrices_inf(self):
        """Mode matrices for omega -> infinity (phi = 0 on z = 0)."""
        S, D, _ = self._rankine("inf")
        f = -1.0 / (4 * np.pi)
        return {m: (f * Sm, f * Dm) for m, (Sm, Dm) in self._reduce(S, D).items()}

    # --- incident wave -------------------------------------------------------------------
    def incident(self, omega, heading):
        """Panel means of d phi_0/dn (zero on the lid) and int phi_0 n_j dS (Gauss points)."""
        m = self.mesh
        k = float(wavenumber(omega, self.depth, self.g))
        cb, sb = math.cos(heading), math.sin(heading)

        def field(p):
            z = p[..., 2]
            if math.isinf(self.depth) or k * self.depth > 30:
                Z = np.exp(k * z)
                dZ = k * Z
            else:
                Z = np.cosh(k * (z + self.depth)) / np.cosh(k * self.depth)
                dZ = k * np.sinh(k * (z + self.depth)) / np.cosh(k * self.depth)
            e = np.exp(-1j * k * (p[..., 0] * cb + p[..., 1] * sb))
            phi = 1j * self.g / omega * Z * e
            grad = np.stack([-1j * k * cb * phi, -1j * k * sb * phi, 1j * self.g / omega * dZ * e], axis=-1)
            return phi, grad

        phi_g, grad_g = field(m.gauss_points)
        dphidn = np.einsum("pqk,pk,pq->p", grad_g, m.normals, self.gauss_weights) / m.areas  # panel mean
        fk = np.einsum("pq,jpq->j", phi_g, self.nvec_gauss)
        return dphidn, fk

    # --- one frequency -------------------------------------------------------------------
    def frequency(self, omega, headings, haskind=False):
        """A[j, k], B[j, k], Froude-Krylov and diffraction forces [heading, j] at omega."""
        mats = self.matrices(omega)
        I = self.pair(mats, self.nvec, self.weights)  # I[k, j] = int phi_k n_j dS
        out = {"A": -self.rho * I.real.T, "B": omega * self.rho * I.imag.T}
        if len(headings):
            inc = [self.incident(omega, b) for b in headings]
            dn = np.array([x[0] for x in inc])
            fk = np.array([x[1] for x in inc])
            Id = self.pair(mats, -dn, self.weights)
            out["FK"] = 1j * omega * self.rho * fk
            out["DIF"] = 1j * omega * self.rho * Id
            if haskind:  # X_j = i w rho int (phi_0 n_j - phi_j d phi_0/dn) dS
                Ih = self.pair(mats, self.nvec, dn * self.mesh.areas)  # [j, heading]
                out["HASKIND"] = 1j * omega * self.rho * (fk - Ih.T)
        return out

    def infinite_frequency(self):
        """Infinite-frequency added mass A_inf[j, k]."""
        I = self.pair(self.matrices_inf(), self.nvec, self.weights)
        return -self.rho * I.real.T


_NO_BASIS = (np.zeros(0), np.zeros((0, 1, 1)), np.zeros((0, 1, 1)))


def generalised_normals(mesh: PanelMesh, ref, dofs, points=None):
    """n_j for the requested DOFs: (n, (x - ref) x n) components; zero on lid panels.
    At panel centroids (ndof, P) or at given points (ndof, P, 4)."""
    n = mesh.normals
    x = mesh.centroids if points is None else points
    if points is not None:
        n = np.broadcast_to(n[:, None, :], x.shape)
    rxn = np.cross(x - np.asarray(ref), n)
    full = np.concatenate([n, rxn], axis=-1)  # (..., 6)
    out = np.stack([full[..., DOF_NAMES.index(d)] for d in dofs])
    lid = mesh.is_lid if points is None else mesh.is_lid[:, None]
    return np.where(lid, 0.0, out)
