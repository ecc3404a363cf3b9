"""Quasi-static heave stiffness of floats in the axisymmetric (r-z) SPH tank.

Each case (hull, dp) is wectool.validation.rz_stiffness.measure: the float moved slowly to
each heave offset and held, its fluid force less that of the same float held at z = 0,
against the exact hydrostatic rise of the hull (wectool.domain.hull) in the closed tank;
also the pressure of the fluid within h of the wetted hull against rho*g*depth, and the
load at rest against the exact buoyancy rho*g*V(0). Hulls: cylinder (draft 0.3 m),
WaveBot, a 45-degree cone and a sphere, all of waterline radius 0.88 m; tank radius 3.6 m,
1.5 m deep, the presets' h/dp 2.12 and shifting.

    python benchmarks/axisymmetric_stiffness.py --quick     # cylinder and WaveBot, dp 0.08 m, offset -dp/2
    python benchmarks/axisymmetric_stiffness.py             # dp 0.08, 0.0489, 0.03 m, offsets -dp/4, -dp/2, +dp/2
    python benchmarks/axisymmetric_stiffness.py --hull wavebot --dp 0.0489 --tank-radius 7.2 --no-shifting
    python benchmarks/axisymmetric_stiffness.py --3d --quick --dp 0.1    # the same in the 3D quarter tank

Lines ``name: value``: ``rz_stiffness_ratio_<hull>_<dp>`` (force rise over the exact
hydrostatic rise at the last offset), ``rz_hull_pressure_ratio_<hull>_<dp>`` (mean
p/(rho*g*depth)) and ``rz_rest_load_ratio_<hull>_<dp>``; dp in mm; ``quarter3d_`` instead of ``rz_`` with
``--3d`` (the 3D quarter tank, 3.6 m x 3.6 m, mirrors on all sides, the same h/dp). A comment line before
each case gives the ratio at every offset and the case's wall time.
"""

from __future__ import annotations

import argparse
import time

from wectool.validation.rz_stiffness import HULLS, measure

QUICK_HULLS = ("cylinder", "wavebot")  # the hulls whose stiffness the tests hold to 1 %


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="cylinder and WaveBot, dp 0.08 m, offset -dp/2, 1.5 s moves, 2 s holds")
    ap.add_argument("--hull", choices=HULLS, action="append", help="hull (repeatable; default: all four, --quick: cylinder and WaveBot)")
    ap.add_argument("--dp", type=float, action="append", help="particle spacing [m] (repeatable)")
    ap.add_argument("--offsets", type=float, nargs="+", help="heave offsets in units of dp")
    ap.add_argument("--ramp", type=float, help="duration of each move [s] (default 2)")
    ap.add_argument("--hold", type=float, help="time held at each offset [s] (default 4)")
    ap.add_argument("--tank-radius", type=float, default=3.6, help="r-z tank radius [m] (default 3.6)")
    ap.add_argument("--depth", type=float, default=1.5, help="water depth [m] (default 1.5)")
    ap.add_argument("--no-shifting", action="store_true", help="particle shifting off")
    ap.add_argument("--3d", dest="three_d", action="store_true",
                    help="the 3D quarter tank of half-width --tank-radius instead of r-z (minutes per case at dp 0.1 m)")
    a = ap.parse_args(argv)
    mode = "quarter3d" if a.three_d else "rz"
    dps = a.dp or ([0.08] if a.quick else [0.08, 0.0489, 0.03])
    offsets = a.offsets or ([-0.5] if a.quick else [-0.25, -0.5, 0.5])
    ramp = a.ramp or (1.5 if a.quick else 2.0)
    hold = a.hold or (2.0 if a.quick else 4.0)
    for dp in dps:
        for hull in a.hull or (QUICK_HULLS if a.quick else HULLS):
            t0 = time.perf_counter()
            r = measure(hull, dp, offsets, ramp, hold, a.tank_radius, a.depth, not a.no_shifting, 3 if a.three_d else 2)
            tag = f"{hull}_{r.dp * 1e3:.1f}mm"
            each = ", ".join(f"{o:+g} dp: {x:.4f}" for o, x in zip(offsets, r.ratio))
            print(f"# {hull}, dp {r.dp:.4g} m: {each}; {time.perf_counter() - t0:.0f} s", flush=True)
            print(f"{mode}_stiffness_ratio_{tag}: {r.ratio[-1]:.4f}")
            print(f"{mode}_hull_pressure_ratio_{tag}: {r.pressure_ratio:.4f}")
            print(f"{mode}_rest_load_ratio_{tag}: {r.rest_ratio:.4f}", flush=True)


if __name__ == "__main__":
    main()
