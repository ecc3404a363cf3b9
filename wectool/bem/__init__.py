"""The project's own panel-method BEM solver (linear potential flow, numba).

SI units, z up, still water at z = 0, waves in +x, complex amplitudes of exp(+i*omega*t).

    hd = wectool.bem.solve(device, omega, depth=math.inf, dofs=("heave",), headings=(0.0,),
                           panel_size=..., n_theta=..., lid=True, symmetry=True)

returns a :class:`wectool.domain.hydro.HydroData`. Modules: :mod:`.mesh` (panels from the hull),
:mod:`.green` (Green functions and panel integrals), :mod:`.solver` (radiation and
diffraction, block-circulant symmetry reduction).
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from wectool.bem.mesh import WAVE_RESOLUTION
from wectool.domain.device import DOF_NAMES
from wectool.domain.errors import SceneError

__all__ = ["solve", "panel_mesh", "summary", "heave_resonance", "hydrostatic_stiffness", "SOLVER_VERSION"]

SOLVER_VERSION = 2  # bump when results change, so that caches keyed on it are invalidated


def panel_mesh(hull, **options):
    from wectool.bem.mesh import panel_mesh as _pm

    return _pm(hull, **options)


def solve(device, omega, depth=math.inf, dofs=("heave",), headings=(0.0,), progress=None,
          infinite_frequency=True, **mesh_options):
    """Added mass, radiation damping and excitation of ``device`` at frequencies ``omega``.

    ``dofs``: any of surge, sway, heave, roll, pitch, yaw (moments about the device's centre
    of gravity); ``headings`` [rad], waves from -x toward +x at 0; ``depth`` [m] or inf;
    ``progress``: a callable(n) advanced once per frequency (e.g. tqdm.update).
    Mesh options (see :func:`wectool.bem.mesh.axisymmetric_mesh`): ``panel_size`` [m],
    ``n_theta``, ``refine``, ``lid`` (True), ``lid_depth``, ``lid_panel_size``,
    ``equal_area``, ``symmetry`` (True: use the hull's rotational symmetry). Unless given,
    the lid is placed no deeper than 0.3/K_max and its rings are no wider than 0.7/K_max.
    Constant panels need K*panel_size below about 0.5 near the surface for accuracy.
    """
    from wectool.bem.mesh import panel_mesh as _pm
    from wectool.bem.solver import Problem
    from wectool.domain.hydro import HydroData

    t0 = time.perf_counter()
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.size == 0 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise SceneError("omega", "frequencies must be finite and > 0 rad/s")
    if np.any(np.diff(omega) <= 0):
        raise SceneError("omega", "frequencies must be strictly increasing")
    dofs = tuple(dofs)
    bad = [d for d in dofs if d not in DOF_NAMES]
    if bad or not dofs or len(set(dofs)) != len(dofs):
        raise SceneError("dofs", f"{list(dofs)}; choose distinct names from {list(DOF_NAMES)}")
    depth = float(depth)
    if not (depth > 0):
        raise SceneError("depth", f"{depth:g} m; must be > 0 or inf")
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    opts = dict(mesh_options)
    k_max = omega.max() ** 2 / device.g
    if opts.get("lid", True) and device.is_axisymmetric:
        if opts.get("lid_depth") is None:
            opts.setdefault("lid_max_depth", 0.3 / k_max)  # lid-layer resonance above 3 K_max
        # the lid lies on the surface, where the waves vary on 1/K: keep K*size below 0.7
        ps = opts.get("panel_size") or math.inf
        opts.setdefault("lid_panel_size", min(ps, 0.7 / k_max))
    mesh = _pm(device.hull, **opts)
    k_panels, k_lid = _resolved_wavenumber(mesh)
    k_valid = min(k_panels, k_lid)
    if k_max > k_valid * (1 + 1e-9):
        f_valid = math.sqrt(k_valid * device.g) / (2 * math.pi)
        if k_panels <= k_lid:
            size = float(np.max(mesh.sizes[~mesh.is_lid]))
            why = (f"K*panel size <= {WAVE_RESOLUTION:g} at the surface; use smaller panels (largest now "
                   f"{size:.3g} m; the surface panels about {k_valid / k_max:.2f} x as large) or lower f_max")
        else:
            why = "the layer above the lid resonates near K = 1/lid depth; put the lid shallower or lower f_max"
        raise SceneError("bem.f_max", f"the mesh resolves the waves up to {f_valid:.3g} Hz ({why}): the band "
                         f"{f_valid:.3g}-{omega.max() / (2 * math.pi):.3g} Hz is refused")
    prob = Problem(mesh, dofs, device.center_of_gravity, depth, device.rho, device.g)
    t_setup = time.perf_counter() - t0
    nw, nd, nh = len(omega), len(dofs), len(headings)
    A = np.zeros((nw, nd, nd))
    B = np.zeros((nw, nd, nd))
    FK = np.zeros((nw, nh, nd), complex)
    DIF = np.zeros((nw, nh, nd), complex)
    for k, w in enumerate(omega):
        r = prob.frequency(w, headings)
        A[k], B[k] = r["A"], r["B"]
        if nh:
            FK[k], DIF[k] = r["FK"], r["DIF"]
        if progress is not None:
            progress(1)
    _warn_negative_damping(omega, B, dofs)
    a_inf = prob.infinite_frequency() if infinite_frequency else None
    wall = time.perf_counter() - t0
    khs = hydrostatic_stiffness(device, dofs, mesh)
    summary = mesh.summary()
    summary["volume"] = float(device.hydrostatics().volume)
    prov = {"code": "wectool.bem", "solver_version": SOLVER_VERSION, "method": "constant-strength source panels, exact Rankine integrals",
            "green_function": "infinite depth: tabulated PV integral + asymptotics" if math.isinf(depth)
            else "finite depth: pole at m0 via deep table + log term + exponential fit of the rest",
            "irregular_frequency_lid": bool(np.any(mesh.is_lid)),
            "modes_solved": list(map(int, prob.modes)), "settings": opts,
            "wall_time_s": wall, "setup_time_s": t_setup, "n_frequencies": nw}
    return HydroData(omega=omega, dofs=dofs, headings=headings, added_mass=A, radiation_damping=B,
                     excitation_force=FK + DIF, hydrostatic_stiffness=khs, froude_krylov_force=FK,
                     diffraction_force=DIF, added_mass_inf=a_inf, depth=depth, rho=device.rho,
                     g=device.g, mesh=summary, provenance=prov)


def _resolved_wavenumber(mesh):
    """The largest K [1/m] the mesh resolves, (panels, lid): its panels against the wave (see
    PanelMesh.max_wavenumber), and the layer above the lid, whose first sloshing resonance
    near K = 1/depth must stay above 3 K (inf without a lid)."""
    k_lid = math.inf
    if np.any(mesh.is_lid):
        k_lid = 1.0 / (3.0 * float(-np.max(mesh.centroids[mesh.is_lid, 2])))
    return mesh.max_wavenumber(), k_lid


def _warn_negative_damping(omega, B, dofs, allowed: float = 0.005):
    """Warn where a diagonal damping B_jj falls below -``allowed`` of its peak (unphysical)."""
    for j, dof in enumerate(dofs):
        b = B[:, j, j]
        bad = b < -allowed * max(float(np.max(b)), 0.0)
        if np.any(bad):
            f = omega[bad] / (2 * math.pi)
            warnings.warn(f"BEM: the {dof} damping is negative (min {np.min(b):.3g}, peak {np.max(b):.3g}) at "
                          f"{np.count_nonzero(bad)} frequencies in {f.min():.3g}-{f.max():.3g} Hz: unphysical "
                          "(irregular frequencies without the lid, or panels too coarse)", stacklevel=3)


def hydrostatic_stiffness(device, dofs, mesh=None):
    """Linear hydrostatic stiffness [dof, dof] about the centre of gravity: heave from the
    hull's exact waterplane area; roll/pitch and their heave coupling from the waterplane
    moments, obtained on the panel mesh by the divergence theorem (int_wp f dA =
    -int_body f n_z dS for f = x, y, x^2, y^2, xy), so any hull shape works."""
    hs = device.hydrostatics()
    rho_g = device.rho * device.g
    K6 = np.zeros((6, 6))
    K6[2, 2] = hs.stiffness
    if mesh is not None and any(d in dofs for d in ("roll", "pitch", "yaw")):
        body = ~mesh.is_lid
        p = mesh.gauss_points[body] - device.center_of_gravity
        w = -(mesh.gauss_weights[body] * mesh.normals[body, 2:3])  # dA of the waterplane
        x, y = p[..., 0], p[..., 1]
        sx, sy = np.sum(w * x), np.sum(w * y)
        ixx, iyy, ixy = np.sum(w * y * y), np.sum(w * x * x), np.sum(w * x * y)
        zb = hs.center_of_buoyancy[2] - device.center_of_gravity[2]
        # moments about the centre of gravity: rho g (I_wp + V z_b) - m g z_g, z_g = 0 here
        K6[3, 3] = rho_g * (ixx + hs.volume * zb)
        K6[4, 4] = rho_g * (iyy + hs.volume * zb)
        K6[3, 4] = K6[4, 3] = -rho_g * ixy
        K6[2, 3] = K6[3, 2] = rho_g * sy
        K6[2, 4] = K6[4, 2] = -rho_g * sx
    idx = [DOF_NAMES.index(d) for d in dofs]
    return K6[np.ix_(idx, idx)]


def heave_resonance(hd, mass: float):
    """Heave resonance of Zi = B + i(w(M + A) - K/w): the zero of the reactance, with A(w)
    a cubic spline through hd.omega. Returns (f_r [Hz], f_undamped [Hz] =
    sqrt(K/(M + A(f_r)))/2pi, A(f_r)), or None when the reactance keeps its sign."""
    from scipy.interpolate import CubicSpline
    from scipy.optimize import brentq

    A, _, _, K = hd.heave()
    w = hd.omega
    react = w * (mass + A) - K / w
    idx = np.nonzero(np.diff(np.sign(react)))[0]
    if len(idx) == 0:
        return None
    i = int(idx[0])
    a_of = CubicSpline(w, A) if len(w) > 3 else (lambda x: np.interp(x, w, A))
    w_r = brentq(lambda x: x * (mass + a_of(x)) - K / x, w[i], w[i + 1], xtol=1e-12)
    a_r = float(a_of(w_r))
    return w_r / (2 * np.pi), math.sqrt(K / (mass + a_r)) / (2 * np.pi), a_r


def summary(hd, mass: float, n_rows: int = 6) -> str:
    """A short text report: mesh, timing, heave resonance, A33, B33, |X3| at a few frequencies."""
    depth = "infinite" if math.isinf(hd.depth) else f"{hd.depth:g} m"
    m, p = hd.mesh, hd.provenance
    lines = [f"mesh: {m.get('panels')} panels ({m.get('body_panels')} body + {m.get('lid_panels')} lid), "
             f"symmetry: {m.get('symmetry')}; depth {depth}; {len(hd.omega)} frequencies in "
             f"{p.get('wall_time_s', float('nan')):.2f} s"]
    if "heave" in hd.dofs:
        res = heave_resonance(hd, mass)
        if res is None:
            lines.append("heave resonance: outside the frequency band")
        else:
            lines.append(f"heave resonance (Zi reactance = 0, M = {mass:g} kg): {res[0]:.4f} Hz; "
                         f"undamped estimate sqrt(K/(M+A))/2pi = {res[1]:.4f} Hz with A33 = {res[2]:.1f} kg")
        A, B, X, K = hd.heave()
        lines.append(f"{'f [Hz]':>8} {'A33 [kg]':>10} {'B33 [N s/m]':>12} {'|X3| [N/m]':>11}")
        for k in np.unique(np.linspace(0, len(hd.omega) - 1, min(n_rows, len(hd.omega))).round().astype(int)):
            lines.append(f"{hd.omega[k] / (2 * np.pi):8.3f} {A[k]:10.1f} {B[k]:12.1f} {abs(X[k]):11.1f}")
    return "\n".join(lines)
