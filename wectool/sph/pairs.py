"""The SPH pair physics, written once: plain numba functions of one pair's data.

Each function takes scalars (positions as differences, velocities, densities, pressures,
masses, constants from the vector of :func:`physics.constants`, indexed by H, MASS, ...)
and returns the pair's contribution; the mDBC sums and solve work in a 4x4 matrix and a
4-vector the caller owns. None allocates or touches a Python object, so the loops that
walk the pairs (:func:`physics.interact`, :func:`boundaries.mdbc_density`,
:func:`shifting.concentration_gradient`, prange over targets) and a device loop
(``numba.cuda.jit(device=True)`` of these same functions, one thread per target) share them.

Conventions (SI): a is the target, b its neighbour, r_ab = x_a - x_b = (dx, dy, dz),
r2 = |r_ab|^2 < 4h^2, f = F(r) of :func:`kernels.wendland_f` (gradW_ab = f*r_ab),
vr = v_ab.r_ab. The terms are antisymmetric: b's term is the same function with a and b
swapped (r_ab -> -r_ab), which a pair-symmetric loop gets from a's (same value, sign
flipped) and a gather loop computes again. The physics and its references are in
:mod:`physics` (momentum, continuity, delta-SPH, Tait), :mod:`boundaries` (mDBC) and
:mod:`shifting`. numba's cache keys a compiled loop on its own file only: after editing
this module, the loops' caches (``__pycache__/*.nbi``) must go.
"""

from __future__ import annotations

from numba import njit

# indices into the constants vector (physics.constants)
H, MASS, FK, RHO0, B, C0, ALPHA, DELTA2HC, ETA2, GZ, FOURTAKAS, AD, AXI, RMIN, VISCB = range(15)
DET_MIN = 1e-5  # mDBC: |det| below this takes the Shepard density


@njit(cache=True, inline="always")
def tait(rho, rho0, b):
    """Tait equation of state, gamma = 7: pressure [Pa] from density, b = c0^2*rho0/7."""
    x = rho / rho0
    x2 = x * x
    return b * (x2 * x2 * x2 * x - 1.0)


@njit(cache=True, inline="always")
def support(h):
    """(4h^2 [m^2], 1/h [1/m]): the kernel's support radius squared and q = r/h's factor."""
    return 4.0 * h * h, 1.0 / h


@njit(cache=True, inline="always")
def viscosity_constants(cst):
    """2*alpha*c0*h [m^2/s] of the fluid-fluid pairs and of the fluid-boundary pairs (times
    visco_bound)."""
    visc = 2.0 * cst[ALPHA] * cst[C0] * cst[H]
    return visc, visc * cst[VISCB]


@njit(cache=True, inline="always")
def hydrostatic_constant(cst):
    """rho0*g_z/(2 c0^2) [kg/m^4] of the Fourtakas correction (0 for Molteni's diffusion)."""
    c0 = cst[C0]
    return 0.5 * cst[FOURTAKAS] * cst[RHO0] * cst[GZ] / (c0 * c0)


@njit(cache=True, inline="always")
def momentum(f, pa, pb, rhoa, rhob, inv_rhoa, inv_rhob, vr, inv_r2, visc):
    """(c, mu) of a pair: dv_a/dt gets -m_b*c*r_ab and dv_b/dt +m_a*c*r_ab [m/s^2], with
    c = ((p_a + p_b)/(rho_a*rho_b) + Pi_ab)*F, Monaghan's Pi_ab = -visc*mu/(rho_a + rho_b),
    mu = min(vr, 0)/(r^2 + eta^2) = mu_ab/h [1/s] (approaching pairs only); ``inv_r2`` =
    1/(r^2 + eta^2), ``visc`` from :func:`viscosity_constants`."""
    mu = min(vr, 0.0) * inv_r2
    c = (pa + pb) * inv_rhoa * inv_rhob - visc * mu / (rhoa + rhob)
    return c * f, mu


@njit(cache=True, inline="always")
def fourtakas_k(rho0, inv_rho):
    """(rho0/rho)^5: the Tait hydrostatic density gradient's factor at a particle."""
    k = rho0 * inv_rho
    return k * k * k * k * k


@njit(cache=True, inline="always")
def diffusion(rhoa, rhob, ka, kb, dz, f, r2, inv_r2, d2hc, hydro):
    """delta-SPH term d of a fluid pair: 2*delta*h*c0*psi_ab*F*r^2/(r^2 + eta^2)
    [kg/m^(dim+3)/s], psi_ab = rho_b - rho_a + hydro*(k_a + k_b)*(z_a - z_b) (Fourtakas; hydro = 0:
    Molteni), k from :func:`fourtakas_k`; a's density rate gets -m_b*d/rho_b, b's
    +m_a*d/rho_a (see :func:`continuity`)."""
    psi = rhob - rhoa + hydro * (ka + kb) * dz
    return d2hc * psi * f * r2 * inv_r2


@njit(cache=True, inline="always")
def continuity(mb, f, vr, d, inv_rhob):
    """m_b*(v_ab.gradW_ab - d/rho_b) [kg/m^3/s]: neighbour b's part of drho_a/dt, ``vr`` the
    v_ab.r_ab of the planar or the cylindrical divergence (:func:`cylindrical_vr`), ``d`` the
    pair's :func:`diffusion` (0 for a boundary neighbour; b's own term takes -d)."""
    return mb * (f * vr - d * inv_rhob)


@njit(cache=True, inline="always")
def axis_limit(ua, wa, ub, wb, dx, dz):
    """The v_ab.r_ab of the on-axis limit 2 du/dr + dw/dz of the r-z divergence (the same
    for a and for b)."""
    return 2.0 * (ua - ub) * dx + (wa - wb) * dz


@njit(cache=True, inline="always")
def cylindrical_vr(ua, wa, ub, wb, dx, dz, own, other, lim):
    """The v_ab.r_ab of the r-z continuity (1/r~_a) sum_b (r_a v_a - r_b v_b).gradW_ab,
    blended below r_min with its on-axis limit ``lim`` (:func:`axis_limit`): ``own`` =
    r_a/r~_a (1 beyond r_min), ``other`` = r_b/r~_a, r~ = max(r, r_min), (u, w) the radial and
    axial velocity."""
    return (own * ua - other * ub) * dx + (own * wa - other * wb) * dz + (1.0 - own) * lim


@njit(cache=True, inline="always")
def clear_ghost_sums(a, rhs):
    """Zero the mDBC sums (a 4x4 matrix and a 4-vector the caller owns)."""
    for r in range(4):
        rhs[r] = 0.0
        for c in range(4):
            a[r, c] = 0.0


@njit(cache=True, inline="always")
def ghost_sums(a, rhs, dx, dy, dz, w, g, rhob):
    """Add fluid neighbour b of a ghost node x_g to the corrected-interpolation sums:
    (dx, dy, dz) = x_b - x_g, w = V_b*W, g = -V_b*F (grad_g W = g*(x_b - x_g)), V_b =
    m_b/rho_b; a = [[sum V W, sum V W (x_b - x_g)^T], [sum V gradW, sum V gradW (x_b - x_g)^T]],
    rhs = [sum m W, sum m gradW]."""
    gx, gy, gz = g * dx, g * dy, g * dz
    a[0, 0] += w
    a[0, 1] += dx * w
    a[0, 2] += dy * w
    a[0, 3] += dz * w
    a[1, 0] += gx
    a[2, 0] += gy
    a[3, 0] += gz
    a[1, 1] += gx * dx
    a[1, 2] += gx * dy
    a[1, 3] += gx * dz
    a[2, 1] += gy * dx
    a[2, 2] += gy * dy
    a[2, 3] += gy * dz
    a[3, 1] += gz * dx
    a[3, 2] += gz * dy
    a[3, 3] += gz * dz
    rhs[0] += w * rhob
    rhs[1] += gx * rhob
    rhs[2] += gy * rhob
    rhs[3] += gz * rhob


@njit(cache=True, inline="always")
def solve4(a, rhs):
    """Solve the 4x4 system in place (rhs becomes the solution) by Gaussian elimination with
    partial pivoting; returns the determinant (0 if singular)."""
    det = 1.0
    for c in range(4):
        p = c
        for r in range(c + 1, 4):
            if abs(a[r, c]) > abs(a[p, c]):
                p = r
        if a[p, c] == 0.0:
            return 0.0
        if p != c:
            det = -det
            for k in range(4):
                a[c, k], a[p, k] = a[p, k], a[c, k]
            rhs[c], rhs[p] = rhs[p], rhs[c]
        det *= a[c, c]
        for r in range(c + 1, 4):
            f = a[r, c] / a[c, c]
            for k in range(c, 4):
                a[r, k] -= f * a[c, k]
            rhs[r] -= f * rhs[c]
    for c in range(3, -1, -1):
        s = rhs[c]
        for k in range(c + 1, 4):
            s -= a[c, k] * rhs[k]
        rhs[c] = s / a[c, c]
    return det


@njit(cache=True, inline="always")
def ghost_extrapolation(a, rhs, dim, gx, gy, gz):
    """The density [kg/m^3] at a boundary particle from its ghost node's sums (a[0, 0] > 0):
    rho_g + (x_b - x_g).grad rho_g with (gx, gy, gz) = x_g - x_b, or the Shepard value
    sum m W/sum V W where |det| < DET_MIN. Solves in place (a, rhs are overwritten); in 2D
    (x-z plane) the y row and column are decoupled, the 3x3 system."""
    shepard = rhs[0] / a[0, 0]
    if dim == 2:
        for k in range(4):
            a[2, k] = 0.0
            a[k, 2] = 0.0
        a[2, 2] = 1.0
        rhs[2] = 0.0
    if abs(solve4(a, rhs)) >= DET_MIN:
        return rhs[0] - (gx * rhs[1] + gy * rhs[2] + gz * rhs[3])
    return shepard


@njit(cache=True, inline="always")
def concentration_terms(vb, f, dx, dy, dz, r2):
    """Neighbour b's part of particle a's concentration gradient and divergence of r:
    (V_b gradW_ab [1/m], V_b r_ab.gradW_ab) = (V_b*F*r_ab, V_b*F*r^2); grad C_a adds the
    first three, div r_a subtracts the fourth; b's sums (with V_a) subtract all four."""
    vf = vb * f
    return vf * dx, vf * dy, vf * dz, vf * r2
