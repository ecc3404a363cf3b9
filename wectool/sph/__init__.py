"""Weakly-compressible SPH (the DualSPHysics formulation) in numba, 2D (x-z) and 3D.

Entry point for the tank builder::

    from wectool import sph
    s = sph.Settings(dim=2, dp=0.02)
    case = sph.Case(dim=2, dp=0.02)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, -1), (2, 0, 0)), s.dp, 2), surface=0.0)
    case.add_boundary("tank", *sph.tank((0, 0, -1), (2, 0, 0.5), s.dp, 2,
                                         sph.layers_for(s.h, s.dp)))
    sim = sph.Simulation(case, s, probes=[sph.Probe("p1", "pressure", (1, 0, -0.5))])
    sim.run(5.0, output="run.h5", every=0.01)
"""

from wectool.sph.boundaries import PrescribedMotion
from wectool.sph.generator import Box, Case, Cylinder, Mesh, fluid_fill, lattice, layers_for, solid_layers, tank
from wectool.sph.neighbours import Periodic, Symmetry
from wectool.sph.output import Probe
from wectool.sph.particles import Particles
from wectool.sph.runner import Simulation
from wectool.sph.settings import DAMBREAK_COEFH, WEC_COEFH, Settings


def run(case: Case, settings: Settings, t_end: float, **kwargs) -> Simulation:
    """Build a :class:`Simulation` and run it to ``t_end``; keyword arguments go to
    ``Simulation`` (domain, periodic, symmetry, hooks, probes) or ``Simulation.run``."""
    sim_keys = {"domain", "periodic", "symmetry", "hooks", "probes"}
    sim = Simulation(case, settings, **{k: v for k, v in kwargs.items() if k in sim_keys})
    return sim.run(t_end, **{k: v for k, v in kwargs.items() if k not in sim_keys})


__all__ = ["Settings", "Case", "Simulation", "run", "Box", "Cylinder", "Mesh", "fluid_fill",
           "solid_layers", "tank", "layers_for", "lattice", "Periodic", "Symmetry", "Probe",
           "PrescribedMotion", "Particles", "WEC_COEFH", "DAMBREAK_COEFH"]
