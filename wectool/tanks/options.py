"""The [sph] table of a scene: presets, validation and the resolved options of its SPH run.

Keys: preset ("quick" | "paper"), mode ("auto" | "axisymmetric" | "3d"), dp [m], duration
[s] (overrides run.duration), settle [s] of relaxation at rest before t = 0 (default 1),
trim (default true: a float free in heave is ballasted to its design draft from its load at
rest), coefsound, coefh, alpha, visco_bound (alpha's factor between fluid and walls, 0 for
free slip), shifting (coefficient A, 0 for none), cfl, every [s] (output interval), threads
(numba threads; default $WECTOOL_THREADS, else the CPUs the process may use, see
wectool.sph.threads), checkpoint_every [s simulated], checkpoint_wall [s wall] (default 600),
allow_large (default false), backend ("cpu" | "cuda": where the pair loops run, see
wectool.sph.gpu; "auto" mode is 3D on "cuda"). A preset fills what the table leaves out; it depends on the
mode (3D quick: dp 0.10 m, coefsound 6, coefh 1.0, at most 10 s, 12 s in waves; axisymmetric
quick: dp 0.04 m, 0.05 m for runs over 30 s, coefsound 10, coefh 1.5, shifting 2, visco_bound
0; paper: dp 0.02 m in 3D, 0.03 m axisymmetric). dp must resolve the float (radius >= 2 dp,
draft >= dp) and, in waves, the wavelength (>= 10 dp). An axisymmetric run rounds dp so the
hull's waterline radius is a whole number of cells (:func:`wectool.sph.axisymmetric.waterline_dp`).

A test = "tank" scene (a user's tank, :mod:`wectool.tanks.spec`) has no preset or mode: dp is
required, the numerics default to :class:`~wectool.sph.settings.Settings`' (coefsound 10,
coefh 1.2, ...), duration to run.duration, settle to 0 and trim to false (the bodies float at
their own buoyancy); its sub-tables tank, beach, damping, wavemaker, body and gauge are
validated into ``SphOptions.tank``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wectool.domain.errors import SceneError, check_range
from wectool.sph.settings import BACKENDS, Settings
from wectool.sph.threads import parse
from wectool.tanks.spec import SUBTABLES, tank_spec

# quick: coarse (at most 10 s simulated in 3D, 12 s in waves: the float's comparison window
# opens after ~7 s, when the wave front has arrived); paper: the study's dp. 3D quick uses
# coefsound 6 (with coefsound 3 the water is compressed 8.5 % at the floor of the 2 m wave
# tank and its bottom rows sink into the floor) and h/dp = 1.73 (coefh 1.0, half the cost
# of a step at coefh 1.2).
PRESETS = {
    "quick": {"dp": 0.10, "coefsound": 6.0, "coefh": 1.0, "max_duration": 10.0},
    "paper": {"dp": 0.02, "coefsound": 10.0, "max_duration": math.inf},
}


# axisymmetric (docs/axisymmetric.md): h/dp = 2.12 (coefh 1.5); at DualSPHysics' 2D 1.41
# the particle lattice is stiff below dp (the float pushed down dp/2 slowly feels 13 % more
# than rho*g*A_wp*dz; tests/test_sph_axisymmetric.py). The price is a slow upward drift of
# a free float (1.2 mm by 23 s of Case130 at 100 N). Runs longer than 30 s (Case063's 100 s
# multisine) take dp 0.05 m. Particle shifting (A = 2, DualSPHysics' coefficient) keeps
# unequal rings near the axis from pressing fluid through the walls. Walls free-slip (visco_bound 0, see physics):
# the artificial viscosity's Stokes layer on the hull damps a small-amplitude float (Case130
# scaled to 100 N: 13.5 mm of heave with it, 14.0 mm free slip, 14.4 mm linear).
AXISYMMETRIC_PRESETS = {
    "quick": {"dp": 0.04, "coefsound": 10.0, "coefh": 1.5, "max_duration": math.inf,
              "long_run": 30.0, "long_run_dp": 0.05, "shifting": 2.0, "visco_bound": 0.0},
    "paper": {"dp": 0.03, "coefsound": 10.0, "coefh": 1.5, "max_duration": math.inf,  # the study's cheapest radiation dp
              "shifting": 2.0, "visco_bound": 0.0},
}


SETTLE = 1.0  # [s] of relaxation at rest before t = 0 (Simulation.settle)


MODES = ("auto", "axisymmetric", "3d")


KEYS = ("preset", "mode", "dp", "duration", "settle", "trim", "coefsound", "coefh", "alpha", "visco_bound", "shifting",
        "cfl", "every",
        "threads", "checkpoint_every", "checkpoint_wall", "allow_large", "backend")


@dataclass(frozen=True)
class SphOptions:
    """The validated [sph] table."""

    preset: str
    axisymmetric: bool
    dp: float
    duration: float
    settle: float
    coefsound: float
    coefh: float
    alpha: float
    visco_bound: float
    shifting: float
    cfl: float
    every: float
    threads: int | None
    checkpoint_every: float | None = None
    checkpoint_wall: float | None = 600.0
    allow_large: bool = False
    trim: bool = True
    dim: int = 3
    tank: object = None  # the TankSpec of a test = "tank" scene
    backend: str = "cpu"

    def settings(self, depth: float) -> Settings:
        return Settings(dim=2 if self.axisymmetric else self.dim, dp=self.dp, coefsound=self.coefsound,
                        coefh=self.coefh, alpha=self.alpha, visco_bound=self.visco_bound, shifting=self.shifting, cfl=self.cfl, h_water=depth,
                        axisymmetric=self.axisymmetric, threads=self.threads, backend=self.backend)


def axisymmetric_mode(scene, mode: str) -> bool:
    """Whether the scene runs in the axisymmetric (r-z) mode: ``auto`` picks it whenever
    the scene is axisymmetric (hull of revolution, heave only, calm water); asking for
    ``axisymmetric`` when it is not is an error that says why."""
    if mode == "3d":
        return False
    reason = why_not(scene)
    if mode == "axisymmetric" and reason is not None:
        raise SceneError("sph.mode", f"'axisymmetric' is not possible: {reason}; use mode = 'auto' or '3d'")
    return reason is None


def options(scene) -> SphOptions:
    """Validate ``scene.sph`` (unknown keys, ranges) and fill it from its preset."""
    from wectool.scene import check_table

    if scene.test == "tank":
        return tank_options(scene)
    inside = [k for k in SUBTABLES if isinstance(scene.sph, dict) and k in scene.sph]
    if inside:
        raise SceneError(f"sph.{inside[0]}", "describes a user's own tank: only in a test = 'tank' scene")
    raw = dict(check_table("sph", scene.sph, KEYS))
    preset = raw.get("preset", "quick")
    if preset not in PRESETS:
        raise SceneError("sph.preset", f"{preset!r} is not allowed; one of {', '.join(PRESETS)}")
    mode = raw.get("mode", "auto")
    if mode not in MODES:
        raise SceneError("sph.mode", f"{mode!r} is not allowed; one of {', '.join(MODES)}")
    if backend(raw) == "cuda" and mode == "axisymmetric":
        raise SceneError("sph.mode", "'axisymmetric' is not on the CUDA backend; use mode = 'auto' or '3d', or "
                         "backend = 'cpu'")
    axi = backend(raw) == "cpu" and axisymmetric_mode(scene, mode)  # (auto: the 3D mode on the CUDA backend)
    base = (AXISYMMETRIC_PRESETS if axi else PRESETS)[preset]
    longest = base["max_duration"] * (1.2 if scene.waves is not None else 1.0)  # waves must arrive
    duration = raw.get("duration", min(scene.run.duration, longest))
    duration = check_range("sph.duration", duration, 0.0, 1e5, low_open=True)
    dp_default = base["long_run_dp"] if duration > base.get("long_run", math.inf) else base["dp"]
    dp = check_range("sph.dp", raw.get("dp", dp_default), 0.002, 0.5)
    trim = raw.get("trim", True)
    if not isinstance(trim, bool):
        raise SceneError("sph.trim", f"{trim!r}; expected true or false")
    check_resolution(scene, dp)
    if axi:  # the hull's waterline on a cell face (see axisymmetric)
        from wectool.sph.axisymmetric import waterline_dp

        dp = waterline_dp(scene.device.hull, dp)
    return SphOptions(preset=preset, axisymmetric=axi, dp=dp, duration=duration, trim=trim,
                      **numerics(raw, base, SETTLE), **common(raw))


def numerics(raw: dict, base: dict, settle: float) -> dict:
    """settle and the solver coefficients of [sph] (``base``: the preset's defaults,
    else Settings')."""
    defaults = Settings()
    return {
        "settle": check_range("sph.settle", raw.get("settle", settle), 0.0, 100.0),
        "coefsound": check_range("sph.coefsound", raw.get("coefsound", base.get("coefsound", defaults.coefsound)),
                                 1.0, 100.0),
        "coefh": check_range("sph.coefh", raw.get("coefh", base.get("coefh", defaults.coefh)), 0.5, 3.0),
        "alpha": check_range("sph.alpha", raw.get("alpha", defaults.alpha), 0.0, 1.0),
        "visco_bound": check_range("sph.visco_bound",
                                   raw.get("visco_bound", base.get("visco_bound", defaults.visco_bound)), 0.0, 10.0),
        "shifting": check_range("sph.shifting", raw.get("shifting", base.get("shifting", defaults.shifting)),
                                0.0, 10.0),
        "cfl": check_range("sph.cfl", raw.get("cfl", defaults.cfl), 0.0, 1.0, low_open=True)}


def backend(raw: dict) -> str:
    """[sph] backend, checked against :data:`~wectool.sph.settings.BACKENDS`."""
    value = raw.get("backend", "cpu")
    if value not in BACKENDS:
        raise SceneError("sph.backend", f"{value!r} is not allowed; one of {', '.join(BACKENDS)}")
    return value


def common(raw: dict) -> dict:
    """Output interval, threads, checkpoints, allow_large and backend of [sph]."""
    allow_large = raw.get("allow_large", False)
    if not isinstance(allow_large, bool):
        raise SceneError("sph.allow_large", f"{allow_large!r}; expected true or false")
    intervals = {k: None if raw.get(k, d) is None else check_range(f"sph.{k}", raw.get(k, d), 0.0, None, low_open=True)
                 for k, d in (("checkpoint_every", None), ("checkpoint_wall", 600.0))}
    return {"every": check_range("sph.every", raw.get("every", 0.02), 0.0, 10.0, low_open=True),
            "threads": None if raw.get("threads") is None else parse(raw["threads"], "sph.threads"),
            "allow_large": allow_large, "backend": backend(raw), **intervals}


TANK_KEYS = tuple(k for k in KEYS if k not in ("preset", "mode"))


def tank_options(scene) -> SphOptions:
    """The [sph] table of a test = "tank" scene (see the module doc)."""
    from wectool.scene import check_table

    sph = scene.sph if isinstance(scene.sph, dict) else {}
    for key in ("preset", "mode"):
        if key in sph:
            raise SceneError(f"sph.{key}", "does not apply to test = 'tank' (give dp and, where needed, the solver "
                             "coefficients; the rest are the SPH defaults)")
    raw = dict(check_table("sph", sph, TANK_KEYS + SUBTABLES))
    if "dp" not in raw:
        raise SceneError("sph.dp", "is required for test = 'tank' (the particle spacing [m])")
    dp = check_range("sph.dp", raw["dp"], 0.002, 0.5)
    trim = raw.get("trim", False)
    if not isinstance(trim, bool):
        raise SceneError("sph.trim", f"{trim!r}; expected true or false")
    spec = tank_spec(scene)
    if scene.waves is not None:
        check_wave_resolution(scene, dp)
    return SphOptions(preset="tank", axisymmetric=spec.axisymmetric, dp=dp, trim=trim, dim=spec.dim, tank=spec,
                      duration=check_range("sph.duration", raw.get("duration", scene.run.duration), 0.0, 1e5,
                                           low_open=True),
                      **numerics(raw, {}, 0.0), **common(raw))


def check_resolution(scene, dp: float) -> None:
    """dp against the float (radius >= 2 dp, draft >= dp) and, in waves,
    :func:`check_wave_resolution`."""
    hull = scene.device.hull
    if hull.max_radius < 2 * dp or hull.draft < dp:
        raise SceneError("sph.dp", f"{dp:g} m does not resolve the float (radius {hull.max_radius:g} m, "
                         f"draft {hull.draft:g} m); allowed dp <= {min(hull.max_radius / 2, hull.draft):.3g} m")
    if scene.waves is not None:
        check_wave_resolution(scene, dp)


def check_wave_resolution(scene, dp: float) -> None:
    """dp against the scene's wavelength (>= 10 dp) and height (a warning below 2 dp)."""
    length = design_wavelength(scene.waves)
    if length < 10 * dp:
        raise SceneError("sph.dp", f"{dp:g} m leaves {length / dp:.1f} particles per wavelength "
                         f"({length:.3g} m); allowed dp <= {length / 10:.3g} m")
    height = getattr(scene.waves, "height", None) or scene.waves.hs
    if height < 2 * dp:
        print(f"{scene.name}: warning: the wave height {height:g} m spans {height / dp:.2g} particles "
              f"(dp = {dp:g} m); SPH damps such a wave, refine dp to <= {height / 2:.3g} m for its height")


def design_wavelength(wave) -> float:
    """Wavelength [m] of a regular wave, or at the peak period of a sea state."""
    from wectool.domain.waves import wavenumber

    period = getattr(wave, "period", None) or wave.tp
    return 2 * math.pi / float(wavenumber(2 * math.pi / period, wave.depth, wave.g))


def why_not(scene) -> str | None:
    """Why a scene cannot run as an axisymmetric r-z tank (None if it can): the hull must
    be a surface of revolution, the float heave only, the water calm."""
    from wectool.domain.hull import AxisymmetricHull

    if scene.waves is not None or scene.test not in ("forced_radiation", "free_decay"):
        return f"test {scene.test!r} has waves, which are not axisymmetric"
    if not isinstance(scene.device.hull, AxisymmetricHull):
        return "the hull is a mesh, not a surface of revolution (an axisymmetric hull profile)"
    if tuple(scene.device.dofs) != ("heave",):
        return f"the float moves in {list(scene.device.dofs)}; an axisymmetric run is heave only"
    return None
