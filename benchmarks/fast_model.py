"""Speed and accuracy of the fast model (WaveBot, heave).

1. Cummins with state-space radiation and the Case149 PI PTO in a regular wave,
   1000 s simulated: real-time factor (numba compile excluded: one warm-up run first).
2. Gain grid 1000 x 1000 (k_pto x b_pto) over 50 frequencies of a JONSWAP sea state:
   5e7 absorbed-power evaluations.
3. Closed-loop stability verdict (Routh array on the characteristic polynomial) for every
   point of that grid.
Accuracy alongside: Cummins steady state vs the frequency domain (Case130), state-space fit
error.

Hydro data: --hydro FILE, --bem (the project's BEM, deep water), else the analytic
WaveBot-like model of tests/conftest.py (exact Kramers-Kronig pair).

    python benchmarks/fast_model.py [--quick] [--bem | --hydro FILE]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import wectool
from wectool.domain.control import PIController
from wectool.domain.hydro import HydroData
from wectool.domain.metrics import harmonic_fit
from wectool.domain.signals import MonochromaticForce
from wectool.domain.waves import RegularWave
from wectool.fast.cummins import Cummins
from wectool.fast.frequency import FrequencyModel
from wectool.fast.gains import gain_power, stability_grid
from wectool.hybrid.speedaccuracy import best_of


def _hydro(args, device):
    if args.hydro:
        return HydroData.load(args.hydro), args.hydro
    if args.bem:
        import math

        from wectool.bem import solve

        t0 = time.perf_counter()
        hydro = solve(device, 2 * np.pi * np.linspace(0.1, 1.6, 31), depth=math.inf, panel_size=0.08)
        return hydro, f"wectool.bem, deep water, 31 frequencies 0.1-1.6 Hz, 0.08 m panels ({time.perf_counter() - t0:.1f} s)"
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from conftest import analytic_hydro

    return analytic_hydro(device), "analytic test model (tests/conftest.py)"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats (the same sizes; under a minute)")
    ap.add_argument("--hydro", help="HydroData HDF5 file (default: the analytic test model)")
    ap.add_argument("--bem", action="store_true", help="use the project's BEM for the WaveBot (deep water)")
    ap.add_argument("--dt", type=float, default=0.01, help="Cummins time step [s]")
    args = ap.parse_args(argv)
    repeat = 2 if args.quick else 5

    device = wectool.wavebot()
    hydro, source = _hydro(args, device)
    print(f"hydro: {source}")
    pto = PIController(3527.0, -1754.0)
    model = FrequencyModel(device, hydro, pto=pto)
    solver = Cummins(device, hydro, pto=pto)
    wave = RegularWave(0.11, 1.58)

    # 1. Cummins real-time factor
    duration = 1000.0
    solver.run(10.0, args.dt, wave)  # compile
    t_run, ts = best_of(lambda: solver.run(duration, args.dt, wave, ramp_time=10.0), repeat)
    rtf = duration / t_run
    fd = model.response_to_wave(0.11, 1.58)
    last = ts.t >= duration - 10 * 1.58
    z_err = abs(abs(harmonic_fit(ts.t[last], ts.z[last], 1 / 1.58)) / abs(fd.z) - 1)

    # Case130 accuracy
    sig = MonochromaticForce(800.0, 0.6, ramp_time=5.0)
    free = Cummins(device, hydro)
    ts130 = free.run(100.0, args.dt, sig)
    fd130 = FrequencyModel(device, hydro).response_to_force(800.0, sig.omega)
    last = ts130.t >= 100.0 - 10 / 0.6
    amp = harmonic_fit(ts130.t[last], ts130.z[last], 0.6)
    err130 = abs(abs(amp) / abs(fd130.z) - 1)
    ph130 = abs(np.angle(amp / fd130.z))

    # 2. gain grid power, 3. stability
    k = np.linspace(-20000.0, 40000.0, 1000)
    b = np.linspace(-4000.0, 3000.0, 1000)
    w, w2f = model.spectral_excitation(0.2, 1.6, n=50)
    gain_power(model, k[:4], b[:4], w, w2f)  # compile
    t_pow, power = best_of(lambda: gain_power(model, k, b, w, w2f), repeat)
    stability_grid(model, k[:4], b[:4])
    t_stab, stable = best_of(lambda: stability_grid(model, k, b), max(1, repeat // 2))
    power[~stable] = np.nan
    i, j = np.unravel_index(np.nanargmax(power), power.shape)

    rows = [
        ("state-space radiation order", f"{solver.rad.order}", f"fit error {100 * solver.rad.error:.2f} % of max|K|"),
        ("Cummins + PI, 1000 s at dt", f"{args.dt:g} s", f"{t_run * 1e3:.1f} ms wall, {len(ts.t) - 1} RK4 steps"),
        ("  real-time factor", f"{rtf:,.0f} x", "target >= 10,000 x"),
        ("  Case149 |z| vs frequency domain", f"{100 * z_err:.3f} %", ""),
        ("Case130 |z| vs frequency domain", f"{100 * err130:.3f} %", f"phase {ph130 * 1e3:.2f} mrad"),
        ("gain grid 1000 x 1000 x 50 freq", f"{t_pow:.3f} s", f"{5e7 / t_pow:.3g} evaluations/s, target < 2 s"),
        ("stability verdict, 1e6 points", f"{t_stab:.3f} s", f"{100 * (1 - stable.mean()):.1f} % unstable, target < 10 s"),
        ("best stable gains (sea Hs 0.2 m, Tp 1.6 s)", f"k = {k[i]:.0f} N/m, b = {b[j]:.0f} N s/m",
         f"P = {power[i, j]:.3f} W"),
    ]
    width = max(len(r[0]) for r in rows)
    for name, value, note in rows:
        print(f"{name:<{width}}  {value:>28}  {note}")
    print(f"cummins_realtime_factor: {rtf:.0f} x")
    print(f"cummins_case130_amplitude_error: {100 * err130:.3f} %")
    print(f"gain_grid_power_time: {t_pow:.3f} s")
    print(f"gain_grid_stability_time: {t_stab:.3f} s")


if __name__ == "__main__":
    main()
