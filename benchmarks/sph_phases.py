"""Where an SPH step goes: the time of each phase of a scene's step, on one numba thread
(``--threads``: more).

The scene's tank is built as `wectool run` builds it (wectool.tanks.options.options, build_tank,
Tank.simulation; no settling), stepped 3 times (numba compilation, caches), then
``--steps`` steps are timed with every phase wrapped in a timer: the neighbour cells
(displacement check; when rebuilt: sort by cell, state permutation, halo images, view
and pair-list build), the evaluation (view
refresh, densities/pressures of the view, mDBC ghost nodes, interactions, group forces),
the integrator stages, the hooks (wavemaker, damping zones, bodies), particle shifting
and, in the axisymmetric mode, ring splitting and ring-mass exchange, the time-step
reduction and the stability check. Nested phases are included in their parents
(_neighbour_cells holds drift and _rebuild, which holds sort_particles, build and
pair_lists; _evaluate holds interact and mDBC).
A phase's figure is wall time per step; when other processes share the cores, compare the
cpu lines.

    python benchmarks/sph_phases.py                    # Case004 quick preset, 150 steps
    python benchmarks/sph_phases.py --quick            # 20 steps
    python benchmarks/sph_phases.py examples/case149_closed_loop.toml --steps 100

Output: a table of ms per step and calls per step for each phase, then ``name: value unit``
lines: ``sph_phase_<module>_<function>`` [ms/step] for each phase, ``sph_step_wall`` and
``sph_step_cpu`` (the whole step's wall and process CPU time) [ms/step], and
``sph_particle_steps_per_s`` and ``sph_particle_steps_per_cpu_s`` (particles x steps per wall
or CPU second).
"""

from __future__ import annotations

import argparse
import collections
import functools
import os
import re
import sys
import time

import numba


def _timed(owner, name, label, table, calls):
    f = getattr(owner, name)

    @functools.wraps(f)
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return f(*args, **kwargs)
        finally:
            table[label] += time.perf_counter() - t0
            calls[label] += 1

    setattr(owner, name, wrapper)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", nargs="?", default="examples/case004_fixed.toml")
    ap.add_argument("--steps", type=int, default=None, help="timed steps (default 150, --quick 20)")
    ap.add_argument("--quick", action="store_true", help="20 timed steps")
    ap.add_argument("--threads", type=int, default=1, help="numba threads (default 1)")
    ap.add_argument("--dp", type=float, default=None, help="particle spacing [m] (default: the scene's)")
    args = ap.parse_args(argv)
    steps = args.steps or (20 if args.quick else 150)
    numba.set_num_threads(args.threads)

    from wectool.scene import load_scene
    from wectool.sph import bodies, damping, integrators, neighbours, particles, runner, wavemaker
    from wectool.tanks.geometry import build_tank
    from wectool.tanks.options import options

    scene = load_scene(args.scene)
    scene.sph["threads"] = args.threads
    if args.dp is not None:
        scene.sph["dp"] = args.dp
    sim = build_tank(scene, options(scene)).simulation()
    for _ in range(3):
        sim.step()
    table, calls = collections.defaultdict(float), collections.Counter()
    for owner, names in ((runner, ("sort_particles", "build", "pair_lists", "drift", "interact",
                                   "mdbc_density", "refresh_density", "check_step", "cfl_dt",
                                   "shift_particles", "split_heavy_rings", "exchange_ring_mass")),
                         (neighbours, ("_halos", "gather_kinematics", "cell_keys", "counting_sort")),
                         (runner.Simulation, ("_neighbour_cells", "_rebuild", "_evaluate",
                                              "_group_forces", "_time_step", "_run_hooks")),
                         (integrators.Symplectic, ("predict", "correct")),
                         (integrators.Verlet, ("step",)),
                         (neighbours.NeighbourList, ("refresh",)),
                         (particles.Particles, ("permute",)),
                         (wavemaker.Piston, ("__call__",)),
                         (damping.DampingZone, ("__call__",)),
                         (bodies.RigidBody, ("__call__",))):
        prefix = owner.__name__.split(".")[-1]
        for name in names:
            _timed(owner, name, f"{prefix}.{name}", table, calls)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        sim.step()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = sim.particles.n
    print(f"{scene.name}: {n} particles ({sim.particles.nb} boundary), {steps} steps, "
          f"load {os.getloadavg()[0]:.1f}")
    for label, seconds in sorted(table.items(), key=lambda kv: -kv[1]):
        print(f"  {label:32s} {1e3 * seconds / steps:8.2f} ms/step  ({calls[label] / steps:.0f} calls/step)")
    for label, seconds in sorted(table.items(), key=lambda kv: -kv[1]):
        print(f"sph_phase_{re.sub('_+', '_', label.replace('.', '_')).strip('_')}: "
              f"{1e3 * seconds / steps:.2f} ms/step")
    print(f"sph_step_wall: {1e3 * wall / steps:.1f} ms/step")
    print(f"sph_step_cpu: {1e3 * cpu / steps:.1f} ms/step")
    print(f"sph_particle_steps_per_s: {n * steps / wall:.3g} particle-steps/s")
    print(f"sph_particle_steps_per_cpu_s: {n * steps / cpu:.3g} particle-steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
