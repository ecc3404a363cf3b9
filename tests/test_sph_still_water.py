"""Still water with mDBC walls: hydrostatic pressure, rest, exact mass, flat surface."""

import math

import numpy as np
import pytest

from wectool import sph

from sph_cases import speeds, tank_case


def settle(dim, dp, length, depth, t_end, width=None, **kw):
    case, s = tank_case(dim, dp, length, depth, width=width, **kw)
    w = 0.0 if dim == 2 else (width or length) / 2
    zs = np.array([0.1, 0.3, 0.5, 0.7]) * depth
    xs = np.linspace(0.25, 0.75, 3) * length
    probes = [sph.Probe(f"p{k}", "pressure", (length / 2, w, z)) for k, z in enumerate(zs)]
    probes += [sph.Probe(f"eta{k}", "elevation", (x, w, 0)) for k, x in enumerate(xs)]
    sim = sph.Simulation(case, s, probes=probes)
    mass0, n0 = sim.particles.mass * sim.particles.nf, sim.particles.nf
    sim.run(t_end - 0.25, progress=False)
    rows, vmax = [], []

    def record(sim):
        rows.append(sim.sample())
        vmax.append(speeds(sim).max())

    sim.run(t_end, progress=False, callback=record)  # the last 0.25 s: average out sound waves
    mean = {k: np.mean([r[k] for r in rows], axis=0) for k in rows[0]}
    eta = np.array([mean[f"eta{k}"][0] for k in range(len(xs))])
    surface = eta.mean()
    p_err = [mean[f"p{k}"][0] / (s.rho0 * s.gravity * (surface - z)) - 1 for k, z in enumerate(zs)]
    return dict(p_err=np.array(p_err), vmax=max(vmax) / math.sqrt(s.gravity * depth),
                eta=eta, depth=depth, dp=dp, n=(n0, sim.particles.nf),
                mass=(mass0, sim.particles.mass * sim.particles.nf))


def check(r):
    assert np.all(np.abs(r["p_err"]) < 0.02), r["p_err"]
    assert r["vmax"] < 0.01, r["vmax"]
    assert r["n"][0] == r["n"][1] and r["mass"][0] == r["mass"][1]  # no particle lost: exact
    assert np.ptp(r["eta"]) < r["dp"] / 2, r["eta"]
    assert abs(r["eta"].mean() - r["depth"]) < r["dp"] / 2


def test_still_water_2d_small():
    check(settle(2, 0.02, 0.4, 0.3, 4.0))


@pytest.mark.slow
def test_still_water_2d_1m_5s():
    """Measured (dp = 2.5 cm, 40 layers, ~5 min): pressure within 0.96 %, residual speed
    0.90 % of sqrt(g*h), surface flat to 0.3 mm. With the linearised Fourtakas hydrostatic
    term the speed stayed at 1.2-1.3 % (the diffusion kept driving the column)."""
    check(settle(2, 0.025, 1.0, 1.0, 5.0))


@pytest.mark.slow
def test_still_water_3d():
    """1 m deep, 0.4 m x 0.2 m tank (walls on all four sides, 25 layers at dp = 4 cm).
    Measured: pressure within 0.65 % (0.98 % one probe above the floor with the linearised
    Fourtakas term), residual speed 0.45 % of sqrt(g*h), surface flat to 0.5 mm; ~5 min of
    CPU, 15-20 min at load 3-7 (the boundary-heavy narrow tank makes mDBC the main cost).
    The earlier, shallower check (0.4 x 0.4 x 0.3 m, dp = 3 cm, 10 layers, 3 s) still misses:
    -3.8 % one dp above the floor, +2.3 % 3 dp below the surface (both probes within 2h of
    the floor or surface, where the probe's kernel average is one-sided), speed 1.9 %."""
    check(settle(3, 0.04, 0.4, 1.0, 5.0, width=0.2))
