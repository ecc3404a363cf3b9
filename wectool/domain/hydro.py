"""Linear hydrodynamic coefficients of a body, and their files.

``HydroData`` holds, for frequencies ``omega`` [rad/s], DOFs and wave headings [rad]:

    added_mass[omega, dof, dof]           [kg, kg m, kg m^2]
    radiation_damping[omega, dof, dof]    [N s/m, ...]
    excitation_force[omega, heading, dof] complex, per unit wave amplitude [N/m],
                                          exp(+i*omega*t) convention, wave crest at x = 0
    froude_krylov_force, diffraction_force  the two parts of excitation_force
    hydrostatic_stiffness[dof, dof]       [N/m, ...]
    added_mass_inf[dof, dof]              infinite-frequency added mass (NaN if unknown)

Native file (``save``/``load``, HDF5): one dataset per array above at the root, complex
arrays stored as complex128, and attributes ``dofs``, ``depth`` (inf for deep water),
``rho``, ``g``, ``format = "wectool-hydro"``, ``version``; groups ``mesh`` and
``provenance`` hold their dictionaries as attributes.

WEC-Sim BEMIO export (``to_bemio``): see :meth:`HydroData.to_bemio`. Capytaine / WecOptTool
datasets (``to_xarray``, ``to_netcdf``) and the readers of Capytaine, WAMIT and NEMOH files:
:mod:`wectool.domain.hydrofiles`.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wectool.domain import hydrofiles
from wectool.domain.atomicio import atomic_h5
from wectool.domain.device import DOF_NAMES
from wectool.domain.errors import SceneError, check_range

FORMAT = "wectool-hydro"
VERSION = 1


@dataclass
class HydroData:
    omega: np.ndarray
    dofs: tuple
    headings: np.ndarray
    added_mass: np.ndarray
    radiation_damping: np.ndarray
    excitation_force: np.ndarray
    hydrostatic_stiffness: np.ndarray
    froude_krylov_force: np.ndarray | None = None
    diffraction_force: np.ndarray | None = None
    added_mass_inf: np.ndarray | None = None
    depth: float = math.inf
    rho: float = 1000.0
    g: float = 9.81
    mesh: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def __post_init__(self):
        self.dofs = tuple(self.dofs)
        unknown = [d for d in self.dofs if d not in DOF_NAMES]
        if unknown:
            raise SceneError("hydro.dofs", f"unknown DOFs {unknown}; allowed {list(DOF_NAMES)}")
        self.omega = _array("omega", self.omega, float, None)
        if self.omega.ndim != 1 or self.omega.size == 0 or np.any(self.omega <= 0):
            raise SceneError("hydro.omega", "frequencies must be a non-empty list of values > 0 rad/s")
        if np.any(np.diff(self.omega) <= 0):
            raise SceneError("hydro.omega", "frequencies must be strictly increasing")
        self.headings = np.atleast_1d(_array("headings", self.headings, float, None))
        nw, nd, nh = len(self.omega), len(self.dofs), len(self.headings)
        self.added_mass = _array("added_mass", self.added_mass, float, (nw, nd, nd))
        self.radiation_damping = _array("radiation_damping", self.radiation_damping, float, (nw, nd, nd))
        self.excitation_force = _array("excitation_force", self.excitation_force, complex, (nw, nh, nd))
        self.hydrostatic_stiffness = _array("hydrostatic_stiffness", self.hydrostatic_stiffness, float, (nd, nd))
        for name in ("froude_krylov_force", "diffraction_force"):
            v = getattr(self, name)
            setattr(self, name, None if v is None else _array(name, v, complex, (nw, nh, nd)))
        if self.added_mass_inf is None:
            self.added_mass_inf = np.full((nd, nd), np.nan)
        self.added_mass_inf = _array("added_mass_inf", self.added_mass_inf, float, (nd, nd), nan_ok=True)
        if not float(self.depth) > 0:  # also NaN
            raise SceneError("hydro.depth", f"{self.depth!r} m; water depth must be > 0 (or inf for deep water)")
        self.depth = float(self.depth)
        self.rho = check_range("hydro.rho", self.rho, 0.0, low_open=True)
        self.g = check_range("hydro.g", self.g, 0.0, low_open=True)

    def dof_index(self, dof: str) -> int:
        if dof not in self.dofs:
            raise SceneError("dof", f"{dof!r} is not in this HydroData (has {list(self.dofs)})")
        return self.dofs.index(dof)

    def heave(self):
        """(A33, B33, X3 at the first heading (None without headings), K33) over omega."""
        i = self.dof_index("heave")
        x3 = self.excitation_force[:, 0, i] if len(self.headings) else None
        return self.added_mass[:, i, i], self.radiation_damping[:, i, i], x3, self.hydrostatic_stiffness[i, i]

    # --- native HDF5 ---------------------------------------------------------------------
    _ARRAYS = ("omega", "headings", "added_mass", "radiation_damping", "excitation_force",
               "hydrostatic_stiffness", "froude_krylov_force", "diffraction_force", "added_mass_inf")

    def save(self, path: str | Path) -> Path:
        """Write the native HDF5 file atomically (temporary name, then rename)."""
        path = Path(path)
        with atomic_h5(path) as f:
            f.attrs["format"] = FORMAT
            f.attrs["version"] = VERSION
            f.attrs["dofs"] = json.dumps(list(self.dofs))
            f.attrs["depth"] = self.depth
            f.attrs["rho"] = self.rho
            f.attrs["g"] = self.g
            for name in self._ARRAYS:
                value = getattr(self, name)
                if value is not None:
                    f.create_dataset(name, data=value)
            for group in ("mesh", "provenance"):
                grp = f.create_group(group)
                for key, value in getattr(self, group).items():
                    grp.attrs[key] = json.dumps(value, default=_json_default)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "HydroData":
        import h5py

        path = Path(path)
        if not path.is_file():
            raise SceneError(str(path), "hydro file not found")
        try:
            with h5py.File(path, "r") as f:
                if f.attrs.get("format") != FORMAT:
                    raise SceneError(str(path), f"is not a {FORMAT} file (format attribute {f.attrs.get('format')!r})")
                kw = {name: f[name][()] for name in cls._ARRAYS if name in f}
                meta = {g: {k: json.loads(v) for k, v in f[g].attrs.items()} for g in ("mesh", "provenance")}
                return cls(dofs=tuple(json.loads(f.attrs["dofs"])), depth=float(f.attrs["depth"]),
                           rho=float(f.attrs["rho"]), g=float(f.attrs["g"]), **kw, **meta)
        except OSError as exc:
            raise SceneError(str(path), f"cannot be read as HDF5 ({exc})") from None

    # --- Capytaine / WecOptTool, WAMIT, NEMOH (wectool.domain.hydrofiles) ------------------
    def to_xarray(self, mass=None, body_name: str = "body"):
        """The Capytaine-layout xarray Dataset (forces in exp(-i omega t)); ``mass``: the
        inertia matrix over ``dofs`` (or a number for translations only), None to leave
        ``inertia_matrix`` out."""
        return hydrofiles.to_xarray(self, mass=mass, body_name=body_name)

    def to_netcdf(self, path: str | Path, mass=None, body_name: str = "body") -> Path:
        """Write the Capytaine-layout NetCDF file that Capytaine and WecOptTool's
        ``read_netcdf`` read (complex arrays over a leading ``complex`` = ["re", "im"])."""
        return hydrofiles.to_netcdf(self, path, mass=mass, body_name=body_name)

    @classmethod
    def _checked(cls, fields: dict, source: str) -> "HydroData":
        hd = cls(**fields)
        hydrofiles.check_physics(hd, source)
        return hd

    @classmethod
    def from_xarray(cls, ds, source: str = "dataset") -> "HydroData":
        """From a Capytaine-layout dataset (complex arrays merged or split)."""
        return cls._checked(hydrofiles.xarray_fields(ds, source), source)

    @classmethod
    def read_netcdf(cls, path: str | Path) -> "HydroData":
        """From a Capytaine NetCDF file (or one :meth:`to_netcdf` wrote)."""
        return cls._checked(hydrofiles.netcdf_fields(path), str(path))

    @classmethod
    def read_wamit(cls, path: str | Path, rho: float, g: float, ulen: float = 1.0, depth: float = math.inf,
                   dofs=None) -> "HydroData":
        """From WAMIT's .1, .3 and .hst files (``path``: one of them or their stem)."""
        return cls._checked(hydrofiles.wamit_fields(path, rho, g, ulen, depth, dofs), str(path))

    @classmethod
    def read_nemoh(cls, folder: str | Path, rho: float, g: float, depth: float = math.inf, dofs=None) -> "HydroData":
        """From a NEMOH working folder (Results/*.tec, Mesh/KH.dat)."""
        return cls._checked(hydrofiles.nemoh_fields(folder, rho, g, depth, dofs), str(folder))

    @classmethod
    def read(cls, path: str | Path, rho: float, g: float, depth: float = math.inf) -> "HydroData":
        """A user's coefficients by their kind: ``.nc`` Capytaine NetCDF, ``.h5`` wectool's
        native file, ``.1``/``.3``/``.hst`` WAMIT (ULEN = 1), a folder NEMOH. WAMIT and NEMOH
        files do not give rho, g and the depth: these are the caller's; the others' must
        agree with them."""
        path = hydrofiles.existing(path, folder_ok=True)
        if path.is_dir():
            return cls.read_nemoh(path, rho=rho, g=g, depth=depth)
        if path.suffix in (".1", ".3", ".hst"):
            return cls.read_wamit(path, rho=rho, g=g, depth=depth)
        if path.suffix == ".nc":
            hd = cls.read_netcdf(path)
        elif path.suffix == ".h5":
            hd = cls.load(path)
            hydrofiles.check_physics(hd, str(path))
        else:
            raise SceneError(str(path), "unknown kind of coefficient file; give a Capytaine .nc, a wectool .h5, "
                             "WAMIT .1/.3/.hst files or a NEMOH working folder")
        for name, own, theirs in (("depth", depth, hd.depth), ("rho", rho, hd.rho), ("g", g, hd.g)):
            if not (own == theirs or math.isclose(own, theirs, rel_tol=1e-9)):
                raise SceneError(str(path), f"the coefficients are for {name} = {theirs:g}; the scene has {name} = {own:g}")
        return hd

    def select_dofs(self, dofs) -> "HydroData":
        """These coefficients restricted to ``dofs`` (each must be here)."""
        dofs = tuple(dofs)
        missing = [d for d in dofs if d not in self.dofs]
        if missing:
            raise SceneError("hydro.dofs", f"the coefficients have DOFs {list(self.dofs)}; {missing} asked for")
        if dofs == self.dofs:
            return self
        i = [self.dofs.index(d) for d in dofs]
        w = range(len(self.omega))
        parts = {name: (None if getattr(self, name) is None else getattr(self, name)[..., i])
                 for name in ("excitation_force", "froude_krylov_force", "diffraction_force")}
        return HydroData(omega=self.omega, dofs=dofs, headings=self.headings,
                         added_mass=self.added_mass[np.ix_(w, i, i)],
                         radiation_damping=self.radiation_damping[np.ix_(w, i, i)],
                         hydrostatic_stiffness=self.hydrostatic_stiffness[np.ix_(i, i)],
                         added_mass_inf=self.added_mass_inf[np.ix_(i, i)], depth=self.depth, rho=self.rho,
                         g=self.g, mesh=self.mesh, provenance=self.provenance, **parts)

    # --- WEC-Sim BEMIO -------------------------------------------------------------------
    def to_bemio(self, path: str | Path, body_name: str = "body1", cg=(0.0, 0.0, 0.0), cb=None,
                 volume: float | None = None) -> Path:
        """Write the HDF5 layout WEC-Sim's BEMIO produces (``writeBEMIOH5``), one body.

        Coefficients are expanded to 6 DOFs (zeros where not computed) and stored
        non-dimensional and unscaled as BEMIO does (``simulation_parameters/scaled = 0``):

            body1/hydro_coeffs/added_mass/all            A / rho            (6, 6, nw)
            body1/hydro_coeffs/added_mass/inf_freq       A_inf / rho        (6, 6)
            body1/hydro_coeffs/radiation_damping/all     B / (rho*omega)    (6, 6, nw)
            body1/hydro_coeffs/excitation/{re,im,mag,phase}  X / (rho*g)    (6, nh, nw)
            body1/hydro_coeffs/excitation/froude-krylov/{re,im,...}, scattering/{...}
            body1/hydro_coeffs/linear_restoring_stiffness    K / (rho*g)    (6, 6)
            body1/properties/{name, body_number, cg, cb, disp_vol, dof}
            simulation_parameters/{w, T, wave_dir [deg], water_depth ('infinite' or m),
                                   rho, g, scaled}, bem_data/code

        Excitation phases follow WEC-Sim's exp(+i*omega*t) convention, as here.

        ``added_mass/inf_freq`` is written only when ``added_mass_inf`` is known for every
        DOF pair (``wectool.bem.solve`` computes it by default); otherwise the dataset is
        left out with a warning rather than written as zeros, and WEC-Sim's reader then
        stops on the missing field instead of running with a wrong infinite-frequency mass.
        """
        nw, nh = len(self.omega), len(self.headings)
        idx = [DOF_NAMES.index(d) for d in self.dofs]

        def six(a, extra_shape=()):
            out = np.zeros((6, 6) + extra_shape, dtype=a.dtype)
            for i, di in enumerate(idx):
                for j, dj in enumerate(idx):
                    out[di, dj] = a[..., i, j] if not extra_shape else a[:, i, j]
            return out

        am = six(self.added_mass, (nw,)) / self.rho
        bd = six(self.radiation_damping, (nw,)) / (self.rho * self.omega)
        khs = six(self.hydrostatic_stiffness) / (self.rho * self.g)

        def exc6(x):
            out = np.zeros((6, nh, nw), dtype=complex)
            for i, di in enumerate(idx):
                out[di] = x[:, :, i].T
            return out / (self.rho * self.g)

        path = Path(path)
        with atomic_h5(path) as f:
            b = f"{body_name}"
            f[f"{b}/hydro_coeffs/added_mass/all"] = am
            if np.all(np.isfinite(self.added_mass_inf)):
                f[f"{b}/hydro_coeffs/added_mass/inf_freq"] = six(self.added_mass_inf) / self.rho
            else:
                missing = [f"{self.dofs[i]}-{self.dofs[j]}" for i, j in np.argwhere(~np.isfinite(self.added_mass_inf))]
                warnings.warn(f"{path}: the infinite-frequency added mass is unknown for {', '.join(missing)}; "
                              "added_mass/inf_freq is left out (wectool.bem.solve computes it unless infinite_frequency=False)",
                              stacklevel=2)
            f[f"{b}/hydro_coeffs/radiation_damping/all"] = bd
            f[f"{b}/hydro_coeffs/linear_restoring_stiffness"] = khs
            parts = {"": self.excitation_force, "froude-krylov/": self.froude_krylov_force,
                     "scattering/": self.diffraction_force}
            for prefix, x in parts.items():
                if x is None:
                    continue
                e = exc6(x)
                for name, val in (("re", e.real), ("im", e.imag), ("mag", np.abs(e)), ("phase", np.angle(e))):
                    f[f"{b}/hydro_coeffs/excitation/{prefix}{name}"] = val
            f[f"{b}/properties/name"] = body_name
            f[f"{b}/properties/body_number"] = 1
            f[f"{b}/properties/cg"] = np.asarray(cg, float)
            f[f"{b}/properties/cb"] = np.asarray(cb if cb is not None else cg, float)
            f[f"{b}/properties/disp_vol"] = float(volume if volume is not None else self.mesh.get("volume", 0.0))
            f[f"{b}/properties/dof"] = 6
            sp = "simulation_parameters"
            f[f"{sp}/w"] = self.omega
            f[f"{sp}/T"] = 2 * np.pi / self.omega
            f[f"{sp}/wave_dir"] = np.degrees(self.headings)
            f[f"{sp}/water_depth"] = "infinite" if not math.isfinite(self.depth) else float(self.depth)
            f[f"{sp}/rho"] = self.rho
            f[f"{sp}/g"] = self.g
            f[f"{sp}/scaled"] = 0
            f["bem_data/code"] = "wectool"
        return path


def _array(name: str, value, dtype, shape, nan_ok: bool = False) -> np.ndarray:
    """``value`` as an array of ``dtype`` reshaped to ``shape`` (None: as it is), every entry
    finite (NaN allowed with ``nan_ok``: an unknown value); else SceneError naming the field."""
    try:
        a = np.asarray(value, dtype=dtype)
        a = a if shape is None else a.reshape(shape)
    except (TypeError, ValueError) as exc:
        want = "" if shape is None else f" of shape {shape}"
        raise SceneError(f"hydro.{name}", f"cannot be read as a {np.dtype(dtype).name} array{want} ({exc})") from None
    bad = np.isinf(a) if nan_ok else ~np.isfinite(a)
    if np.any(bad):
        where = np.argwhere(bad)[0].tolist() if a.ndim else []
        raise SceneError(f"hydro.{name}", f"contains non-finite values ({np.count_nonzero(bad)} of {a.size}, "
                         f"the first at index {where}: {a[tuple(where)].item()!r})")
    return a


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)
