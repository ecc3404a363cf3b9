"""Scene files (TOML): one scene = device + PTO/force + test + waves + tank + method.

A scene says only what it needs; every field is validated on load and a bad one raises
:class:`~wectool.domain.errors.SceneError` naming the file, the field, the value and what is
allowed. Sections and keys (defaults in brackets)::

    [scene]  name, test = free_decay | forced_radiation | fixed_body_waves |
             moving_body_waves | tank, method = bem | frequency | cummins | sph, description
    [device] preset = "wavebot" (with optional freeboard) | profile = [[r, z], ...] |
             mesh = "file.stl|obj|gdf|..." (relative to the scene file);
             mass [preset's], dofs [["heave"]], center_of_gravity, inertia, name
    [pto]    law = "pi", k_pto [N/m], b_pto [N s/m], max_force [none]
    [force]  signal = monochromatic (amplitude [N], frequency [Hz], phase [rad]) |
             multisine (f_min, f_max [Hz], period [s], rms [N], seed [0], slope [-0.5]) |
             file (file = "force.csv"); ramp_time [0], max_force [none]
    [waves]  type = regular (height [m], period [s], phase [0]) |
             irregular (hs, tp, gamma [3.3], seed [0], spectrum = jonswap | pm)
    [tank]   depth [m] or "inf" [inf]
    [bem]    f_min [0.2], f_max [1.2] Hz, n_freq [51], panel_size [0.05 m], lid [true] |
             file = "coefficients" (relative to the scene file: Capytaine .nc, wectool .h5,
             WAMIT .1/.3/.hst, NEMOH folder; the band is the file's, no other key)
    [run]    duration [s], dt [0.01 s], ramp_time [0 s], initial_heave [0 m], output [runs/NAME]
    [sph]    free-form; validated by the SPH tank builder (wectool.tanks.options; a
             test = "tank" scene describes its own tank in [sph.tank], [sph.beach],
             [[sph.damping]], [sph.wavemaker], [[sph.body]], [[sph.gauge]]:
             wectool.tanks.spec)

A ``test = "tank"`` scene is a user's SPH experiment (method "sph" only): its still-water
depth is ``sph.tank.depth`` (no [tank] section), its bodies and their PTOs are
``[[sph.body]]`` entries (no [pto] or [force]; [device] only for a body of shape
"device"), and its [waves] are made by ``[sph.wavemaker]``.
    [study]  free-form; validated by the design study (wectool.runners.study)
    [correction] free-form; validated by ``wectool correct`` (wectool.runners.correct)
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wectool.domain.control import PIController
from wectool.domain.device import DOF_NAMES, Device, wavebot
from wectool.domain.errors import SceneError, check_range
from wectool.domain.hull import AxisymmetricHull
from wectool.domain.hydro import HydroData
from wectool.domain.signals import MonochromaticForce, MultisineForce, TabulatedForce
from wectool.domain.waves import IrregularWave, RegularWave

TESTS = ("free_decay", "forced_radiation", "fixed_body_waves", "moving_body_waves", "tank")
METHODS = ("bem", "frequency", "cummins", "sph")
SECTIONS = ("scene", "device", "pto", "force", "waves", "tank", "bem", "run", "sph", "study", "correction")


@dataclass(frozen=True)
class BemSettings:
    """Frequency range [Hz] and mesh settings for the BEM."""

    f_min: float = 0.2
    f_max: float = 1.2
    n_freq: int = 51
    panel_size: float = 0.05
    lid: bool = True
    file: Path | None = None

    @property
    def omega(self) -> np.ndarray:
        return 2 * np.pi * np.linspace(self.f_min, self.f_max, self.n_freq)

    def mesh_options(self, hull) -> dict:
        """The panel-mesh options for ``hull``: ``panel_size`` sizes the meridian panels of an
        axisymmetric hull; a mesh hull's panels are its own triangles."""
        if isinstance(hull, AxisymmetricHull):
            return {"panel_size": self.panel_size, "lid": self.lid}
        return {"lid": self.lid}

    def mesh_label(self, hull) -> str:
        """How ``hull`` is panelled (or where the coefficients come from), for logs."""
        if self.file is not None:
            return f"coefficients from {self.file}"
        opts = self.mesh_options(hull)
        return f"panel size {opts['panel_size']:g} m" if "panel_size" in opts else "panels: the mesh's triangles"


@dataclass(frozen=True)
class RunSettings:
    """Time-domain run settings [s, m]."""

    duration: float = 30.0
    dt: float = 0.01
    ramp_time: float = 0.0
    initial_heave: float = 0.0
    output: Path = Path("runs")


@dataclass(frozen=True)
class Scene:
    name: str
    path: Path | None
    test: str
    method: str
    device: Device | None  # None: a test = "tank" scene without [device]
    pto: PIController | None
    force: object | None
    waves: RegularWave | IrregularWave | None
    depth: float
    bem: BemSettings
    run: RunSettings
    sph: dict = field(default_factory=dict)
    raw: dict = field(default_factory=dict)
    description: str = ""
    base: Path = Path(".")  # the folder relative paths in the scene resolve against


def check_table(name: str, data, allowed) -> dict:
    """``data`` as the TOML table ``[name]``: a table with only the ``allowed`` keys."""
    if not isinstance(data, dict):
        raise SceneError(f"[{name}]", f"must be a table, got {type(data).__name__}")
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise SceneError(f"{name}.{unknown[0]}", f"unknown key; allowed keys are {', '.join(allowed)}")
    return data


class Table:
    """Typed, checked access to one TOML table; reports unknown keys."""

    def __init__(self, name: str, data, allowed: tuple):
        self.name, self.data = name, check_table(name, data, allowed)

    def has(self, key):
        return key in self.data

    def num(self, key, default=None, low=None, high=None, low_open=False):
        if key not in self.data:
            return default
        return check_range(f"{self.name}.{key}", self.data[key], low, high, low_open=low_open)

    def required(self, key, low=None, high=None, low_open=False):
        if key not in self.data:
            raise SceneError(f"{self.name}.{key}", "is required")
        return self.num(key, None, low, high, low_open)

    def integer(self, key, default, low=None, high=None):
        v = self.data.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise SceneError(f"{self.name}.{key}", f"expected an integer, got {v!r}")
        check_range(f"{self.name}.{key}", v, low, high)
        return v

    def choice(self, key, choices, default=None):
        v = self.data.get(key, default)
        if v is None:
            raise SceneError(f"{self.name}.{key}", f"is required; one of {', '.join(choices)}")
        if v not in choices:
            raise SceneError(f"{self.name}.{key}", f"{v!r} is not allowed; one of {', '.join(choices)}")
        return v

    def text(self, key, default=""):
        v = self.data.get(key, default)
        if not isinstance(v, str):
            raise SceneError(f"{self.name}.{key}", f"expected a string, got {v!r}")
        return v

    def flag(self, key, default):
        v = self.data.get(key, default)
        if not isinstance(v, bool):
            raise SceneError(f"{self.name}.{key}", f"expected true or false, got {v!r}")
        return v

    def vector(self, key, n, default=None):
        v = self.data.get(key, default)
        if v is None:
            return None
        arr = numeric_array(f"{self.name}.{key}", v)
        if arr.ndim != 1 or len(arr) != n:
            raise SceneError(f"{self.name}.{key}", f"expected {n} numbers, got {v!r}")
        return arr


def numeric_array(field_name, value):
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SceneError(field_name, f"expected numbers, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise SceneError(field_name, "contains non-finite values")
    return arr


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file; errors name the file and the field."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(str(path), "scene file not found")
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(str(path), f"is not valid TOML ({exc})") from None
    except UnicodeDecodeError:
        raise SceneError(str(path), "is not a UTF-8 text file") from None
    try:
        return scene_from_dict(raw, base=path.parent, path=path)
    except SceneError as exc:  # MeshError keeps its class
        raise type(exc)(f"{path}: {exc.field}", exc.problem) from None


def scene_from_dict(raw: dict, base: Path = Path("."), path: Path | None = None) -> Scene:
    """Build a Scene from a parsed TOML dict (paths resolved relative to ``base``)."""
    unknown = sorted(set(raw) - set(SECTIONS))
    if unknown:
        raise SceneError(f"[{unknown[0]}]", f"unknown section; allowed sections are {', '.join(SECTIONS)}")
    s = Table("scene", raw.get("scene", {}), ("name", "test", "method", "description"))
    name = s.text("name", path.stem if path else "scene") or "scene"
    test = s.choice("test", TESTS)
    method = s.choice("method", METHODS)
    if test == "tank":
        for section in ("tank", "pto", "force"):
            if section in raw:
                raise SceneError(f"[{section}]", "does not go with test = 'tank': its depth is sph.tank.depth, its "
                                 "bodies' PTOs are in their [[sph.body]] entries")
    device = None if test == "tank" and "device" not in raw else _device(Table("device", raw.get("device", {"preset": "wavebot"}),
                            ("preset", "freeboard", "profile", "mesh", "mass", "dofs", "center_of_gravity", "inertia", "name")), base)
    pto = _pto(Table("pto", raw["pto"], ("law", "k_pto", "b_pto", "max_force"))) if "pto" in raw else None
    force = force_signal(Table("force", raw["force"], FORCE_KEYS), base) if "force" in raw else None
    depth = _tank_depth(raw.get("sph")) if test == "tank" else _depth(Table("tank", raw.get("tank", {}), ("depth",)))
    waves = _waves(Table("waves", raw["waves"], ("type", "height", "period", "phase", "hs", "tp", "gamma", "seed", "spectrum")), depth) if "waves" in raw else None
    b = Table("bem", raw.get("bem", {}), ("f_min", "f_max", "n_freq", "panel_size", "lid", "file"))
    bem = _bem_file(b, base, device, depth) if b.has("file") else BemSettings(f_min=b.num("f_min", 0.2, 0.0, 20.0, low_open=True), f_max=b.num("f_max", 1.2, 0.0, 20.0, low_open=True),
                      n_freq=b.integer("n_freq", 51, 1, 10000), panel_size=b.num("panel_size", 0.05, 1e-4, 10.0),
                      lid=b.flag("lid", True))
    if b.has("panel_size") and not isinstance(device.hull, AxisymmetricHull):
        raise SceneError("bem.panel_size", "applies to axisymmetric hulls only: a mesh hull's BEM panels are "
                         "its own triangles (refine the mesh file instead)")
    if bem.f_max < bem.f_min or (bem.n_freq > 1 and bem.f_max == bem.f_min):
        raise SceneError("bem.f_max", f"{bem.f_max:g} Hz must exceed bem.f_min = {bem.f_min:g} Hz")
    r = Table("run", raw.get("run", {}), ("duration", "dt", "ramp_time", "initial_heave", "output"))
    run = RunSettings(duration=r.num("duration", 30.0, 0.0, 1e7, low_open=True), dt=r.num("dt", 0.01, 0.0, 1.0, low_open=True),
                      ramp_time=r.num("ramp_time", 0.0, 0.0), initial_heave=r.num("initial_heave", 0.0, -5.0, 5.0),
                      output=(base / r.text("output", f"runs/{name}")))
    if run.dt > run.duration:
        raise SceneError("run.dt", f"{run.dt:g} s is longer than run.duration = {run.duration:g} s")
    sph = raw.get("sph", {})
    if not isinstance(sph, dict):
        raise SceneError("[sph]", "must be a table")
    scene = Scene(name=name, path=path, test=test, method=method, device=device, pto=pto, force=force, waves=waves,
                  depth=depth, bem=bem, run=run, sph=sph, raw=raw, description=s.text("description"), base=base)
    _check_consistency(scene)
    return scene


def _bem_file(b: Table, base: Path, device: Device, depth: float) -> BemSettings:
    """[bem] file: a user's coefficients, read and checked now (finite, the device's DOFs,
    the scene's rho, g and depth); the band is the file's."""
    others = [k for k in ("f_min", "f_max", "n_freq", "panel_size", "lid") if b.has(k)]
    if others:
        raise SceneError(f"bem.{others[0]}", "does not go with bem.file: the coefficients and their band are the file's")
    path = base / b.text("file")
    if not b.text("file"):
        raise SceneError("bem.file", "is empty; give the path of a coefficient file (relative to the scene)")
    try:
        hd = HydroData.read(path, rho=device.rho, g=device.g, depth=depth)
    except SceneError as exc:
        raise SceneError("bem.file", f"{exc.field}: {exc.problem}") from None
    except OSError as exc:
        raise SceneError("bem.file", f"{path} cannot be read ({exc.strerror or exc})") from None
    missing = [d for d in device.dofs if d not in hd.dofs]
    if missing:
        raise SceneError("bem.file", f"{path} has DOFs {list(hd.dofs)}; the device needs {missing}")
    f = hd.omega / (2 * np.pi)
    return BemSettings(f_min=float(f[0]), f_max=float(f[-1]), n_freq=len(f), file=path)


def _device(d: Table, base: Path) -> Device:
    sources = [k for k in ("preset", "profile", "mesh") if d.has(k)]
    if len(sources) != 1:
        raise SceneError("device", f"give exactly one of preset, profile or mesh (got {sources or 'none'})")
    kind = sources[0]
    dofs = d.data.get("dofs", ["heave"])
    if not isinstance(dofs, list) or not all(isinstance(x, str) for x in dofs):
        raise SceneError("device.dofs", f"expected a list of names from {list(DOF_NAMES)}, got {dofs!r}")
    if kind == "preset":
        d.choice("preset", ("wavebot",))
        base_dev = wavebot(freeboard=d.num("freeboard", 0.2, 0.0, 10.0, low_open=True))
        hull, mass = base_dev.hull, d.num("mass", base_dev.mass, 0.0, low_open=True)
    else:
        if d.has("freeboard"):
            raise SceneError("device.freeboard", "applies to a preset only; a profile or mesh carries its own freeboard")
        if kind == "profile":
            hull = AxisymmetricHull(numeric_array("device.profile", d.data["profile"]), name=d.text("name", "profile hull"))
        else:
            from wectool.domain.meshfiles import read_mesh

            hull = read_mesh(base / d.text("mesh"))
        mass = d.required("mass", 0.0, low_open=True)
    inertia = d.data.get("inertia")
    return Device(hull, mass=mass, dofs=tuple(dofs),
                  center_of_gravity=d.vector("center_of_gravity", 3, [0.0, 0.0, 0.0]),
                  inertia=None if inertia is None else numeric_array("device.inertia", inertia),
                  name=d.text("name", getattr(hull, "name", "device")))


def _pto(p: Table) -> PIController:
    p.choice("law", ("pi",), "pi")
    max_force = p.num("max_force", None, 0.0, low_open=True)
    return PIController(k_pto=p.required("k_pto", -1e9, 1e9), b_pto=p.required("b_pto", -1e9, 1e9), max_force=max_force)


FORCE_KEYS = ("signal", "amplitude", "frequency", "phase", "f_min", "f_max", "period", "rms", "seed", "slope", "file",
              "ramp_time", "max_force")


def force_signal(f: Table, base: Path):
    """A prescribed force signal from a table of FORCE_KEYS (the [force] keys above)."""
    signal = f.choice("signal", ("monochromatic", "multisine", "file"))
    common = {"max_force": f.num("max_force", None, 0.0, low_open=True)}
    ramp = f.num("ramp_time", 0.0, 0.0, 1e6)
    if signal == "monochromatic":
        return MonochromaticForce(amplitude=f.required("amplitude", 0.0, 1e9), frequency=f.required("frequency", 0.0, 50.0, low_open=True),
                                  phase=f.num("phase", 0.0), ramp_time=ramp, **common)
    if signal == "multisine":
        return MultisineForce(f_min=f.required("f_min", 0.0, 50.0, low_open=True), f_max=f.required("f_max", 0.0, 50.0, low_open=True),
                              period=f.required("period", 0.0, 1e6, low_open=True), rms=f.required("rms", 0.0, 1e9),
                              seed=f.integer("seed", 0, 0), slope=f.num("slope", -0.5, -4.0, 4.0), ramp_time=ramp, **common)
    return TabulatedForce.from_csv(base / f.text("file"), **common)


def _depth(t: Table) -> float:
    v = t.data.get("depth", "inf")
    if isinstance(v, str):
        if v.lower() in ("inf", "infinite", "deep"):
            return math.inf
        raise SceneError("tank.depth", f"{v!r} is not allowed; a depth in metres > 0 or \"inf\"")
    return check_range("tank.depth", v, 0.0, 1e5, low_open=True)


def _tank_depth(sph) -> float:
    """The still-water depth [m] of a test = "tank" scene: sph.tank.depth (the rest of
    [sph.tank] is validated by wectool.tanks.spec)."""
    tank = sph.get("tank") if isinstance(sph, dict) else None
    if not isinstance(tank, dict) or "depth" not in tank:
        raise SceneError("sph.tank.depth", "is required for test = 'tank' (the still-water depth [m])")
    return check_range("sph.tank.depth", tank["depth"], 0.0, 1e4, low_open=True)


def _waves(w: Table, depth: float):
    kind = w.choice("type", ("regular", "irregular"))
    if kind == "regular":
        return RegularWave(height=w.required("height", 0.0, 100.0), period=w.required("period", 0.0, 100.0, low_open=True),
                           depth=depth, phase=w.num("phase", 0.0))
    spectrum = w.choice("spectrum", ("jonswap", "pm"), "jonswap")
    gamma = 1.0 if spectrum == "pm" else w.num("gamma", 3.3, 1.0, 10.0)
    return IrregularWave(hs=w.required("hs", 0.0, 100.0), tp=w.required("tp", 0.0, 100.0, low_open=True),
                         gamma=gamma, depth=depth, seed=w.integer("seed", 0, 0))


def _check_consistency(sc: Scene) -> None:
    """Cross-field rules: what each test needs, and geometry against the tank."""
    if sc.test == "tank":
        if sc.method != "sph":
            raise SceneError("scene.method", f"{sc.method!r}; a test = 'tank' scene is an SPH experiment: method = 'sph'")
        return
    if sc.test == "forced_radiation":
        if sc.force is None:
            raise SceneError("force", "a forced_radiation test needs a [force] section")
        if sc.waves is not None:
            raise SceneError("waves", "a forced_radiation test is run in calm water; remove [waves]")
    if sc.test in ("fixed_body_waves", "moving_body_waves") and sc.waves is None:
        raise SceneError("waves", f"a {sc.test} test needs a [waves] section")
    if sc.test == "free_decay":
        if sc.run.initial_heave == 0.0:
            raise SceneError("run.initial_heave", "a free_decay test needs a non-zero initial heave offset [m]")
        if sc.waves is not None or sc.force is not None:
            raise SceneError("scene.test", "a free_decay test has no [waves] and no [force]")
    if sc.test == "fixed_body_waves" and sc.pto is not None:
        raise SceneError("pto", "a fixed body has no PTO; remove [pto] or use moving_body_waves")
    if sc.depth <= sc.device.hull.draft:
        raise SceneError("tank.depth", f"{sc.depth:g} m must exceed the hull draft {sc.device.hull.draft:g} m")
    hs = sc.device.hydrostatics()
    if hs.volume <= 0 or hs.waterplane_area <= 0:
        raise SceneError("device", "the hull must cross the waterline z = 0 with a submerged part")
