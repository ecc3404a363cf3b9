"""A scene as an SPH numerical tank: build, run, record, compare with the fast model.

``run_scene(scene)`` picks the cheapest tank that represents the scene (calm-water
radiation tank for forced_radiation and free_decay: axisymmetric r-z when the hull is a
surface of revolution and the float only heaves, else a 3D quarter domain; the wave tank
for the wave tests), prints the particle count and a run-time estimate, runs it with the
scene's force/PTO acting on the float every time step, and writes

    <out>/<name>_sph.h5   time series: /time, /body/body/{heave, heave_velocity, position,
                          velocity, rotation, angular_velocity, fluid_force, fluid_moment,
                          pto_force}, /force/<group>; attributes: dp, c0, particles, steps,
                          wall time, particle-steps/s, d1 against the fast model
    <out>/<name>_sph.png  heave, velocity and forces against the Cummins prediction for the
                          same scene (BEM coefficients), with Willmott's d1.

While it runs the series goes to ``<name>_sph.partial.h5`` (flushed at every row) and
the full state to ``<name>_sph.checkpoint.h5`` (:mod:`checkpoint`) every
``checkpoint_wall`` seconds of wall time and ``checkpoint_every`` seconds of simulated
time, and on SIGINT/SIGTERM; ``run_scene(..., resume=True)`` continues from the
checkpoint (the series file is cut back to the checkpoint time) and gives the same
series as an uninterrupted run, bit for bit at a fixed thread count. A finished run
moves the series into place and deletes its checkpoint; an unstable one keeps the last
good checkpoint.

Before a run the particle count, the memory it needs (:func:`memory_needed`) and the disk
space of its checkpoints are printed, and a run that would not fit in the available
memory or disk is refused unless ``allow_large`` (or ``force``). dp must resolve the float (radius >= 2 dp, draft >= dp)
and, in waves, the wavelength (>= 10 dp).

The [sph] table of the scene (validated here): preset ("quick" | "paper"), mode ("auto" |
"axisymmetric" | "3d"), dp [m], duration [s] (overrides run.duration), settle [s] of
relaxation at rest before t = 0 (default 1; :meth:`Simulation.settle`), trim (default true:
a float free in heave that starts at its design draft is ballasted to it from the load
measured at rest in the settling, :meth:`RigidBody.trim_to`), coefsound, coefh, alpha,
visco_bound (alpha's factor between fluid and walls, 0 for free slip), shifting (the
particle shifting coefficient A of :mod:`shifting`, 0 for none), cfl, every [s] (output
interval), threads (numba threads), checkpoint_every [s simulated] (default: none),
checkpoint_wall [s wall] (default 600), allow_large (default false). A preset fills what the
table leaves out; it depends on the mode (3D quick: dp 0.10 m, coefsound 6, coefh 1.0, at
most 10 s, 12 s in waves, no shifting; axisymmetric quick: dp 0.04 m (0.05 m for runs over
30 s), coefsound 10, coefh 1.5, shifting 2, visco_bound 0, the whole duration; paper: dp
0.02 m in 3D, 0.03 m axisymmetric). An axisymmetric run rounds dp so the hull's waterline
radius is a whole number of cells (:func:`~wectool.sph.axisymmetric.waterline_dp`; 0.05 ->
0.0489 m).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..atomicio import atomic_path, move_into_place, remove_stale
from ..errors import InstabilityError, SceneError, check_range
from .output import KINDS, SeriesWriter, sample
from .settings import Settings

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
        "threads", "checkpoint_every", "checkpoint_wall", "allow_large")
# Memory of a run: the process (Python, numpy, numba and the loaded kernels: ~180 MB peak
# RSS) plus ~1450 B per particle, the slope of peak RSS between the radiation tank at dp =
# 0.1 and 0.06 m (`python benchmarks/sph_memory.py` prints both), rounded up for the copy
# a checkpoint restore reads.
BASE_MEMORY, BYTES_PER_PARTICLE = 200e6, 1800.0
# A checkpoint file: ~290 B per particle (radiation tank, dp = 0.1 m, 27k particles,
# 8.0 MB); while one is written the previous one still exists.
CHECKPOINT_BYTES_PER_PARTICLE = 350.0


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

    def settings(self, depth: float) -> Settings:
        return Settings(dim=2 if self.axisymmetric else 3, dp=self.dp, coefsound=self.coefsound,
                        coefh=self.coefh, alpha=self.alpha, visco_bound=self.visco_bound, shifting=self.shifting, cfl=self.cfl, h_water=depth,
                        axisymmetric=self.axisymmetric)


def axisymmetric_mode(scene, mode: str) -> bool:
    """Whether the scene runs in the axisymmetric (r-z) mode: ``auto`` picks it whenever
    the scene is axisymmetric (hull of revolution, heave only, calm water); asking for
    ``axisymmetric`` when it is not is an error that says why."""
    from .axisymmetric import why_not

    if mode == "3d":
        return False
    reason = why_not(scene)
    if mode == "axisymmetric" and reason is not None:
        raise SceneError("sph.mode", f"'axisymmetric' is not possible: {reason}; use mode = 'auto' or '3d'")
    return reason is None


def options(scene) -> SphOptions:
    """Validate ``scene.sph`` (unknown keys, ranges) and fill it from its preset."""
    from ..scene import check_table

    raw = dict(check_table("sph", scene.sph, KEYS))
    preset = raw.get("preset", "quick")
    if preset not in PRESETS:
        raise SceneError("sph.preset", f"{preset!r} is not allowed; one of {', '.join(PRESETS)}")
    mode = raw.get("mode", "auto")
    if mode not in MODES:
        raise SceneError("sph.mode", f"{mode!r} is not allowed; one of {', '.join(MODES)}")
    axi = axisymmetric_mode(scene, mode)
    base = (AXISYMMETRIC_PRESETS if axi else PRESETS)[preset]
    longest = base["max_duration"] * (1.2 if scene.waves is not None else 1.0)  # waves must arrive
    duration = raw.get("duration", min(scene.run.duration, longest))
    duration = check_range("sph.duration", duration, 0.0, 1e5, low_open=True)
    dp_default = base["long_run_dp"] if duration > base.get("long_run", math.inf) else base["dp"]
    dp = check_range("sph.dp", raw.get("dp", dp_default), 0.002, 0.5)
    threads = raw.get("threads")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise SceneError("sph.threads", f"{threads!r}; expected an integer >= 1")
    allow_large, trim = raw.get("allow_large", False), raw.get("trim", True)
    for key, value in (("allow_large", allow_large), ("trim", trim)):
        if not isinstance(value, bool):
            raise SceneError(f"sph.{key}", f"{value!r}; expected true or false")
    intervals = {k: None if raw.get(k, d) is None else check_range(f"sph.{k}", raw.get(k, d), 0.0, None, low_open=True)
                 for k, d in (("checkpoint_every", None), ("checkpoint_wall", 600.0))}
    check_resolution(scene, dp)
    if axi:  # the hull's waterline on a cell face (see axisymmetric)
        from .axisymmetric import waterline_dp

        dp = waterline_dp(scene.device.hull, dp)
    defaults = Settings()
    return SphOptions(
        preset=preset, axisymmetric=axi, dp=dp, duration=duration,
        settle=check_range("sph.settle", raw.get("settle", SETTLE), 0.0, 100.0),
        coefsound=check_range("sph.coefsound", raw.get("coefsound", base["coefsound"]), 1.0, 100.0),
        coefh=check_range("sph.coefh", raw.get("coefh", base.get("coefh", defaults.coefh)), 0.5, 3.0),
        alpha=check_range("sph.alpha", raw.get("alpha", defaults.alpha), 0.0, 1.0),
        visco_bound=check_range("sph.visco_bound", raw.get("visco_bound", base.get("visco_bound", defaults.visco_bound)),
                                0.0, 10.0),
        shifting=check_range("sph.shifting", raw.get("shifting", base.get("shifting", defaults.shifting)), 0.0, 10.0),
        cfl=check_range("sph.cfl", raw.get("cfl", defaults.cfl), 0.0, 1.0, low_open=True),
        every=check_range("sph.every", raw.get("every", 0.02), 0.0, 10.0, low_open=True),
        threads=threads, allow_large=allow_large, trim=trim, **intervals)


def check_resolution(scene, dp: float) -> None:
    """dp against the float (radius >= 2 dp, draft >= dp) and, in waves, the wavelength
    (>= 10 dp; a warning below 2 particles per wave height)."""
    hull = scene.device.hull
    if hull.max_radius < 2 * dp or hull.draft < dp:
        raise SceneError("sph.dp", f"{dp:g} m does not resolve the float (radius {hull.max_radius:g} m, "
                         f"draft {hull.draft:g} m); allowed dp <= {min(hull.max_radius / 2, hull.draft):.3g} m")
    if scene.waves is None:
        return
    length = _wavelength(scene.waves)
    if length < 10 * dp:
        raise SceneError("sph.dp", f"{dp:g} m leaves {length / dp:.1f} particles per wavelength "
                         f"({length:.3g} m); allowed dp <= {length / 10:.3g} m")
    height = getattr(scene.waves, "height", None) or scene.waves.hs
    if height < 2 * dp:
        print(f"{scene.name}: warning: the wave height {height:g} m spans {height / dp:.2g} particles "
              f"(dp = {dp:g} m); SPH damps such a wave, refine dp to <= {height / 2:.3g} m for its height")


def _wavelength(wave) -> float:
    """Wavelength [m] of a regular wave, or at the peak period of a sea state."""
    from ..waves import wavenumber

    period = getattr(wave, "period", None) or wave.tp
    return 2 * math.pi / float(wavenumber(2 * math.pi / period, wave.depth, wave.g))


def available_memory() -> float | None:
    """Memory [B] a new allocation can get without swapping (psutil if installed, else
    MemAvailable of /proc/meminfo); None where unknown, with a warning that the memory
    guard of :func:`check_resources` is then off."""
    try:
        import psutil

        return float(psutil.virtual_memory().available)
    except ImportError:
        pass
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024.0
    except OSError as exc:
        reason = f"/proc/meminfo cannot be read ({exc})"
    else:
        reason = "/proc/meminfo has no MemAvailable line"
    warnings.warn(f"available memory unknown: psutil is not installed and {reason}; the memory guard of SPH "
                  "runs is off (install psutil to turn it on)", stacklevel=2)
    return None


def memory_needed(particles: int) -> float:
    """Estimated peak memory [B] of a run of ``particles`` particles (see BYTES_PER_PARTICLE)."""
    return BASE_MEMORY + BYTES_PER_PARTICLE * particles


def estimated_particles(scene, opts: SphOptions) -> int:
    """Particles of the scene's tank at ``opts.dp`` without generating them: the tank built
    at the coarsest dp the float and the waves allow (:func:`check_resolution`), its fluid
    scaled by r^dim and its boundary (a fixed number of layers on the walls and the hull)
    by r^(dim - 1), r = dp_coarse/dp (measured: the radiation tank 2-7 % low at dp = 0.06-0.15
    m, the wave tank within 1 % at 0.1-0.15 m)."""
    from dataclasses import replace

    hull = scene.device.hull
    coarse = min(hull.max_radius / 2, hull.draft)
    if scene.waves is not None:
        coarse = min(coarse, _wavelength(scene.waves) / 10)
    coarse = max(opts.dp, min(coarse, 0.125 * (1.5 if math.isinf(scene.depth) else scene.depth)))
    try:
        tank = build_tank(scene, replace(opts, dp=coarse))
    except SceneError:  # no valid tank that coarse: count the real one
        tank = build_tank(scene, opts)
        coarse = opts.dp
    nf, nb = tank.particles
    r, dim = coarse / opts.dp, opts.settings(1.0).dim
    return int(round(nf * r**dim + nb * r ** (dim - 1)))


def free_disk(folder) -> float:
    """Free space [B] on the file system that holds ``folder`` (or its nearest existing parent)."""
    import shutil

    folder = Path(folder).absolute()
    while not folder.exists():
        folder = folder.parent
    return float(shutil.disk_usage(folder).free)


def check_resources(scene, opts: SphOptions, particles: int, out, force: bool = False) -> None:
    """Print the particles, the memory and the checkpoint disk space the run needs; refuse
    it (SceneError) when either exceeds what is free, unless sph.allow_large or ``force``."""
    need, avail = memory_needed(particles), available_memory()
    disk, free = 2 * CHECKPOINT_BYTES_PER_PARTICLE * particles, free_disk(out)
    print(f"{scene.name}: about {particles} particles at dp = {opts.dp:g} m, about {need / 1e9:.3g} GB of memory"
          + ("" if avail is None else f" ({avail / 1e9:.3g} GB available)")
          + f", {disk / 1e9:.3g} GB of disk for checkpoints ({free / 1e9:.3g} GB free)", flush=True)
    if opts.allow_large or force:
        return
    if avail is not None and need > avail:
        raise SceneError("sph.dp", f"{opts.dp:g} m gives about {particles} particles needing about {need / 1e9:.3g} GB, "
                         f"more than the {avail / 1e9:.3g} GB available; coarsen dp (memory ~ 1/dp^3) or run "
                         "anyway with sph.allow_large = true or --force")
    if disk > free:
        raise SceneError("--out", f"{out}: the checkpoints of {particles} particles need about {disk / 1e9:.3g} GB, "
                         f"more than the {free / 1e9:.3g} GB free there; free some space, write elsewhere (--out), "
                         "or run anyway with sph.allow_large = true or --force")


def build_tank(scene, opts: SphOptions):
    """The cheapest tank for a scene: the calm radiation tank without waves (axisymmetric
    r-z when the scene allows it, else a 3D quarter domain), the wave tank (half domain)
    with them; the float carries the scene's forces."""
    from .tank import RADIATION_DEPTH, radiation_tank, wave_tank

    forces = tuple(f for f in (scene.force, scene.pto) if f is not None)
    if scene.test in ("forced_radiation", "free_decay"):
        depth = RADIATION_DEPTH if math.isinf(scene.depth) else scene.depth
        return radiation_tank(scene.device, opts.settings(depth), forces=forces,
                              initial_heave=scene.run.initial_heave, depth=depth)
    if math.isinf(scene.depth):
        raise SceneError("tank.depth", "the SPH wave tank needs a finite depth (the study: 2 m)")
    return wave_tank(scene.device, scene.waves, opts.settings(scene.depth), forces=forces,
                     fixed=scene.test == "fixed_body_waves", ramp=scene.run.ramp_time or None)


class Recorder:
    """Runner callback: writes the Simulation's sample and the bodies' records every
    ``every`` seconds to a :class:`SeriesWriter`."""

    def __init__(self, path, sim, bodies, every: float, attrs: dict, resume: dict | None = None):
        widths = {f"force/{k}": 3 for k in sim.group_ids}
        widths.update({f"probe/{pr.name}": KINDS[pr.kind] for pr in sim.probes})
        for b in bodies:
            widths.update(b.widths())
        self.sim, self.bodies, self.every = sim, bodies, every
        if resume is not None:  # a restored run: continue the file after its checkpoint time
            self.writer = SeriesWriter(path, widths, resume_at=sim.t)
            self.next = resume["next"]
            return
        self.writer = SeriesWriter(path, widths, attrs)
        self.next = sim.t
        self(sim)

    def state(self) -> dict:
        """For a checkpoint: the time of the next row."""
        return {"next": self.next}

    def __call__(self, sim) -> None:
        if sim.t < self.next - 1e-12:
            return
        values = {f"force/{k}": v for k, v in sim.forces.items()}
        values.update({f"probe/{k}": v for k, v in sample(sim, sim.probes).items()})
        for b in self.bodies:
            values.update(b.sample(sim))
        self.writer.append(sim.t, values)
        self.next += self.every

    def close(self, attrs: dict | None = None) -> None:
        self.writer.file.attrs.update(attrs or {})
        self.writer.close()


def read_series(path) -> dict:
    """An SPH time-series file as {name: array} (time and the body columns squeezed)."""
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        out["time"] = f["time"][()]
        for k, v in f["body/body"].items():
            out[k] = v[()][:, 0] if v.shape[1] == 1 else v[()]
        out["attrs"] = dict(f.attrs)
    return out


def fast_prediction(scene, t, hydro=None):
    """Cummins heave z(t), v(t) for the same scene on the grid t (BEM coefficients), or
    None when no hydrodynamic coefficients are available (reason printed)."""
    from ..model import scene_hydro
    from ..timedomain import Cummins

    try:
        hydro = hydro if hydro is not None else scene_hydro(scene)
    except SceneError as exc:
        print(f"{scene.name}: no fast-model comparison ({exc})")
        return None
    dt = float(t[1] - t[0])
    solver = Cummins(scene.device, hydro, pto=scene.pto)
    forcing = [f for f in (scene.force, scene.waves) if f is not None]
    ts = solver.run(float(t[-1]), dt, forcing, z0=scene.run.initial_heave, ramp_time=scene.run.ramp_time)
    return ts


def window_start(scene, tank) -> float:
    """Start [s] of the comparison window: 0 in calm water; in waves, after the ramp and the
    wave front's travel from the paddle to the float (group velocity) plus one period."""
    from ..waves import group_velocity

    piston = next((h for h in tank.hooks if hasattr(h, "peak_period")), None)
    if piston is None:
        return 0.0
    x_b = float(tank.bodies[0].center_of_gravity[0])
    w = 2 * math.pi / piston.peak_period
    return piston.ramp + x_b / float(group_velocity(w, piston.depth)) + piston.peak_period


def compare(series: dict, ts, fixed: bool, t_start: float = 0.0, frequency: float | None = None) -> dict:
    """Willmott's d1 of SPH against the fast model over t >= t_start on the fast model's
    grid: heave z and velocity v of a moving float; for a fixed float the vertical force
    (minus its mean) against the wave excitation force. With ``frequency`` [Hz] also the
    harmonic amplitudes (SPH, fast model) of those records, left out with a warning when the
    window holds less than one period."""
    from ..metrics import harmonic_fit, index_of_agreement

    keep = ts.t >= t_start
    t = ts.t[keep]
    if len(t) < 3:
        return {}
    pairs = {}
    if fixed:
        fz = np.interp(t, series["time"], series["fluid_force"][:, 2])
        pairs["force"] = (fz - fz.mean(), ts.f_exc[keep])
    else:
        pairs["z"] = (np.interp(t, series["time"], series["heave"]), ts.z[keep])
        pairs["v"] = (np.interp(t, series["time"], series["heave_velocity"]), ts.v[keep])
        pairs["pto_force"] = (np.interp(t, series["time"], series["pto_force"]), ts.f_pto[keep] + ts.f_ext[keep])
    out = {}
    for name, (c, e) in pairs.items():
        if name != "pto_force":
            out[f"d1_{name}"] = index_of_agreement(c, e)
        if frequency is not None:
            try:
                amplitudes = abs(harmonic_fit(t, c, frequency)), abs(harmonic_fit(t, e, frequency))
            except SceneError as exc:  # a window too short to hold one period: no amplitudes
                warnings.warn(f"comparison window {t[0]:.4g}-{t[-1]:.4g} s: no harmonic amplitudes ({exc})",
                              stacklevel=2)
                frequency = None
                continue
            out[f"amplitude_{name}_sph"], out[f"amplitude_{name}_fast"] = amplitudes
    return out


def plot(series: dict, ts, d1: dict, path, title: str, fixed: bool = False, t_start: float = 0.0) -> Path:
    from ..plots import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 7))
    t = series["time"]
    rows = [("heave", "z", "z [m]"), ("heave_velocity", "v", "v [m/s]")]
    for k, (name, key, label) in enumerate(rows):
        ax[k].plot(t, series[name], label="SPH")
        if ts is not None and not fixed:
            ax[k].plot(ts.t, getattr(ts, key), "--", label=f"Cummins (BEM), d1 = {d1.get(f'd1_{key}', math.nan):.3f}")
        ax[k].set_ylabel(label)
        ax[k].legend(loc="upper right", fontsize=8)
    fz = series["fluid_force"][:, 2]
    late = fz[t >= t_start] if np.any(t >= t_start) else fz
    ax[2].plot(t, fz - late.mean(), lw=0.8, label="SPH vertical fluid force - mean")
    if ts is not None and fixed:
        ax[2].plot(ts.t, ts.f_exc, "--", lw=0.8, label=f"BEM excitation, d1 = {d1.get('d1_force', math.nan):.3f}")
    if np.any(series["pto_force"] != 0):
        ax[2].plot(t, series["pto_force"], lw=0.8, label="PTO / actuator force (SPH)")
    if t_start > 0:
        for a in ax:
            a.axvline(t_start, color="k", lw=0.5, ls=":")
    ax[2].set_ylabel("force [N]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(loc="upper right", fontsize=8)
    ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def _frequency(scene) -> float | None:
    """The single driving frequency [Hz] of a scene, if it has one."""
    from ..control.pto import MonochromaticForce
    from ..waves import RegularWave

    if isinstance(scene.force, MonochromaticForce):
        return scene.force.frequency
    if isinstance(scene.waves, RegularWave):
        return 1.0 / scene.waves.period
    return None


def output_paths(scene, out) -> dict:
    """The files of a scene's SPH run in folder ``out``: series, plot, and while it runs the
    partial series and the checkpoint."""
    out = Path(out)
    return {"series": out / f"{scene.name}_sph.h5", "plot": out / f"{scene.name}_sph.png",
            "partial": out / f"{scene.name}_sph.partial.h5", "checkpoint": out / f"{scene.name}_sph.checkpoint.h5"}


def fingerprint(scene) -> str:
    """Hash of what a checkpoint depends on: the scene without its durations, output folder,
    thread count and checkpoint settings (those may change between the run and its resume)."""
    raw = json.loads(json.dumps(scene.raw, default=str))
    for section, keys in (("run", ("duration", "output")),
                          ("sph", ("duration", "threads", "checkpoint_every", "checkpoint_wall", "allow_large"))):
        for k in keys:
            raw.get(section, {}).pop(k, None)
    return hashlib.sha256(json.dumps(raw, sort_keys=True).encode()).hexdigest()[:16]


def run_scene(scene, out=None, hydro=None, progress: bool = True, *, resume: bool = False,
              force: bool = False) -> list:
    """Run a scene's SPH tank; returns the written paths (HDF5, PNG). See the module doc.
    ``resume``: continue from the run's checkpoint; ``force``: run even if the memory
    estimate exceeds the available memory."""
    from . import checkpoint
    from .tank import estimate

    opts = options(scene)
    if opts.threads is not None:
        import numba

        numba.set_num_threads(min(opts.threads, numba.config.NUMBA_NUM_THREADS))
    out = Path(out if out is not None else scene.run.output)
    paths = output_paths(scene, out)
    if resume and paths["partial"].is_file() and not paths["checkpoint"].is_file():
        raise SceneError("--resume", f"no checkpoint {paths['checkpoint']}: the run was stopped before its first "
                         "one; start over with --overwrite")
    saved = checkpoint.load(paths["checkpoint"], full=False) if resume else None
    if saved is not None and saved["extra"].get("scene") != fingerprint(scene):
        raise SceneError("--resume", f"{paths['checkpoint']} was written for another version of the scene "
                         "(only durations, threads and checkpoint settings may change); start over with --overwrite")
    check_resources(scene, opts, estimated_particles(scene, opts), out, force)
    out.mkdir(parents=True, exist_ok=True)
    remove_stale(paths["checkpoint"])
    tank = build_tank(scene, opts)
    sim = tank.simulation()
    print(f"{scene.name}: {tank.description}; c0 = {sim.c0:.3g} m/s")
    t_start = 0.0 if saved is None else float(saved["t"])
    est = estimate(sim, opts.duration - t_start)
    print(f"{scene.name}: dt = {est['dt']:.3g} s, {est['steps']} steps for {opts.duration - t_start:g} s, "
          f"{est['particle_steps_per_s']:.3g} particle-steps/s -> about {est['wall_s'] / 60:.1f} min", flush=True)
    attrs = {"dp": opts.dp, "c0": sim.c0, "preset": opts.preset, "particles": sim.particles.n,
             "scene": scene.name, "units": "SI: t [s], heave [m], velocity [m/s], force [N], moment [N m]"}
    # the estimate advanced the run a little: restart from a fresh tank for a clean record
    del tank, sim  # (first: two runs at once would need twice the memory the guard allowed)
    tank = build_tank(scene, opts)
    sim = tank.simulation()
    wall_before = 0.0
    if saved is None:
        for name in ("partial", "checkpoint"):
            paths[name].unlink(missing_ok=True)
        if opts.settle > 0:
            print(f"{scene.name}: settling {opts.settle:g} s at rest (bodies held, fluid velocity damped)", flush=True)
            sim.settle(opts.settle)
            if opts.trim:
                attrs.update(trim_bodies(scene, tank.bodies, sim))
        rec = Recorder(paths["partial"], sim, tank.bodies, opts.every, attrs)
    else:
        extra = checkpoint.restore(sim, paths["checkpoint"])
        wall_before = float(extra.get("wall_s", 0.0))
        print(f"{scene.name}: resumed from {paths['checkpoint']} at t = {sim.t:.6g} s (step {sim.steps})")
        rec = Recorder(paths["partial"], sim, tank.bodies, opts.every, attrs, resume=extra["recorder"])
    t0 = time.perf_counter()
    cp = checkpoint.Checkpointer(paths["checkpoint"], opts.checkpoint_every, opts.checkpoint_wall,
                                 extra=lambda: {"recorder": rec.state(), "scene": fingerprint(scene),
                                                "wall_s": wall_before + time.perf_counter() - t0})
    failure = None
    try:
        sim.run(opts.duration, progress=progress, callback=rec, checkpoint=cp)
    except InstabilityError as exc:  # keep and compare what was computed, then report it
        failure = exc
    finally:
        wall = wall_before + time.perf_counter() - t0
        rec.close({"steps": sim.steps, "wall_s": wall, "t_end": sim.t,
                   "particle_steps_per_s": sim.particles.n * sim.steps / max(wall, 1e-9)})
    result = analyse(scene, paths["partial"], tank, hydro, png=paths["plot"],
                     title=f"{scene.name}: SPH dp = {opts.dp:g} m ({opts.preset})"
                     + ("" if failure is None else f", stopped at t = {sim.t:.2f} s"))
    result[0] = move_into_place(paths["partial"], paths["series"])
    if failure is not None:
        if cp.written is not None or paths["checkpoint"].is_file():
            print(f"{scene.name}: the last good state is kept in {paths['checkpoint']}")
        raise failure
    paths["checkpoint"].unlink(missing_ok=True)
    return result


def trim_bodies(scene, bodies, sim) -> dict:
    """Ballast each free float to its design draft from the load at rest after the
    settling (:meth:`RigidBody.trim_to`); prints and returns the trims as attributes
    {"trim_<group>": F_trim [N]}."""
    out = {}
    for body in bodies:
        trim = body.trim_to(sim)
        if trim is not None:
            weight = body.mass * body.gravity
            print(f"{scene.name}: {body.group} ballasted to its design draft: the particle hull carries "
                  f"{weight - trim:.0f} N at rest of its {weight:.0f} N weight, trim {trim:+.0f} N "
                  f"({100 * trim / weight:+.1f} %)", flush=True)
            out[f"trim_{body.group}"] = trim
    return out


def analyse(scene, h5, tank, hydro=None, title: str = "", png=None) -> list:
    """Compare a written SPH record with the fast model (d1 into the file's attributes) and
    plot it (to ``png``, default: beside ``h5``); returns [h5, png]."""
    h5 = Path(h5)
    series = read_series(h5)
    fixed = scene.test == "fixed_body_waves"
    t_start = window_start(scene, tank)
    ts = fast_prediction(scene, series["time"], hydro)
    d1 = compare(series, ts, fixed, t_start, _frequency(scene)) if ts is not None else {}
    if d1:
        import h5py

        with h5py.File(h5, "a") as f:
            f.attrs.update(d1)
            f.attrs["comparison_start_s"] = t_start
    png = Path(h5.with_suffix(".png") if png is None else png)
    with atomic_path(png) as tmp:
        plot(series, ts, d1, tmp, title or scene.name, fixed, t_start)
    a = series["attrs"]
    print(f"{scene.name}: {a['steps']} steps to t = {series['time'][-1]:.3f} s in {a['wall_s']:.0f} s "
          f"({a['particle_steps_per_s']:.3g} particle-steps/s); max |z| = {np.max(np.abs(series['heave'])):.4g} m"
          + "".join(f", {k} = {v:.4g}" for k, v in d1.items()))
    return [h5, png]
