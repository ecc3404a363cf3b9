"""2D dam break (Koshizuka & Oka 1996): surge front against the experiment, no time shift."""


import numpy as np
import pytest

from wectool import sph
from wectool.metrics import index_of_agreement
from wectool.validation import references

from sph_cases import dambreak_case


def experiment():
    data = references.koshizuka_oka_1996_dambreak()
    return data[data[:, 1] < 3.95]  # the front must still be inside the 4 m tank


def fronts(dp, times, **settings):
    case, s, domain = dambreak_case(dp, **settings)
    sim = sph.Simulation(case, s, domain=domain)
    out = []
    for t in times:
        sim.run(t, progress=False)
        out.append(sim.particles.pos[0, sim.particles.fluid].max())
    return np.array(out)


@pytest.mark.parametrize("integrator,boundary", [("symplectic", "mdbc"), ("verlet", "dbc")])
def test_dambreak_front_coarse(integrator, boundary):
    ref = experiment()
    x = fronts(0.05, ref[:, 0], integrator=integrator, boundary=boundary)
    assert index_of_agreement(x, ref[:, 1]) >= 0.80
    assert np.all(x >= ref[:, 1] - 0.1)  # an instant release leads the gate opening


@pytest.mark.slow
def test_dambreak_front_converges():
    ref = experiment()
    x1, x2 = fronts(0.01, ref[:, 0]), fronts(0.02, ref[:, 0])
    assert index_of_agreement(x1, ref[:, 1]) >= 0.80
    assert np.max(np.abs(x1 - x2)) <= 0.02 * 4.0
