"""Speed and accuracy of wectool.bem on the WaveBot heave problem (radiation + diffraction).

For a sequence of panel sizes: seconds per frequency (wall and process CPU) in deep water
and in 2 m depth, with the rotational symmetry and (for the smaller meshes) without it,
and the largest relative deviation of A33 and B33 over the band from the finest mesh.
Then the headline figures: 51 frequencies 0.2-1.2 Hz at the coarsest mesh converged to
1 % (deep and 2 m), the compile cost, and the heave resonance in deep, 2 m and 1.5 m water.

    python benchmarks/bem.py [--quick] [--no-compile-check]

Timings include the mesh and the frequency-independent Rankine integrals, not numba
compilation (a warm-up call runs first; the compile cost is measured in a fresh process
with an empty numba cache). Process CPU time is printed beside wall time, which other
processes on the same cores inflate.

Last lines, ``name: value unit``: ``bem_wavebot_{deep,depth2m}_<N>freq_{wall,cpu}`` [s] for
the converged mesh, ``bem_converged_panels``, ``bem_converged_dA33_deep`` and ``..._dB33_deep``
(its deviation from the finest mesh [%]), ``bem_cold_compile`` [s] and
``bem_wavebot_resonance_<depth>`` [Hz].
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import wectool
from wectool.bem import heave_resonance, solve


def timed(dev, om, **kw):
    t0, c0 = time.perf_counter(), time.process_time()
    hd = solve(dev, om, infinite_frequency=False, **kw)
    return hd, time.perf_counter() - t0, time.process_time() - c0


def max_dev(a, ref):
    return float(np.max(np.abs(a / ref - 1)))


def compile_cost() -> float:
    """Seconds for a first tiny solve in a fresh interpreter with an empty numba cache."""
    code = ("import time, numpy as np, wectool; from wectool.bem import solve; t=time.perf_counter(); "
            "solve(wectool.wavebot(), [3.0], panel_size=0.3, n_theta=8); "
            "solve(wectool.wavebot(), [3.0], depth=2.0, panel_size=0.3, n_theta=8); print(time.perf_counter()-t)")
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer meshes and frequencies (under a minute)")
    ap.add_argument("--no-compile-check", action="store_true",
                    help="skip the cold-compile measurement (always skipped with --quick)")
    args = ap.parse_args(argv)
    args.no_compile_check |= args.quick

    dev = wectool.wavebot()
    n_freq = 11 if args.quick else 51
    om = 2 * np.pi * np.linspace(0.2, 1.2, n_freq)
    sizes = [0.2, 0.1, 0.05] if args.quick else [0.2, 0.14, 0.1, 0.07, 0.06, 0.05, 0.035]
    finest = 0.035 if args.quick else 0.03
    dense_max = 0.2 if args.quick else 0.14  # no-symmetry runs (dense P x P) for sizes >= this
    solve(dev, om[:2], panel_size=0.3)  # warm-up: load the numba cache and the Green table
    solve(dev, om[:2], depth=2.0, panel_size=0.3)

    refs = {d: timed(dev, om, depth=d, panel_size=finest)[0] for d in (math.inf, 2.0)}
    print(f"WaveBot heave, {n_freq} frequencies 0.2-1.2 Hz; deviations from the finest mesh "
          f"(panel size {finest} m, {refs[math.inf].mesh['panels']} panels)")
    head = (f"{'size [m]':>8} {'panels':>7} {'strip':>5} {'sect':>4} | {'deep s/f':>8} {'cpu s/f':>8} "
            f"{'dA33':>7} {'dB33':>7} | {'2 m s/f':>8} {'cpu s/f':>8} {'dA33':>7} {'dB33':>7} | {'no-sym s/f':>10}")
    print(head)
    print("-" * len(head))
    rows = {}
    for ps in sizes:
        row = {}
        for d in (math.inf, 2.0):
            hd, wall, cpu = timed(dev, om, depth=d, panel_size=ps)
            A, B, _, _ = hd.heave()
            Ar, Br, _, _ = refs[d].heave()
            row[d] = (wall / n_freq, cpu / n_freq, max_dev(A, Ar), max_dev(B, Br), hd, wall, cpu)
        dense = ""
        if ps >= dense_max:
            _, wall, _ = timed(dev, om[:3], panel_size=ps, symmetry=False)
            dense = f"{wall / 3:10.3f}"
        rows[ps] = row
        hd = row[math.inf][4]
        print(f"{ps:8.3f} {hd.mesh['panels']:7d} {hd.mesh['strip_panels']:5d} {hd.mesh['sectors']:4d} | "
              + " | ".join(f"{r[0]:8.4f} {r[1]:8.4f} {100 * r[2]:6.2f}% {100 * r[3]:6.2f}%" for r in (row[math.inf], row[2.0]))
              + f" | {dense:>10}")

    ok = [max(rows[ps][math.inf][2:4] + rows[ps][2.0][2:4]) < 0.01 for ps in sizes]
    # the coarsest mesh that, like every finer one, is within 1 % of the finest
    conv = next((ps for k, ps in enumerate(sizes) if all(ok[k:])), sizes[-1])
    deep, fin = rows[conv][math.inf], rows[conv][2.0]
    res = {}
    for d in (math.inf, 2.0, 1.5):
        hd = deep[4] if d == math.inf else (fin[4] if d == 2.0 else timed(dev, om, depth=1.5, panel_size=conv)[0])
        res[d] = heave_resonance(hd, 858.0)
    print(f"\nconverged mesh (it and all finer ones within 1 % of the finest in A33, B33, deep and 2 m): "
          f"panel size {conv} m, "
          f"{deep[4].mesh['panels']} panels ({deep[4].mesh['strip_panels']} per sector x {deep[4].mesh['sectors']} sectors)")
    for d, r in res.items():
        label = "deep" if d == math.inf else f"{d:g} m"
        print(f"  heave resonance {label}: {r[0]:.4f} Hz (undamped sqrt(K/(M+A))/2pi = {r[1]:.4f} Hz, A33 = {r[2]:.1f} kg)")
    if not args.no_compile_check:
        cc = compile_cost()
    print()
    print(f"bem_wavebot_deep_{n_freq}freq_wall: {deep[5]:.3f} s")
    print(f"bem_wavebot_deep_{n_freq}freq_cpu: {deep[6]:.3f} s")
    print(f"bem_wavebot_depth2m_{n_freq}freq_wall: {fin[5]:.3f} s")
    print(f"bem_wavebot_depth2m_{n_freq}freq_cpu: {fin[6]:.3f} s")
    print(f"bem_converged_panels: {deep[4].mesh['panels']} panels")
    print(f"bem_converged_dA33_deep: {100 * deep[2]:.2f} %")
    print(f"bem_converged_dB33_deep: {100 * deep[3]:.2f} %")
    if not args.no_compile_check:
        print(f"bem_cold_compile: {cc:.1f} s")
    for d, r in res.items():
        label = "deep" if d == math.inf else f"{d:g}m".replace(".", "p")
        print(f"bem_wavebot_resonance_{label}: {r[0]:.4f} Hz")
    return 0


if __name__ == "__main__":
    sys.exit(main())
