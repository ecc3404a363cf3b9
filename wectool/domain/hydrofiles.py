"""Hydrodynamic coefficients in the formats of other codes, in and out of ``HydroData``
(the writers take a HydroData; the readers return its fields, which ``HydroData.read``,
``read_netcdf``, ``read_wamit``, ``read_nemoh`` and ``from_xarray`` build and check).

Capytaine / WecOptTool dataset (xarray, NetCDF): ``added_mass``, ``radiation_damping`` over
(omega, radiating_dof, influenced_dof); ``Froude_Krylov_force``, ``diffraction_force``,
``excitation_force`` (complex, per unit wave amplitude) over (omega, wave_direction,
influenced_dof); ``hydrostatic_stiffness``, ``inertia_matrix`` over (influenced_dof,
radiating_dof); coordinates omega [rad/s], freq [Hz], period [s], wave_direction [rad],
rho, g, water_depth (inf: deep), body_name; DOFs named "Surge" ... "Yaw". In the NetCDF file
a complex array gains a leading ``complex`` dimension with coordinate ["re", "im"], as
Capytaine writes it. Capytaine's complex amplitudes are relative to exp(-i omega t),
wectool's to exp(+i omega t): the forces are conjugated both ways. A matrix entry
A[i, j] of wectool is the force on DOF i per unit acceleration of DOF j, Capytaine's
(radiating_dof = j, influenced_dof = i).

WAMIT (``.1``, ``.3``, ``.hst``; lengths non-dimensionalised by ULEN, L below):
``.1`` rows ``PER I J Abar [Bbar]``, A = rho L^k Abar, B = rho omega L^k Bbar, k = 3, 4, 5 for
translation-translation, mixed, rotation-rotation (PER = 0: infinite frequency, PER < 0:
zero frequency); ``.3`` rows ``PER BETA I |Xbar| phase[deg] Re Im``, X = rho g L^m Xbar,
m = 2 (force), 3 (moment), exp(+i omega t), BETA in degrees; ``.hst`` rows ``I J Cbar``,
C = rho g L^k Cbar, k = 2, 3, 4 as for A less one.

NEMOH (a working folder): ``Results/RadiationCoefficients.tec`` (a zone per radiating DOF,
rows ``w A(1) B(1) A(2) B(2) ...``), ``Results/ExcitationForce.tec`` (a zone per heading,
"beta = X deg" in its title, rows ``w |F1| ang(F1) ...`` with phases in radians relative to
exp(-i omega t)), ``Mesh/KH.dat`` (the 6 x 6 hydrostatic stiffness), all dimensional.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np

from wectool.domain.atomicio import atomic_path
from wectool.domain.device import DOF_NAMES
from wectool.domain.errors import SceneError

CAPYTAINE_DOFS = tuple(d.capitalize() for d in DOF_NAMES)
TIME_CONVENTION = ("complex amplitudes relative to exp(-i omega t) (Capytaine's); wectool's "
                   "exp(+i omega t) values are conjugated on the way out and in")
_FORCES = (("Froude_Krylov_force", "froude_krylov_force"), ("diffraction_force", "diffraction_force"),
           ("excitation_force", "excitation_force"))


def harmonic_grid(f1: float, n: int) -> np.ndarray:
    """omega = 2 pi f1 (1, 2, ..., n) [rad/s]: the evenly spaced grid without zero that
    WecOptTool's pseudo-spectral model requires."""
    if not (isinstance(f1, (int, float)) and math.isfinite(f1) and f1 > 0):
        raise SceneError("f1", f"{f1!r} Hz; the fundamental frequency must be a finite number > 0")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SceneError("n", f"{n!r}; the number of harmonics must be an integer >= 1")
    return 2 * np.pi * f1 * np.arange(1, n + 1)


def rigid_inertia(mass: float, inertia, dofs) -> np.ndarray:
    """The rigid-body inertia matrix over ``dofs``: ``mass`` on the translations, the 3 x 3
    ``inertia`` [kg m^2] about the centre of gravity on the rotations."""
    full = np.zeros((6, 6))
    full[:3, :3] = mass * np.eye(3)
    full[3:, 3:] = np.asarray(inertia, float).reshape(3, 3)
    idx = [DOF_NAMES.index(d) for d in dofs]
    return full[np.ix_(idx, idx)]


# --- out -------------------------------------------------------------------------------
def to_xarray(hd, mass=None, body_name: str = "body"):
    """The Capytaine-layout dataset of ``hd`` (complex arrays in memory, exp(-i omega t)).
    ``mass``: None (no inertia_matrix), the inertia matrix over ``hd.dofs``, or a number
    when every DOF is a translation."""
    import xarray as xr

    nd = len(hd.dofs)
    names = [CAPYTAINE_DOFS[DOF_NAMES.index(d)] for d in hd.dofs]
    rad = ("omega", "radiating_dof", "influenced_dof")
    exc = ("omega", "wave_direction", "influenced_dof")
    mat = ("influenced_dof", "radiating_dof")
    data = {"added_mass": (rad, hd.added_mass.transpose(0, 2, 1)),
            "radiation_damping": (rad, hd.radiation_damping.transpose(0, 2, 1)),
            "hydrostatic_stiffness": (mat, hd.hydrostatic_stiffness)}
    for capy, own in _FORCES:
        value = getattr(hd, own)
        if value is not None:
            data[capy] = (exc, np.conj(value))
    if hd.froude_krylov_force is None or hd.diffraction_force is None:
        warnings.warn("the coefficients hold the total excitation force only; Froude_Krylov_force and "
                      "diffraction_force are left out (WecOptTool's WEC.from_bem needs both)", stacklevel=2)
    if mass is not None:
        m = np.asarray(mass, float)
        if m.ndim == 0:
            rotations = [d for d in hd.dofs if DOF_NAMES.index(d) >= 3]
            if rotations:
                raise SceneError("mass", f"a number cannot give the inertia of {rotations}; pass the "
                                 f"{nd} x {nd} inertia matrix over {list(hd.dofs)}")
            m = float(m) * np.eye(nd)
        if m.shape != (nd, nd) or not np.all(np.isfinite(m)):
            raise SceneError("mass", f"expected a finite {nd} x {nd} inertia matrix over {list(hd.dofs)}, got shape {m.shape}")
        data["inertia_matrix"] = (mat, m)
    if np.all(np.isfinite(hd.added_mass_inf)):
        data["added_mass_inf"] = (("radiating_dof", "influenced_dof"), hd.added_mass_inf.T)
    coords = {"omega": hd.omega, "freq": ("omega", hd.omega / (2 * np.pi)), "period": ("omega", 2 * np.pi / hd.omega),
              "wave_direction": hd.headings, "radiating_dof": names, "influenced_dof": names,
              "rho": hd.rho, "g": hd.g, "water_depth": hd.depth, "body_name": body_name}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({"time_convention": TIME_CONVENTION, "wave_amplitude": "forces per unit wave amplitude [N/m, N m/m]",
                     "wave_direction_units": "rad", "created_by": "wectool",
                     "source_code": str(hd.provenance.get("code", "unknown"))})
    units = {"added_mass": "kg, kg m, kg m^2", "radiation_damping": "N s/m, N s, N m s",
             "hydrostatic_stiffness": "N/m, N, N m", "inertia_matrix": "kg, kg m, kg m^2",
             "added_mass_inf": "kg, kg m, kg m^2 (omega -> infinity)"}
    for name, unit in units.items():
        if name in ds:
            ds[name].attrs["units"] = unit
    for capy, _ in _FORCES:
        if capy in ds:
            ds[capy].attrs.update(units="N/m, N m/m", time_convention="exp(-i omega t)")
    ds["omega"].attrs["units"] = "rad/s"
    ds["wave_direction"].attrs["units"] = "rad"
    return ds


def to_netcdf(hd, path, mass=None, body_name: str = "body") -> Path:
    """Write :func:`to_xarray`'s dataset as Capytaine writes NetCDF (complex arrays split
    over a leading ``complex`` dimension ["re", "im"]), atomically."""
    ds = to_xarray(hd, mass=mass, body_name=body_name)
    for name in list(ds.data_vars):
        da = ds[name]
        if np.iscomplexobj(da.values):
            split = np.stack([da.values.real, da.values.imag])
            ds[name] = (("complex",) + da.dims, split, da.attrs)
    ds.coords["complex"] = ["re", "im"]
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    return Path(path)


# --- in --------------------------------------------------------------------------------
def xarray_fields(ds, source: str = "dataset") -> dict:
    """HydroData's fields from a Capytaine-layout dataset (complex arrays merged or split over a
    ``complex`` dimension). A frequency omega = inf gives the infinite-frequency added mass;
    omega = 0 is dropped with a warning."""
    if "complex" in ds.dims:
        ds = ds.copy()
        for name in list(ds.data_vars):
            if "complex" in ds[name].dims:
                da = ds[name]
                ds[name] = da.sel(complex="re", drop=True) + 1j * da.sel(complex="im", drop=True)
        ds = ds.drop_vars("complex")
    missing = [v for v in ("added_mass", "radiation_damping", "hydrostatic_stiffness") if v not in ds]
    has_parts = "Froude_Krylov_force" in ds and "diffraction_force" in ds
    if "excitation_force" not in ds and not has_parts:
        missing.append("excitation_force (or Froude_Krylov_force and diffraction_force)")
    if missing:
        raise SceneError(source, f"is not a Capytaine coefficient dataset: no {', '.join(missing)}")
    try:
        dofs = tuple(DOF_NAMES[CAPYTAINE_DOFS.index(str(d).capitalize())] for d in ds["influenced_dof"].values)
    except ValueError:
        raise SceneError(source, f"DOFs {list(map(str, ds['influenced_dof'].values))}; wectool reads the rigid-body "
                         f"DOFs {list(CAPYTAINE_DOFS)}") from None
    if [str(d) for d in ds["radiating_dof"].values] != [str(d) for d in ds["influenced_dof"].values]:
        raise SceneError(source, "radiating_dof and influenced_dof must list the same DOFs in the same order")
    scalars = {}
    for name in ("rho", "g", "water_depth"):
        if name not in ds.coords or ds[name].size != 1:
            raise SceneError(source, f"needs one scalar coordinate {name!r} (one body, one fluid, one depth)")
        scalars[name] = float(ds[name].values)
    omega = np.asarray(ds["omega"].values, float)
    keep = np.isfinite(omega) & (omega > 0)
    if np.any(omega == 0):
        warnings.warn(f"{source}: the zero-frequency coefficients are dropped (wectool holds omega > 0)", stacklevel=2)
    rad = ("omega", "radiating_dof", "influenced_dof")
    exc = ("omega", "wave_direction", "influenced_dof")
    am = ds["added_mass"].transpose(*rad).values
    a_inf = am[np.isinf(omega)][0].T if np.any(np.isinf(omega)) else None
    if a_inf is None and "added_mass_inf" in ds:
        a_inf = ds["added_mass_inf"].transpose("radiating_dof", "influenced_dof").values.T
    forces = {own: np.conj(ds[capy].transpose(*exc).values[keep]) for capy, own in _FORCES if capy in ds}
    if "excitation_force" not in forces:
        forces["excitation_force"] = forces["froude_krylov_force"] + forces["diffraction_force"]
    return dict(omega=omega[keep], dofs=dofs, headings=np.asarray(ds["wave_direction"].values, float),
                   added_mass=am[keep].transpose(0, 2, 1),
                   radiation_damping=ds["radiation_damping"].transpose(*rad).values[keep].transpose(0, 2, 1),
                   hydrostatic_stiffness=ds["hydrostatic_stiffness"].transpose("influenced_dof", "radiating_dof").values,
                   added_mass_inf=a_inf, depth=scalars["water_depth"], rho=scalars["rho"], g=scalars["g"],
                   provenance={"code": str(ds.attrs.get("source_code", "capytaine")), "file": source}, **forces)


def netcdf_fields(path) -> dict:
    """HydroData's fields from a Capytaine (or :func:`to_netcdf`) NetCDF file."""
    import xarray as xr

    path = existing(path)
    try:
        with xr.open_dataset(path) as ds:
            ds.load()
    except (OSError, ValueError) as exc:
        raise SceneError(str(path), f"cannot be read as NetCDF ({exc})") from None
    return xarray_fields(ds, str(path))


def _wamit_power(i: int, j: int | None = None, base: int = 3) -> int:
    """L's power for entry (i, j) (1-based DOFs): base for translation-translation, + 1 per
    rotation."""
    return base + (i > 3) + (0 if j is None else (j > 3))


def _rows(path: Path, ncol_min: int) -> list[list[float]]:
    rows = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            values = [float(v.replace("D", "E").replace("d", "e")) for v in line.split()]
        except ValueError:
            raise SceneError(f"{path}:{n}", f"expected numbers, got {line.strip()!r}") from None
        if len(values) < ncol_min:
            raise SceneError(f"{path}:{n}", f"expected at least {ncol_min} numbers, got {len(values)}")
        rows.append(values)
    if not rows:
        raise SceneError(str(path), "holds no data")
    return rows


def wamit_fields(path, rho: float, g: float, ulen: float = 1.0, depth: float = math.inf, dofs=None) -> dict:
    """HydroData's fields from WAMIT's ``.1``, ``.3`` and ``.hst`` files (``path``: any of them, or
    their common stem), dimensionalised with ``rho``, ``g`` and the length scale ``ulen``.
    ``dofs``: the DOFs to keep (default: those in the ``.1`` file)."""
    stem = Path(path)
    stem = stem.with_suffix("") if stem.suffix in (".1", ".3", ".hst") else stem
    f1, f3, fh = (existing(stem.with_suffix(s)) for s in (".1", ".3", ".hst"))
    if not (ulen > 0 and math.isfinite(ulen)):
        raise SceneError("ulen", f"{ulen!r}; WAMIT's length scale must be a finite number > 0")
    r1 = _rows(f1, 4)
    found = sorted({int(r[1]) for r in r1} | {int(r[2]) for r in r1})
    bad = [i for i in found if not 1 <= i <= 6]
    if bad:
        raise SceneError(str(f1), f"DOF indices {bad}; wectool reads one body's 6 rigid DOFs (1-6)")
    dofs = tuple(DOF_NAMES[i - 1] for i in found) if dofs is None else tuple(dofs)
    idx = {DOF_NAMES.index(d) + 1: k for k, d in enumerate(dofs)}
    periods = sorted({r[0] for r in r1 if r[0] > 0}, reverse=True)
    omega = 2 * np.pi / np.array(periods)
    wi = {p: k for k, p in enumerate(periods)}
    nw, nd = len(omega), len(dofs)
    A, B = np.zeros((nw, nd, nd)), np.zeros((nw, nd, nd))
    seen_ab = np.zeros((nw, nd, nd), bool)
    a_inf = np.full((nd, nd), np.nan)
    for n, r in enumerate(r1):
        i, j = int(r[1]), int(r[2])
        if i not in idx or j not in idx:
            continue
        scale = rho * ulen ** _wamit_power(i, j)
        if r[0] == 0:
            a_inf[idx[i], idx[j]] = scale * r[3]
        elif r[0] > 0:
            if len(r) < 5:
                raise SceneError(f"{f1}", f"row {n + 1} (period {r[0]:g} s) has no damping column")
            k = wi[r[0]]
            A[k, idx[i], idx[j]] = scale * r[3]
            B[k, idx[i], idx[j]] = scale * omega[k] * r[4]
            seen_ab[k, idx[i], idx[j]] = True
    r3 = _rows(f3, 7)
    betas = sorted({r[1] for r in r3})
    X = np.zeros((nw, len(betas), nd), complex)
    seen_x = np.zeros(X.shape, bool)
    for r in r3:
        i = int(r[2])
        if i in idx and r[0] in wi:
            at = (wi[r[0]], betas.index(r[1]), idx[i])
            X[at] = rho * g * ulen ** _wamit_power(i, base=2) * r[3] * np.exp(1j * np.radians(r[4]))
            seen_x[at] = True
    K = np.zeros((nd, nd))
    for r in _rows(fh, 3):
        i, j = int(r[0]), int(r[1])
        if i in idx and j in idx:
            K[idx[i], idx[j]] = rho * g * ulen ** _wamit_power(i, j, base=2) * r[2]
    for name, seen, where in (("added mass and damping", seen_ab, f1), ("excitation", seen_x, f3)):
        if not np.all(seen):
            raise SceneError(str(where), f"the {name} is missing for some frequency, heading or DOF of {list(dofs)}")
    return dict(omega=omega, dofs=dofs, headings=np.radians(betas), added_mass=A, radiation_damping=B,
                excitation_force=X, hydrostatic_stiffness=K, added_mass_inf=a_inf, depth=depth, rho=rho, g=g,
                provenance={"code": "WAMIT", "file": str(stem), "ulen": ulen})


def _tec_zones(path: Path) -> list[tuple[str, np.ndarray]]:
    """(title, rows) of each zone of a Tecplot POINT file."""
    zones, title, rows = [], None, []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        text = line.strip()
        if text.lower().startswith("zone"):
            if title is not None:
                zones.append((title, np.array(rows)))
            title, rows = text, []
        elif text and title is not None:
            try:
                rows.append([float(v) for v in text.split()])
            except ValueError:
                raise SceneError(f"{path}:{n}", f"expected numbers, got {text!r}") from None
    if title is not None:
        zones.append((title, np.array(rows)))
    if not zones or any(r.ndim != 2 or r.size == 0 for _, r in zones):
        raise SceneError(str(path), "has no Tecplot zones of numbers")
    return zones


def nemoh_fields(folder, rho: float, g: float, depth: float = math.inf, dofs=None) -> dict:
    """HydroData's fields from a NEMOH working folder (``Results/RadiationCoefficients.tec``,
    ``Results/ExcitationForce.tec``, ``Mesh/KH.dat``); ``dofs``: the DOFs to keep (default:
    all six)."""
    folder = Path(folder)
    rad_file = existing(folder / "Results" / "RadiationCoefficients.tec")
    exc_file = existing(folder / "Results" / "ExcitationForce.tec")
    kh_file = existing(folder / "Mesh" / "KH.dat")
    rad = _tec_zones(rad_file)
    nrad = len(rad)
    omega = rad[0][1][:, 0]
    for _, rows in rad:
        if rows.shape != (len(omega), 1 + 2 * nrad) or not np.array_equal(rows[:, 0], omega):
            raise SceneError(str(rad_file), f"each zone must hold the same {len(omega)} frequencies and "
                             f"{nrad} (A, B) pairs, one zone per radiating DOF")
    if nrad > 6:
        raise SceneError(str(rad_file), f"{nrad} radiating DOFs; wectool reads one body's 6 rigid DOFs")
    dofs = DOF_NAMES[:nrad] if dofs is None else tuple(dofs)
    idx = [DOF_NAMES.index(d) for d in dofs]
    if max(idx) >= nrad:
        raise SceneError(str(rad_file), f"has {nrad} DOFs; {list(dofs)} asked for")
    AB = np.stack([rows[:, 1:] for _, rows in rad], axis=1)  # (nw, radiating, 2 * influenced)
    A = AB[:, :, 0::2].transpose(0, 2, 1)[np.ix_(range(len(omega)), idx, idx)]
    B = AB[:, :, 1::2].transpose(0, 2, 1)[np.ix_(range(len(omega)), idx, idx)]
    exc = _tec_zones(exc_file)
    betas = []
    for title, rows in exc:
        m = re.search(r"beta\s*=\s*([-+0-9.eE]+)", title)
        if m is None or rows.shape != (len(omega), 1 + 2 * nrad) or not np.allclose(rows[:, 0], omega):
            raise SceneError(str(exc_file), f"zone {title!r}: expected 'beta = X deg' in its title and the "
                             f"{len(omega)} frequencies of {rad_file.name} with {nrad} (|F|, phase) pairs")
        betas.append(float(m.group(1)))
    X = np.stack([rows[:, 1::2] * np.exp(-1j * rows[:, 2::2]) for _, rows in exc], axis=1)[:, :, idx]
    try:
        K = np.loadtxt(kh_file, ndmin=2)
    except ValueError as exc_:
        raise SceneError(str(kh_file), f"cannot be read as a 6 x 6 matrix ({exc_})") from None
    if K.shape != (6, 6):
        raise SceneError(str(kh_file), f"expected a 6 x 6 matrix, got shape {K.shape}")
    return dict(omega=omega, dofs=dofs, headings=np.radians(betas), added_mass=A, radiation_damping=B,
                excitation_force=X, hydrostatic_stiffness=K[np.ix_(idx, idx)], depth=depth, rho=rho, g=g,
                provenance={"code": "NEMOH", "file": str(folder)})


def check_physics(hd, source: str, symmetry_tol: float = 0.01, damping_tol: float = 1e-6) -> None:
    """Warn, naming the frequencies, where A or B is not symmetric (an entry off its
    transpose by more than ``symmetry_tol`` of the matrix's largest entry) or a diagonal
    damping is negative (below -``damping_tol`` of that DOF's peak): radiation from an
    oscillating body carries energy away, B_ii >= 0."""
    f = hd.omega / (2 * np.pi)
    for name in ("added_mass", "radiation_damping"):
        m = getattr(hd, name)
        scale = np.abs(m).max(axis=(1, 2))
        skew = np.abs(m - m.transpose(0, 2, 1)).max(axis=(1, 2))
        bad = skew > symmetry_tol * np.where(scale > 0, scale, 1.0)
        if np.any(bad):
            warnings.warn(f"{source}: {name} is not symmetric at {_freqs(f[bad])} Hz (largest |M - M^T| "
                          f"{skew[bad].max():.3g}); check the file's DOF order", stacklevel=3)
    for k, dof in enumerate(hd.dofs):
        b = hd.radiation_damping[:, k, k]
        bad = b < -damping_tol * max(np.abs(b).max(), 1e-300)
        if np.any(bad):
            warnings.warn(f"{source}: negative {dof} radiation damping at {_freqs(f[bad])} Hz (down to "
                          f"{b.min():.4g}, peak {b.max():.4g}): the coefficients are unphysical there", stacklevel=3)


def _freqs(f: np.ndarray) -> str:
    shown = ", ".join(f"{x:.4g}" for x in f[:8])
    return shown + (f" ... ({len(f)} frequencies)" if len(f) > 8 else "")


def existing(path, folder_ok: bool = False) -> Path:
    path = Path(path)
    if not (path.is_file() or (folder_ok and path.is_dir())):
        raise SceneError(str(path), "coefficient file not found")
    return path
