"""First-mode standing wave in a closed 2D tank: period against omega^2 = g*k*tanh(k*h)."""

import math

import numpy as np
from sph_cases import tank_case

from wectool import sph


def test_standing_wave_period():
    length, depth, dp, a = 0.4, 0.2, 0.0125, 0.008
    case, s = tank_case(2, dp, length, depth)
    k = math.pi / length
    omega = math.sqrt(s.gravity * k * math.tanh(k * depth))
    pts = case.fluid[0][0]
    x, z = pts[:, 0], pts[:, 2]
    # linear mode with eta = a*sin(omega*t)*cos(k*x): flat surface, velocity at its maximum
    u = -a * omega * np.cosh(k * z) / math.sinh(k * depth) * np.sin(k * x)
    w = a * omega * np.sinh(k * z) / math.sinh(k * depth) * np.cos(k * x)
    case.fluid[0] = (pts, np.column_stack([u, 0 * u, w]), depth)
    sim = sph.Simulation(case, s)
    t, xc = [], []

    def record(sim):
        t.append(sim.t)
        xc.append(sim.particles.pos[0, sim.particles.fluid].mean())

    period = 2 * math.pi / omega
    sim.run(2.3 * period, progress=False, callback=record)
    t, xc = np.array(t), np.array(xc) - np.mean(xc)
    # the centre of mass moves as sin(omega*t): its zero crossings are half a period apart
    s0, s1 = xc[:-1], xc[1:]
    i = np.flatnonzero((s0 > 0) != (s1 > 0))
    crossings = t[i] - s0[i] * (t[i + 1] - t[i]) / (s1[i] - s0[i])
    measured = 2 * np.mean(np.diff(crossings))
    assert len(crossings) >= 4
    assert abs(measured / period - 1) < 0.02, (measured, period)
