"""A scene's SPH run: build its tank once, settle it, run it with the float's forces, record.

``run_tank(scene, out)`` builds the cheapest tank that represents the scene
(:func:`wectool.tanks.geometry.build_tank`), checks the resources first
(:mod:`wectool.tanks.resources`), prints the particle count and a run-time estimate, relaxes
the fluid at rest (``[sph] settle``) and runs the scene's force and PTO on the float every
step. It writes ``<out>/<name>_sph.h5``: /time, /body/<group>/{heave, heave_velocity,
position, velocity, rotation, angular_velocity, fluid_force, fluid_moment, pto_force (the
closed-loop PTO laws), signal_force (the prescribed force signals)}, /force/<group>,
/probe/<gauge> (a test = "tank" scene's gauges: elevation [m], pressure [Pa], velocity
(3) [m/s]), and attributes dp, c0, particles, steps, wall time, particle-steps/s (SI units).

While it runs the series goes to ``<name>_sph.partial.h5`` (flushed at every row) and the
full state to ``<name>_sph.checkpoint.h5`` (:mod:`wectool.sph.checkpoint`) every
``checkpoint_wall`` seconds of wall time and ``checkpoint_every`` seconds of simulated
time, and on SIGINT/SIGTERM; ``resume=True`` continues from the checkpoint and gives the
same series as an uninterrupted run, bit for bit at a fixed thread count. A finished run
moves the series into place and deletes its checkpoint; an unstable one keeps the last
good checkpoint and hands its error back with what it recorded.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numba

from wectool.domain.atomicio import move_into_place, remove_stale
from wectool.domain.errors import InstabilityError, SceneError
from wectool.sph.output import KINDS, SeriesWriter, sample
from wectool.tanks.geometry import build_tank, estimate
from wectool.tanks.options import options
from wectool.tanks.resources import check_resources, estimated_particles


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


def output_paths(scene, out) -> dict:
    """The files of a scene's SPH run in folder ``out``: series, plot, and while it runs the
    partial series, the checkpoint and the scratch state of the run-time estimate."""
    out = Path(out)
    return {"series": out / f"{scene.name}_sph.h5", "plot": out / f"{scene.name}_sph.png",
            "partial": out / f"{scene.name}_sph.partial.h5", "checkpoint": out / f"{scene.name}_sph.checkpoint.h5",
            "estimate": out / f"{scene.name}_sph.estimate.h5"}


def fingerprint(scene) -> str:
    """Hash of what a checkpoint depends on: the scene without its durations, output folder,
    thread count and checkpoint settings (those may change between the run and its resume)."""
    raw = json.loads(json.dumps(scene.raw, default=str))
    for section, keys in (("run", ("duration", "output")),
                          ("sph", ("duration", "threads", "checkpoint_every", "checkpoint_wall", "allow_large"))):
        for k in keys:
            raw.get(section, {}).pop(k, None)
    return hashlib.sha256(json.dumps(raw, sort_keys=True).encode()).hexdigest()[:16]


@dataclass
class TankRun:
    """A finished (or stopped) SPH run: its series file, the tank it ran, a title for its
    figure, where the figure goes, and the InstabilityError that stopped it (None if none)."""

    series: Path
    tank: object
    title: str
    plot: Path
    failure: InstabilityError | None = None


def measured_estimate(sim, duration: float, scratch: Path) -> dict:
    """:func:`~wectool.tanks.geometry.estimate` of ``sim`` over ``duration`` [s], then ``sim``
    put back to the state it had (through a checkpoint in ``scratch``, deleted after), so
    the tank is built once and the run starts from its first state."""
    from wectool.sph import checkpoint

    checkpoint.save(sim, scratch)
    try:
        est = estimate(sim, duration)
        checkpoint.restore(sim, scratch)
    finally:
        scratch.unlink(missing_ok=True)
    return est


def run_tank(scene, out=None, progress: bool = True, *, resume: bool = False, force: bool = False) -> TankRun:
    """Run a scene's SPH tank into ``out`` (default: the scene's run.output); see the module
    doc. ``resume``: continue from the run's checkpoint; ``force``: run even if the memory
    estimate exceeds the available memory."""
    from wectool.sph import checkpoint

    opts = options(scene)
    out = Path(out if out is not None else scene.run.output)
    paths = output_paths(scene, out)
    if resume and paths["partial"].is_file() and not paths["checkpoint"].is_file():
        raise SceneError("--resume", f"no checkpoint {paths['checkpoint']}: the run was stopped before its first "
                         "one; start over with --overwrite")
    saved = checkpoint.load(paths["checkpoint"], full=False) if resume else None
    if saved is not None and saved["extra"].get("scene") != fingerprint(scene):
        raise SceneError("--resume", f"{paths['checkpoint']} was written for another version of the scene "
                         "(only durations, threads and checkpoint settings may change); start over with --overwrite")
    tank = build_tank(scene, opts) if scene.test == "tank" else None  # a user's tank: counted as built
    check_resources(scene, opts, estimated_particles(scene, opts) if tank is None else sum(tank.particles), out, force)
    out.mkdir(parents=True, exist_ok=True)
    remove_stale(paths["checkpoint"])
    tank = tank or build_tank(scene, opts)
    sim = tank.simulation()
    print(f"{scene.name}: {tank.description}; c0 = {sim.c0:.3g} m/s")
    live = "a count among " + "/".join(map(str, sim.governor.candidates)) + " by measured step time" \
        if sim.governor.adaptive else "fixed"
    print(f"{scene.name}: {sim.threads} numba thread{'s' if sim.threads > 1 else ''} ({sim.threads_reason}; "
          f"{numba.threading_layer()} threading layer; live: {live})")
    t_start = 0.0 if saved is None else float(saved["t"])
    est = measured_estimate(sim, opts.duration - t_start, paths["estimate"])
    print(f"{scene.name}: dt = {est['dt']:.3g} s, {est['steps']} steps for {opts.duration - t_start:g} s, "
          f"{est['particle_steps_per_s']:.3g} particle-steps/s -> about {est['wall_s'] / 60:.1f} min", flush=True)
    attrs = {"dp": opts.dp, "c0": sim.c0, "preset": opts.preset, "particles": sim.particles.n,
             "scene": scene.name, "units": "SI: t [s], heave [m], velocity [m/s], force [N], moment [N m]"}
    wall_before = 0.0
    if saved is None:
        for name in ("partial", "checkpoint"):
            paths[name].unlink(missing_ok=True)
        if opts.settle > 0:
            print(f"{scene.name}: settling {opts.settle:g} s at rest (bodies held, fluid velocity damped)", flush=True)
            sim.settle(opts.settle)
            if opts.trim:
                attrs.update(trim_bodies(scene, tank.bodies, sim))
        rec = Recorder(paths["partial"], sim, tank.written, opts.every, attrs)
    else:
        extra = checkpoint.restore(sim, paths["checkpoint"])
        wall_before = float(extra.get("wall_s", 0.0))
        print(f"{scene.name}: resumed from {paths['checkpoint']} at t = {sim.t:.6g} s (step {sim.steps})")
        rec = Recorder(paths["partial"], sim, tank.written, opts.every, attrs, resume=extra["recorder"])
    t0 = time.perf_counter()
    cp = checkpoint.Checkpointer(paths["checkpoint"], opts.checkpoint_every, opts.checkpoint_wall,
                                 extra=lambda: {"recorder": rec.state(), "scene": fingerprint(scene),
                                                "wall_s": wall_before + time.perf_counter() - t0})
    failure = None
    try:
        sim.run(opts.duration, progress=progress, callback=rec, checkpoint=cp)
    except InstabilityError as exc:  # keep what was computed, then report it
        failure = exc
    finally:
        wall = wall_before + time.perf_counter() - t0
        rec.close({"steps": sim.steps, "wall_s": wall, "t_end": sim.t,
                   "particle_steps_per_s": sim.particles.n * sim.steps / max(wall, 1e-9)})
    series = move_into_place(paths["partial"], paths["series"])
    print(f"{scene.name}: {sim.steps} steps in {wall:.1f} s; threads: {sim.governor.summary()}", flush=True)
    title = f"{scene.name}: SPH dp = {opts.dp:g} m ({opts.preset})" + (
        "" if failure is None else f", stopped at t = {sim.t:.2f} s")
    if failure is not None:
        if cp.written is not None or paths["checkpoint"].is_file():
            print(f"{scene.name}: the last good state is kept in {paths['checkpoint']}")
    else:
        paths["checkpoint"].unlink(missing_ok=True)
    return TankRun(series, tank, title, paths["plot"], failure)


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
