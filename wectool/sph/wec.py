"""A scene as an SPH numerical tank: build, run, record, compare with the fast model.

``run_scene(scene)`` picks the cheapest tank that represents the scene (calm-water
radiation tank for forced_radiation and free_decay: a quarter domain; the wave tank for
the wave tests), prints the particle count and a run-time estimate, runs it with the
scene's force/PTO acting on the float every time step, and writes

    <out>/<name>_sph.h5   time series: /time, /body/body/{heave, heave_velocity, position,
                          velocity, rotation, angular_velocity, fluid_force, fluid_moment,
                          pto_force}, /force/<group>; attributes: dp, c0, particles, steps,
                          wall time, particle-steps/s, d1 against the fast model
    <out>/<name>_sph.png  heave, velocity and forces against the Cummins prediction for the
                          same scene (BEM coefficients), with Willmott's d1.

The [sph] table of the scene (validated here): preset ("quick" | "paper"), dp [m],
duration [s] (overrides run.duration), coefsound, coefh, alpha, cfl, every [s] (output
interval), threads (numba threads). A preset fills what the table leaves out.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InstabilityError, SceneError, check_range
from .output import KINDS, SeriesWriter, sample
from .settings import Settings

# quick: a radiation case in ~15 min wall on the 2-core machine (unloaded; 10 s simulated,
# 15 s in waves); paper: the study's dp and duration.
PRESETS = {
    "quick": {"dp": 0.10, "coefsound": 3.0, "max_duration": 10.0},
    "paper": {"dp": 0.02, "coefsound": 10.0, "max_duration": math.inf},
}
KEYS = ("preset", "dp", "duration", "coefsound", "coefh", "alpha", "cfl", "every", "threads")


@dataclass(frozen=True)
class SphOptions:
    """The validated [sph] table."""

    preset: str
    dp: float
    duration: float
    coefsound: float
    coefh: float
    alpha: float
    cfl: float
    every: float
    threads: int | None

    def settings(self, depth: float) -> Settings:
        return Settings(dim=3, dp=self.dp, coefsound=self.coefsound, coefh=self.coefh,
                        alpha=self.alpha, cfl=self.cfl, h_water=depth)


def options(scene) -> SphOptions:
    """Validate ``scene.sph`` (unknown keys, ranges) and fill it from its preset."""
    raw = dict(scene.sph)
    unknown = sorted(set(raw) - set(KEYS))
    if unknown:
        raise SceneError(f"sph.{unknown[0]}", f"unknown key; allowed keys are {', '.join(KEYS)}")
    preset = raw.get("preset", "quick")
    if preset not in PRESETS:
        raise SceneError("sph.preset", f"{preset!r} is not allowed; one of {', '.join(PRESETS)}")
    base = PRESETS[preset]
    dp = check_range("sph.dp", raw.get("dp", base["dp"]), 0.002, 0.5)
    longest = base["max_duration"] * (1.5 if scene.waves is not None else 1.0)  # waves must arrive
    duration = raw.get("duration", min(scene.run.duration, longest))
    duration = check_range("sph.duration", duration, 0.0, 1e5, low_open=True)
    threads = raw.get("threads")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise SceneError("sph.threads", f"{threads!r}; expected an integer >= 1")
    defaults = Settings()
    return SphOptions(
        preset=preset, dp=dp, duration=duration,
        coefsound=check_range("sph.coefsound", raw.get("coefsound", base["coefsound"]), 1.0, 100.0),
        coefh=check_range("sph.coefh", raw.get("coefh", defaults.coefh), 0.5, 3.0),
        alpha=check_range("sph.alpha", raw.get("alpha", defaults.alpha), 0.0, 1.0),
        cfl=check_range("sph.cfl", raw.get("cfl", defaults.cfl), 0.0, 1.0, low_open=True),
        every=check_range("sph.every", raw.get("every", 0.02), 0.0, 10.0, low_open=True),
        threads=threads)


def build_tank(scene, opts: SphOptions):
    """The cheapest tank for a scene: the calm radiation tank (quarter domain) without
    waves, the wave tank (half domain) with them; the float carries the scene's forces."""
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

    def __init__(self, path, sim, bodies, every: float, attrs: dict):
        widths = {f"force/{k}": 3 for k in sim.group_ids}
        widths.update({f"probe/{pr.name}": KINDS[pr.kind] for pr in sim.probes})
        for b in bodies:
            widths.update(b.widths())
        self.writer = SeriesWriter(path, widths, attrs)
        self.sim, self.bodies, self.every = sim, bodies, every
        self.next = sim.t
        self(sim)

    def __call__(self, sim) -> None:
        if sim.t < self.next - 1e-12:
            return
        values = {f"force/{k}": v for k, v in sim.forces.items()}
        values.update({f"probe/{k}": v for k, v in sample(sim, sim.probes).items()})
        for b in self.bodies:
            values.update(b.sample(sim))
        self.writer.append(sim.t, values)
        self.next += self.every

    def close(self) -> None:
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
    harmonic amplitudes (SPH, fast model) of those records."""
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
            out[f"amplitude_{name}_sph"] = abs(harmonic_fit(t, c, frequency))
            out[f"amplitude_{name}_fast"] = abs(harmonic_fit(t, e, frequency))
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


def run_scene(scene, out=None, hydro=None, progress: bool = True) -> list:
    """Run a scene's SPH tank; returns the written paths (HDF5, PNG). See the module doc."""
    opts = options(scene)
    if opts.threads is not None:
        import numba

        numba.set_num_threads(min(opts.threads, numba.config.NUMBA_NUM_THREADS))
    out = Path(out if out is not None else scene.run.output)
    out.mkdir(parents=True, exist_ok=True)
    tank = build_tank(scene, opts)
    sim = tank.simulation()
    print(f"{scene.name}: {tank.description}; c0 = {sim.c0:.3g} m/s")
    from .tank import estimate

    est = estimate(sim, opts.duration)
    print(f"{scene.name}: {est['particles']} particles, dt = {est['dt']:.3g} s, {est['steps']} steps for "
          f"{opts.duration:g} s, {est['particle_steps_per_s']:.3g} particle-steps/s -> about "
          f"{est['wall_s'] / 60:.1f} min", flush=True)
    h5 = out / f"{scene.name}_sph.h5"
    attrs = {"dp": opts.dp, "c0": sim.c0, "preset": opts.preset, "particles": sim.particles.n,
             "scene": scene.name, "units": "SI: t [s], heave [m], velocity [m/s], force [N], moment [N m]"}
    # the estimate advanced the run a little: restart from a fresh tank for a clean record
    tank = build_tank(scene, opts)
    sim = tank.simulation()
    rec = Recorder(h5, sim, tank.bodies, opts.every, attrs)
    t0 = time.perf_counter()
    failure = None
    try:
        sim.run(opts.duration, progress=progress, callback=rec)
    except InstabilityError as exc:  # keep and compare what was computed, then report it
        failure = exc
    finally:
        wall = time.perf_counter() - t0
        rec.writer.file.attrs.update({"steps": sim.steps, "wall_s": wall, "t_end": sim.t,
                                      "particle_steps_per_s": sim.particles.n * sim.steps / max(wall, 1e-9)})
        rec.close()
    paths = analyse(scene, h5, tank, hydro, title=f"{scene.name}: SPH dp = {opts.dp:g} m ({opts.preset})"
                    + ("" if failure is None else f", stopped at t = {sim.t:.2f} s"))
    if failure is not None:
        raise failure
    return paths


def analyse(scene, h5, tank, hydro=None, title: str = "") -> list:
    """Compare a written SPH record with the fast model (d1 into the file's attributes) and
    plot it; returns [h5, png]."""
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
    png = plot(series, ts, d1, h5.with_suffix(".png"), title or scene.name, fixed, t_start)
    a = series["attrs"]
    print(f"{scene.name}: {a['steps']} steps to t = {series['time'][-1]:.3f} s in {a['wall_s']:.0f} s "
          f"({a['particle_steps_per_s']:.3g} particle-steps/s); max |z| = {np.max(np.abs(series['heave'])):.4g} m"
          + "".join(f", {k} = {v:.4g}" for k, v in d1.items()))
    return [h5, png]
