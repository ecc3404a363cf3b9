"""Speed of a design sweep: 100 WaveBot-family hulls x a 50 x 50 PI gain grid, BEM included.

Every design runs the project's BEM (axisymmetric mesh, rotational symmetry, heave
radiation + diffraction) into an empty cache, then the frequency-domain model, its
closed-loop stability verdict and the k_pto x b_pto power grid for a JONSWAP sea state
(wectool.hybrid.design.evaluate_design). The hulls: 5 radii x 5 wall drafts x 4 cone depths.

The sweep's mesh (0.1 m panels, 20 frequencies 0.2-1.2 Hz) is checked against a fine one
(0.05 m panels, 51 frequencies) on a few designs: the relative change of the best power
and of the resonance frequency is printed (it must stay at the percent level for the
coarse mesh to be the right one for sweeps).

    python benchmarks/design_sweep.py [--quick] [--executor serial|process] [--workers N]

--quick: only the timed sweep on the default executor (no serial/pool comparison, no
mesh-convergence check). Numba compilation is excluded (one warm-up design first; the
compiled kernels are cached on disk after the first run of any wectool command).
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from wectool.hybrid.design import SweepSettings, design_sweep, evaluate_design, grid_points

AXES = {"radius": np.linspace(0.7, 1.05, 5), "wall_draft": np.linspace(0.1, 0.25, 5),
        "cone_depth": np.linspace(0.3, 0.45, 4)}


def timed_sweep(settings: SweepSettings, executor: str, workers, folder: Path) -> tuple[float, dict]:
    """Wall time [s] and results of the 100-design sweep into a fresh file and BEM cache."""
    pts = grid_points(**AXES)
    s = SweepSettings(**{**settings.__dict__, "cache": str(folder / f"bem_{executor}")})
    t0 = time.perf_counter()
    res = design_sweep(pts, s, folder / f"sweep_{executor}.h5", executor=executor, workers=workers, progress=False)
    return time.perf_counter() - t0, res


def convergence(settings: SweepSettings, folder: Path) -> tuple[float, float]:
    """Largest relative change (best power, resonance) from the sweep mesh to a fine mesh."""
    fine = SweepSettings(**{**settings.__dict__, "panel_size": 0.05, "n_freq": 51, "cache": str(folder / "fine")})
    dp, df = 0.0, 0.0
    for point in ((0.7, 0.1, 0.3, 0.35, math.nan), (0.88, 0.16, 0.37, 0.35, math.nan), (1.05, 0.25, 0.45, 0.35, math.nan)):
        a, b = evaluate_design(point, settings), evaluate_design(point, fine)
        dp = max(dp, abs(a["best_power"] / b["best_power"] - 1))
        df = max(df, abs(a["resonance_hz"] / b["resonance_hz"] - 1))
    return dp, df


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="only the timed sweep on one executor")
    ap.add_argument("--executor", default="process", choices=("serial", "process"))
    ap.add_argument("--workers", type=int, default=None, help="process-pool workers (default: CPU count)")
    args = ap.parse_args(argv)
    settings = SweepSettings(panel_size=0.1, n_freq=20, nk=50, nb=50)
    n = len(grid_points(**AXES)["radius"])
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        evaluate_design((0.88, 0.16, 0.37, 0.35, math.nan), SweepSettings(**{**settings.__dict__, "cache": tmp}))
        executors = [args.executor] if args.quick else ["serial", "process"]
        walls, results = {}, {}
        for ex in executors:
            walls[ex], results[ex] = timed_sweep(settings, ex, args.workers, folder)
            print(f"{n} designs x {settings.nk} x {settings.nb} gains ({ex}, {os.cpu_count()} CPUs): "
                  f"{walls[ex]:.1f} s, {walls[ex] / n:.2f} s per design (BEM into an empty cache)", flush=True)
        if len(results) > 1:
            same = all(np.array_equal(results["serial"][k], results["process"][k], equal_nan=True)
                       for k in results["serial"])
            print(f"serial and process-pool results identical: {same}")
        best = results[executors[-1]]
        i = int(np.nanargmax(best["best_power"]))
        print(f"best design: radius {grid_points(**AXES)['radius'][i]:g} m -> {best['best_power'][i]:.3g} W")
        if not args.quick:
            dp, df = convergence(settings, folder)
            print(f"mesh 0.1 m / 20 freq vs 0.05 m / 51 freq: best power {100 * dp:.2f} %, resonance {100 * df:.2f} %")
            print(f"sweep_mesh_best_power_change: {100 * dp:.2f} %")
            print(f"sweep_mesh_resonance_change: {100 * df:.2f} %")
    for ex, w in walls.items():
        print(f"design_sweep_100x50x50_{ex}: {w:.1f} s")
    print(f"design_sweep_per_design: {walls[executors[-1]] / n:.3f} s")


if __name__ == "__main__":
    main()
