"""SPH speed of the default thread setting against one thread, on quiet cores and with a
core taken by another process.

Two cases: the 3D dam break of benchmarks/sph.py (DualSPHysics' CaseDambreak geometry,
dp 0.012 m, h/dp 1.73, DBC, symplectic: about 136k particles) and the design study's r-z
run (examples/case130_radiation.toml at [sph] dp = 0.05, built as ``wectool run`` builds it:
wectool.tanks.options.options, build_tank; no settling). Each case runs in a fresh process
(the thread count and numba's threading layer are per process), once with
WECTOOL_THREADS=1 and once with the default (wectool.sph.threads: every CPU as slots, the
live count chosen by the governor from measured step times), on a quiet machine and
with a competing busy process (``python -c "while True: pass"``, started before and killed
after each loaded run; ``--pin`` pins it to the first CPU of this process). A run is timed
over ``--steps`` steps after 3 warm-up steps (numba cache, first pair lists). ``--env
KEY=VALUE`` sets a variable in the measured processes (e.g. NUMBA_THREADING_LAYER).

    python benchmarks/sph_threads.py            # 3D: 200 steps, r-z: 6000 steps
    python benchmarks/sph_threads.py --quick    # 3D: 40 steps, r-z: 800 steps; about a minute
    python benchmarks/sph_threads.py --repeat 3 # each pair of runs three times, interleaved

On a machine shared with other work single runs vary with that work; ``--repeat N`` runs
the one-thread and the default run of each load N times, alternating, and takes the
median of each (the ratio is the medians' ratio; the spread, the largest over the
smallest of each set, is printed with it).

The governor's trials of another count take a larger share of a short run (a trial after
4 windows of 0.1 s, then after 8, 16, ... 64 while trials lose): --quick shows a run's
first seconds, the full run the long-run ratio.

Last lines, ``name: value unit``: ``sph_threads_default`` (the default count) [threads],
``sph_threads_<case>_{quiet,loaded}_{1,default}`` (wall time per step) [ms] and
``sph_threads_<case>_speedup_{quiet,loaded}`` (one thread's time over the default's) [x],
for case ``3d_dambreak`` and ``rz_case130``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numba

ROOT = Path(__file__).resolve().parents[1]
CASES = ("3d_dambreak", "rz_case130")
WARMUP = 3


def build(case: str):
    """The case's Simulation (threads: the wectool default, see wectool.sph.threads)."""
    if case == "3d_dambreak":
        sys.path.insert(0, str(ROOT / "benchmarks"))
        from sph import dambreak3d

        from wectool import sph

        c, s, domain = dambreak3d(0.012, sph.DAMBREAK_COEFH, "dbc")
        return sph.Simulation(c, s, domain=domain)
    from wectool.scene import load_scene
    from wectool.tanks.geometry import build_tank
    from wectool.tanks.options import options

    scene = load_scene(ROOT / "examples" / "case130_radiation.toml")
    scene.sph["dp"] = 0.05
    return build_tank(scene, options(scene)).simulation()


def worker(case: str, steps: int) -> None:
    """Build, warm up, time ``steps`` steps; print a JSON line."""
    sim = build(case)
    for _ in range(WARMUP):
        sim.step()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - t0
    print(json.dumps({"ms": 1e3 * wall / steps, "threads": sim.threads, "why": sim.threads_reason,
                      "live": sim.governor.summary(),
                      "particles": sim.particles.n, "layer": numba.threading_layer()}))


def measure(case: str, steps: int, one: bool, env: dict) -> dict:
    e = {**os.environ, **env}
    if one:
        e["WECTOOL_THREADS"] = "1"
    else:
        e.pop("WECTOOL_THREADS", None)
    out = subprocess.run([sys.executable, __file__, "--worker", case, "--steps", str(steps)], env=e, cwd=ROOT,
                         capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise SystemExit(f"{case} worker failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def busy(pin: bool) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    if pin:
        os.sched_setaffinity(proc.pid, {min(os.sched_getaffinity(0))})
    return proc


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer steps: under a minute")
    ap.add_argument("--pin", action="store_true", help="pin the busy process to one CPU")
    ap.add_argument("--env", action="append", default=[], metavar="KEY=VALUE",
                    help="environment of the measured processes")
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    ap.add_argument("--repeat", type=int, default=1, help="runs of each setting, interleaved (median)")
    ap.add_argument("--worker", choices=CASES, help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker, args.steps)
        return
    env = dict(kv.split("=", 1) for kv in args.env)
    steps = {"3d_dambreak": 40 if args.quick else 200, "rz_case130": 800 if args.quick else 6000}
    lines, default = [], None
    if args.repeat < 1:
        raise SystemExit(f"--repeat {args.repeat}: must be at least 1")
    for case in args.cases:
        runs = {}
        for load in ("quiet", "loaded"):
            for _ in range(args.repeat):
                for one in (True, False):
                    proc = busy(args.pin) if load == "loaded" else None
                    try:
                        r = measure(case, steps[case], one, env)
                    finally:
                        if proc is not None:
                            proc.kill()
                            proc.wait()
                    runs.setdefault((load, "1" if one else "default"), []).append(r["ms"])
                    if not one:
                        default = r["threads"]
                    print(f"{case:12s} {load:6s} {r['threads']} thread(s) ({r['why']}; {r['layer']}): "
                          f"{r['particles']} particles, {r['ms']:.2f} ms/step; {r['live']}", flush=True)
        ms = {key: statistics.median(v) for key, v in runs.items()}
        if args.repeat > 1:
            for (load, key), v in runs.items():
                print(f"{case:12s} {load:6s} {key:7s}: median {ms[load, key]:.2f} ms/step of {len(v)}, "
                      f"spread {max(v) / min(v):.2f}", flush=True)
        for (load, key), v in ms.items():
            lines.append(f"sph_threads_{case}_{load}_{key}: {v:.3f} ms")
        for load in ("quiet", "loaded"):
            lines.append(f"sph_threads_{case}_speedup_{load}: {ms[load, '1'] / ms[load, 'default']:.3f} x")
    print(f"sph_threads_default: {default} threads")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
