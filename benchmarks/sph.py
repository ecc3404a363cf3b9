"""SPH speed benchmark: DualSPHysics' first example (3D dam break on an obstacle) and the
2D dam break of Koshizuka & Oka (1996).

3D geometry as DualSPHysics' CaseDambreak: tank 1.6 x 0.67 x 0.4 m from the origin, water
column 0.4 x 0.67 x 0.3 m in the corner at the origin, obstacle 0.12 x 0.12 x 0.45 m with
its corner at x = 0.9, y = 0.24. 2D: column 1 m x 2 m in a 4 m tank. dp is chosen for a
target particle count (fluid + boundary). Throughput = particles x force evaluations / s
(symplectic: 2 per step, Verlet: 1), numba compilation and setup excluded (timed from the
second step on). ``Mpe/s`` is wall-clock throughput; ``cpu Mpe/s`` is particle-evaluations
per (process CPU seconds / threads), what the run reaches with its cores to itself; the
1-minute load average is printed beside each case so the two can be judged; ``--threads 1``
gives the cost per evaluation of one core.

    python benchmarks/sph.py            # 100k, 300k, 1M; DBC and mDBC; h/dp = 1.73 and WEC
    python benchmarks/sph.py --quick    # under a minute
    python benchmarks/sph.py --quick --threads 1
    python benchmarks/sph.py --per-simulated-second 0.1 --threads 1

``--per-simulated-second T`` instead runs the scene that DualSPHysics' CPU build was timed
on beside this tool: the 3D dam break at dp 0.012 m (136,246 particles here, 46,200 fluid;
DualSPHysics generates 68,885, 46,750 fluid, from its own XML case), DBC walls, Verlet,
for T s of simulated time after the first step, and prints the wall time per simulated
second. On the 2-core machine this project is developed on DualSPHysics took 1,806-1,811 s
per simulated second on one thread and 903-933 s on two (its cubic-spline kernel; this tool
uses the quintic Wendland).

Last lines, ``name: value unit``:

- ``sph_3d_dambreak_{dbc,mdbc}_<N>k``: wall-clock throughput of the 3D dam break at h/dp 1.73
  with DBC or mDBC walls [M particle-evaluations/s]; ``..._cpu``: the same per CPU second
  per thread;
- ``sph_mdbc_cost_over_dbc``: the CPU cost of an mDBC evaluation over a DBC one [x];
- ``sph_2d_dambreak_<N>k`` and ``..._cpu``: the 2D dam break, as above;
- ``sph_memory_per_particle``: peak Python/numpy heap (tracemalloc) while a case is built and
  run, divided by its particles, the largest over the cases [B];
- ``sph_threads``: numba threads used;
- with ``--per-simulated-second``, only ``sph_3d_dambreak_dp0012_verlet_per_simulated_s``: wall
  time per simulated second [s] (and its threads);
- ``sph_3d_candidates_per_neighbour``: entries of the cell strips a target visits per
  neighbour within 2h (cells of size h, x-strips trimmed to the sphere's chord), from the
  cell geometry; the strips build the Verlet pair lists (:mod:`wectool.sph.pairlist`) the
  force kernels walk.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tracemalloc

import numba
import numpy as np

from wectool import sph

TANK3D, COLUMN3D = (1.6, 0.67, 0.4), (0.4, 0.67, 0.3)
OBSTACLE = ((0.9, 0.24, 0.0), (1.02, 0.36, 0.45))


def dambreak3d(dp: float, coefh: float, boundary: str):
    s = sph.Settings(dim=3, dp=dp, coefh=coefh, boundary=boundary)
    case = sph.Case(3, dp)
    obstacle = sph.Box(*OBSTACLE)
    t = sph.layers_for(s.h, dp)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), COLUMN3D), dp, 3, exclude=[obstacle]),
                   surface=COLUMN3D[2])
    case.add_boundary("tank", *sph.tank_walls((0, 0, 0), TANK3D, dp, 3, t))
    case.add_boundary("obstacle", *sph.solid_layers(obstacle, dp, 3, t))
    domain = (np.array([-t - 2 * s.h] * 3), np.array([TANK3D[0] + t + 2 * s.h,
                                                        TANK3D[1] + t + 2 * s.h, 1.2]))
    return case, s, domain


def dambreak2d(dp: float, coefh: float, boundary: str):
    s = sph.Settings(dim=2, dp=dp, coefh=coefh, boundary=boundary)
    case = sph.Case(2, dp)
    t = sph.layers_for(s.h, dp)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (1.0, 0, 2.0)), dp, 2), surface=2.0)
    case.add_boundary("tank", *sph.tank_walls((0, 0, 0), (4.0, 0, 2.5), dp, 2, t))
    domain = (np.array([-t - 2 * s.h, 0, -t - 2 * s.h]), np.array([4 + t + 2 * s.h, 0, 4.0]))
    return case, s, domain


def count(build, dp, coefh, boundary="dbc") -> int:
    case, _, _ = build(dp, coefh, boundary)
    return sum(len(f[0]) for f in case.fluid) + sum(len(g[0]) for g in case.groups.values())


def dp_for(build, n_target: int, coefh: float, dim: int) -> float:
    """dp giving about n_target particles (a few secant steps on log n vs log dp)."""
    dp = 0.01 if dim == 3 else 0.005
    for _ in range(4):
        n = count(build, dp, coefh)
        slope = -2.7 if dim == 3 else -1.9
        dp *= (n_target / n) ** (1.0 / slope)
    return dp


def candidates_per_pair(reach: int, dim: int, samples: int = 2000) -> float:
    """Neighbour-view entries a target visits per entry within 2h, from the cell geometry:
    cells of edge 2h/reach, (2*reach + 1)^(dim-1) x-strips trimmed to the 2h sphere's chord
    at each strip's closest y-z distance (neighbours.strip), for a target placed uniformly
    in its cell and a uniform particle density (Monte Carlo over the target position)."""
    rng = np.random.default_rng(0)
    size, r2max = 2.0 / reach, 4.0  # h = 1
    rows = range(-reach, reach + 1)
    total = 0.0
    for x, y, z in rng.uniform(0, size, (samples, 3)):
        for cy in (rows if dim == 3 else (0,)):
            for cz in rows:
                dy = max(cy * size - y, y - cy * size - size, 0.0) if dim == 3 else 0.0
                dz = max(cz * size - z, z - cz * size - size, 0.0)
                rem = r2max - dy * dy - dz * dz
                if rem > 0:
                    w = np.sqrt(rem)
                    cells = np.floor((x + w) / size) - np.floor((x - w) / size) + 1
                    total += cells * size ** (dim - 1) * size
    ball = 4.0 / 3.0 * np.pi * 8.0 if dim == 3 else np.pi * 4.0
    return total / samples / ball


def bench(build, n_target, coefh, boundary, steps, dim, integrator="symplectic"):
    dp = dp_for(build, n_target, coefh, dim)
    tracemalloc.start()
    case, s, domain = build(dp, coefh, boundary)
    s.integrator = integrator
    s.threads = numba.get_num_threads()
    sim = sph.Simulation(case, s, domain=domain)
    del case
    sim.step()  # compile + warm caches
    ev0, t0, c0 = sim.evaluations, time.perf_counter(), time.process_time()
    for _ in range(steps):
        sim.step()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    mem = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    n = sim.particles.n
    evals = sim.evaluations - ev0
    nbr = float(sim.nfluid[sim.particles.fluid].mean())  # fluid neighbours within 2h
    return dict(case=f"{dim}D dam break", n=n, nf=sim.particles.nf, dp=dp, h_dp=s.h / dp,
                bc=boundary, integ=integrator, steps=steps, evals=evals, wall=wall,
                rate=n * evals / wall, cpu_rate=n * evals * numba.get_num_threads() / cpu,
                t_sim=sim.t, mem=mem / n, nbr=nbr)


def per_simulated_second(sim_time: float) -> None:
    """The 3D dam break at dp 0.012 m, DBC, Verlet: wall time per simulated second over
    ``sim_time`` [s] after the first step (numba compilation, first lists)."""
    case, s, domain = dambreak3d(0.012, sph.DAMBREAK_COEFH, "dbc")
    s.integrator = "verlet"
    s.threads = numba.get_num_threads()
    sim = sph.Simulation(case, s, domain=domain)
    sim.step()
    t0, wall0, steps0 = sim.t, time.perf_counter(), sim.steps
    while sim.t - t0 < sim_time:
        sim.step()
    wall, simulated = time.perf_counter() - wall0, sim.t - t0
    print(f"3D dam break dp 0.012 m, DBC, Verlet: {sim.particles.n} particles ({sim.particles.nf} fluid), "
          f"{sim.steps - steps0} steps for {simulated:.4f} s in {wall:.1f} s on {s.threads} thread(s), "
          f"load {os.getloadavg()[0]:.1f}")
    print(f"sph_3d_dambreak_dp0012_verlet_per_simulated_s: {wall / simulated:.1f} s")
    print(f"sph_threads: {s.threads} threads")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small cases, under a minute")
    ap.add_argument("--steps", type=int, default=None, help="timed steps per case")
    ap.add_argument("--threads", type=int, default=None,
                    help="numba threads (default: all); 1 gives the cost of one core")
    ap.add_argument("--per-simulated-second", type=float, default=None, metavar="T",
                    help="the DualSPHysics comparison scene for T s of simulated time (see the module doc)")
    args = ap.parse_args(argv)
    if args.threads:
        numba.set_num_threads(args.threads)
    if args.per_simulated_second is not None:
        if not args.per_simulated_second > 0.0:
            raise SystemExit(f"--per-simulated-second {args.per_simulated_second}: must be > 0")
        per_simulated_second(args.per_simulated_second)
        return 0
    if args.quick:
        plan = [(dambreak3d, 100_000, sph.DAMBREAK_COEFH, "dbc", 3),
                (dambreak3d, 100_000, sph.DAMBREAK_COEFH, "mdbc", 3),
                (dambreak2d, 20_000, sph.DAMBREAK_COEFH, "mdbc", 2)]
        steps = args.steps or 3
    else:
        plan = [(dambreak3d, n, c, bc, 3) for n in (100_000, 300_000, 1_000_000)
                for c in (sph.DAMBREAK_COEFH,) for bc in ("dbc", "mdbc")]
        plan += [(dambreak3d, 300_000, sph.WEC_COEFH, bc, 3) for bc in ("dbc", "mdbc")]
        plan += [(dambreak2d, n, c, "mdbc", 2) for n in (20_000, 80_000)
                 for c in (sph.DAMBREAK_COEFH, sph.WEC_COEFH)]
        steps = args.steps or 5
    rows = []
    head = (f"{'case':14s} {'particles':>9s} {'fluid':>8s} {'dp[m]':>8s} {'h/dp':>5s} {'bc':>5s} "
            f"{'steps':>5s} {'evals':>5s} {'wall[s]':>8s} {'Mpe/s':>6s} {'cpu Mpe/s':>9s} "
            f"{'B/part':>7s} {'nbrs':>5s} {'load':>5s}")
    print(head)
    for build, n, c, bc, dim in plan:
        r = bench(build, n, c, bc, steps, dim)
        rows.append(r)
        print(f"{r['case']:14s} {r['n']:9d} {r['nf']:8d} {r['dp']:8.5f} {r['h_dp']:5.2f} "
              f"{r['bc']:>5s} {r['steps']:5d} {r['evals']:5d} {r['wall']:8.2f} "
              f"{r['rate'] / 1e6:6.3f} {r['cpu_rate'] / 1e6:9.3f} {r['mem']:7.0f} "
              f"{r['nbr']:5.0f} {os.getloadavg()[0]:5.1f}", flush=True)

    def pick(dim, bc, h_dp, n):
        cand = [r for r in rows if r["case"].startswith(f"{dim}D") and r["bc"] == bc
                and abs(r["h_dp"] - h_dp) < 0.01]
        return min(cand, key=lambda r: abs(np.log(r["n"] / n))) if cand else None

    n3 = 100_000 if args.quick else 300_000
    dbc, mdbc = pick(3, "dbc", 1.73, n3), pick(3, "mdbc", 1.73, n3)
    for tag, r in (("dbc", dbc), ("mdbc", mdbc)):
        print(f"sph_3d_dambreak_{tag}_{n3 // 1000}k: {r['rate'] / 1e6:.3f} M particle-evaluations/s")
        print(f"sph_3d_dambreak_{tag}_{n3 // 1000}k_cpu: {r['cpu_rate'] / 1e6:.3f} "
              "M particle-evaluations/s")
    print(f"sph_mdbc_cost_over_dbc: {dbc['cpu_rate'] / mdbc['cpu_rate']:.3f} x")
    r2 = [r for r in rows if r["case"].startswith("2D")][0]
    print(f"sph_2d_dambreak_{r2['n'] // 1000}k: {r2['rate'] / 1e6:.3f} M particle-evaluations/s")
    print(f"sph_2d_dambreak_{r2['n'] // 1000}k_cpu: {r2['cpu_rate'] / 1e6:.3f} "
          "M particle-evaluations/s")
    print(f"sph_memory_per_particle: {max(r['mem'] for r in rows):.0f} B")
    print(f"sph_threads: {numba.get_num_threads()} threads")
    print(f"sph_3d_candidates_per_neighbour: {candidates_per_pair(2, 3):.2f} x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
