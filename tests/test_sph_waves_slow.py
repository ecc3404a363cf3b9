"""Long SPH wave checks (slow): the study's regular waves in a 2D flume at 2 m depth, and
active absorption of a wave reflected back to the paddle.

The flume resolution comes from WECTOOL_FLUME_DP [m] (default 0.04; the study used 0.01 in
2D and 0.02 in 3D); a run costs about (fluid area/dp^2)*(t_end/dt) particle-steps, and
prints its count and rate. At the default dp the incident height one wavelength from the
paddle (two-probe separation) is 3.7 % under the target for H = 0.09 m, T = 1.54 s and
4.5 % under for H = 0.11 m, T = 1.58 s, with 1.4-1.5 % reflection; the deficit is the
discretisation's (H/dp = 2.25-2.75) and shrinks slowly with dp: at dp 0.05 m the 0.11 m
wave is 5.4 % low and fails the 5 % bound.
"""

from __future__ import annotations

import math
import os
import time

import numba
import numpy as np
import pytest

from wectool.domain.waves import RegularWave, group_velocity, wavenumber
from wectool.sph.output import Probe
from wectool.sph.settings import Settings
from wectool.sph.wavemaker import Components
from wectool.tanks.flume import flume

pytestmark = pytest.mark.slow

FLUME_DP = float(os.environ.get("WECTOOL_FLUME_DP", "0.04"))


@pytest.fixture
def threads():
    """WECTOOL_SPH_THREADS (default 1: for small 2D cases the parallel launch overhead
    outweighs the gain)."""
    n = numba.get_num_threads()
    numba.set_num_threads(min(n, int(os.environ.get("WECTOOL_SPH_THREADS", "1"))))
    yield
    numba.set_num_threads(n)


@pytest.mark.parametrize("height, period", [(0.09, 1.54), (0.11, 1.58)])
def test_study_waves_in_flume(threads, height, period):
    """Target height within 5 % one wavelength from the paddle (incident height from the
    two-probe separation), reflection below 10 % with beach, damping and AWAS on."""
    wave = RegularWave(height, period, depth=2.0)
    fl = flume(wave, FLUME_DP, absorb=True, settings=Settings(dim=2, integrator="verlet"))
    L, T = fl.layout["wavelength"], fl.layout["period"]
    cg = float(group_velocity(wave.omega, 2.0))
    # the wave reflected from the damping zone (~half its length in) is back at the probes
    t_refl = fl.piston.ramp + (2 * fl.layout["x_toe"] + L - fl.layout["probe_x"][0]) / cg
    t_end = t_refl + 3 * T
    t0 = time.perf_counter()
    rec = fl.run(t_end, every=0.02)
    wall = time.perf_counter() - t0
    sim = rec["sim"]
    a = fl.analyse(rec, t_end - 3 * T, t_end)
    print(f"\nflume H={height} T={period} dp={fl.layout['dp']:.4f} n={sim.particles.n} "
          f"steps={sim.steps} t_end={t_end:.1f}s wall={wall:.0f}s "
          f"rate={sim.steps * sim.particles.n / wall:.3g} particle-steps/s")
    print("  " + " ".join(f"{k}={v:.4f}" for k, v in a.items()))
    assert a["height_incident"] == pytest.approx(height, rel=0.05)
    assert a["kr_two"] < 0.10


def _pulse_run(absorb: bool):
    """N-wave pulse in a 4 m flume (h = 0.4 m) closed by a wall; elevation and horizontal
    velocity (at mid-depth) probes at mid-flume."""
    depth, tau, t0, eta_max = 0.4, 0.4, 1.2, 0.03
    t = np.arange(0.0, 40.0, 0.01)
    x = (t - t0) / tau
    eta = eta_max / 0.42888 * x * np.exp(-x * x)
    comp = Components.from_signal(t, eta, depth, omega_max=15.0)
    fl = flume(comp, 0.025, end="wall", toe=4.0, probe_x=[2.0], ramp=0.0, absorb=absorb,
               settings=Settings(dim=2, integrator="verlet"))
    fl.probes.append(Probe("u", "velocity", (2.0, 0.0, -0.5 * depth)))
    return fl.run(8.6, every=0.02), math.sqrt(2) / tau, depth


def directional(eta, u, omega: float, depth: float, z: float):
    """Split an elevation record into waves travelling in +x and -x with the horizontal
    velocity u at height z below it: u = +-F*eta, F = g*k/omega*cosh(k(z+h))/cosh(kh)
    (linear theory at the pulse's peak frequency omega)."""
    k = float(wavenumber(omega, depth))
    f = 9.81 * k / omega * math.cosh(k * (z + depth)) / math.cosh(k * depth)
    return 0.5 * (eta + u / f), 0.5 * (eta - u / f)


def test_awas_absorbs_wave_reflected_to_paddle(threads):
    """A pulse goes to the wall and back: without absorption the paddle reflects it
    again, with AWAS it is absorbed. Paddle reflection coefficient: rms of the +x wave
    in the third passage at the probe over the rms of the -x wave in the second (the
    directions separated with the velocity probe, so dispersive tails do not count). At
    dp = 0.025 m the paddle reflects 0.85 of it without AWAS and 0.14 with it."""
    kr = {}
    for absorb in (False, True):
        rec, wp, depth = _pulse_run(absorb)
        t = rec["t"]
        up, down = directional(rec["wg1"] - rec["wg1"][0], rec["u"], wp, depth, -0.5 * depth)
        cg = float(group_velocity(wp, depth))
        c1, c2, c3 = 1.2 + 2.0 / cg, 1.2 + 6.0 / cg, 1.2 + 10.0 / cg
        half = 0.5 * (c2 - c1)

        def rms(e, c):
            s = (t > c - half) & (t < c + half)
            return math.sqrt(np.mean(e[s] ** 2))

        kr[absorb] = rms(up, c3) / rms(down, c2)
        print(f"\nAWAS={absorb}: rms +x pass 1 {rms(up, c1):.4f}, -x pass 2 {rms(down, c2):.4f}, "
              f"+x pass 3 {rms(up, c3):.4f} m; paddle Kr = {kr[absorb]:.3f}")
    assert kr[True] < 0.5 * kr[False]
    assert kr[True] < 0.35
