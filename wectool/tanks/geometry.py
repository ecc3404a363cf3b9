"""The tank of a scene: its spec, built by the general tank, and a run-time estimate.

A test = "tank" scene brings its own spec (:mod:`wectool.tanks.spec`); a WaveBot scene's is
its preset (:func:`wectool.tanks.presets.wavebot_spec`: the radiation tank, quarter domain
or r-z, or the half wave tank). Both are built by :func:`wectool.tanks.general.general_tank`.
"""

from __future__ import annotations

import math

from wectool.sph.runner import Simulation
from wectool.tanks.general import general_tank
from wectool.tanks.presets import wavebot_depth, wavebot_spec
from wectool.tanks.tank import Tank


def estimate(sim: Simulation, duration: float, steps: int = 10) -> dict:
    """Time ``steps`` steps of ``sim`` (after compilation) and extrapolate to ``duration`` [s]:
    particles, dt [s], steps, particle-steps/s and estimated wall time [s]."""
    import time

    sim.step()  # compiles the kernels on a first run
    t0, s0, w0 = time.perf_counter(), sim.t, sim.steps
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - t0
    dt = (sim.t - s0) / (sim.steps - w0)
    n_steps = math.ceil(max(duration - sim.t, 0.0) / dt)
    rate = sim.particles.n * steps / wall
    return {"particles": sim.particles.n, "dt": dt, "steps": n_steps,
            "particle_steps_per_s": rate, "wall_s": n_steps * wall / steps}


def build_tank(scene, opts) -> Tank:
    """The cheapest tank for a scene: a test = "tank" scene's own (its [sph.tank], ...
    tables), else the WaveBot preset (:func:`wectool.tanks.presets.wavebot_spec`: the calm
    radiation tank without waves, axisymmetric r-z when the scene allows it, else a 3D
    quarter domain; the wave tank, half domain, with them; the float carries the scene's
    force and PTO). ``opts``: the scene's resolved [sph] options
    (:func:`wectool.tanks.options.options`)."""
    if scene.test == "tank":  # a user's tank (wectool.tanks.spec)
        return general_tank(opts.tank, opts.settings(scene.depth))
    settings = opts.settings(wavebot_depth(scene))
    tank = general_tank(wavebot_spec(scene, settings), settings)
    calm = scene.waves is None
    tank.description = f"{'radiation' if calm else 'wave'} tank ({scene.device.name}): " + tank.description
    return tank
