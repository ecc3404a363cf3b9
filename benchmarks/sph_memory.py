"""Memory of an SPH scene run: the figures behind the resource guard of `wectool run`
(wectool.tanks.resources.BASE_MEMORY, BYTES_PER_PARTICLE).

Each case runs in a fresh process: the study's radiation tank (WaveBot, 3D quarter
domain, four mirror planes) is built at dp and stepped 3 times (after a first process
has filled numba's cache); the process's peak resident set (ru_maxrss) is recorded with
its particle count. Bytes per particle = the
slope of peak RSS against particles between the two resolutions; the base = the peak
RSS with the kernels loaded minus slope x particles.

    python benchmarks/sph_memory.py            # dp 0.1 and 0.06 m (27k, 112k particles)
    python benchmarks/sph_memory.py --quick    # dp 0.15 and 0.1 m
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = """
import json, resource, sys
import numba
numba.set_num_threads(1)
from wectool import wavebot
from wectool.sph.settings import Settings
from wectool.tanks.general import general_tank
from wectool.tanks.presets import radiation_spec
settings = Settings(dim=3, dp=float(sys.argv[1]), coefsound=3.0, h_water=1.5)
sim = general_tank(radiation_spec(wavebot(), settings), settings).simulation()
for _ in range(3):
    sim.step()
print(json.dumps({"n": sim.particles.n, "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))
"""


def measure(dp: float) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, str(dp)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="coarser resolutions, under half a minute")
    args = ap.parse_args(argv)
    dps = (0.15, 0.1) if args.quick else (0.1, 0.06)
    measure(0.3)  # compiles the kernels into numba's cache (compiling costs RSS of its own)
    rows = [dict(dp=dp, **measure(dp)) for dp in dps]
    for r in rows:
        print(f"dp = {r['dp']:g} m: {r['n']} particles, peak RSS {r['rss'] / 1e6:.1f} MB")
    (a, b) = rows
    slope = (b["rss"] - a["rss"]) / (b["n"] - a["n"])
    print(f"sph_memory_per_particle_radiation: {slope:.0f} B")
    print(f"sph_memory_base: {(a['rss'] - slope * a['n']) / 1e6:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
