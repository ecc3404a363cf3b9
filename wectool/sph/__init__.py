"""Weakly-compressible SPH (the DualSPHysics formulation) in numba, 2D (x-z) and 3D.

A scene is a :class:`Case` (fluid fills and named boundary groups, all on one particle
lattice, cell-centred (i + 1/2)*dp or on the nodes i*dp: ``centring``), :class:`Settings`
and the hooks that move things: a :class:`Piston` or :class:`Flap` wavemaker (regular, irregular
or :func:`focused_wave` :class:`Components`), :class:`RigidBody` bodies
(fixed, forced or floating with DOF locks, a :func:`spring_damper` or
:class:`~wectool.domain.control.PIController` PTO), :class:`DampingZone` absorbers.
Beaches are :class:`Slope` or :class:`Polyline` beds (:func:`beach`); :class:`Symmetry`
and :class:`Periodic` planes cut the domain; :class:`Probe` gauges record the free-surface
elevation, pressure or velocity. A run that leaves its range of validity stops with a named
:class:`~wectool.sph.stability.Diagnosis` (what, where, when, what to change); a wave breaking
at the paddle warns with :class:`~wectool.sph.stability.PaddleWaveBreaking`.

A 2-D box (0.3 m x 0.2 m, half the density of water) heaving in piston waves over a
1:2 beach (docs/user-guide.md, "Building your own SPH scene")::

    from wectool import sph
    from wectool.domain.waves import RegularWave

    s = sph.Settings(dim=2, dp=0.05)
    depth, x_end, top = 0.4, 3.0, 0.3
    thick = sph.layers_for(s.h, s.dp)
    box = sph.Box((0.85, 0, -0.1), (1.15, 0, 0.1))  # faces on lattice planes (multiples of dp)
    slope = sph.Slope(toe_x=2.0, toe_z=-depth, slope=0.5)
    case = sph.Case(dim=2, dp=s.dp)
    case.add_boundary("tank", *sph.tank_walls((-0.2, 0, -depth), (x_end, 0, top), s.dp, 2, thick))
    case.add_boundary("piston", *sph.paddle_layers(0.0, -depth, top, s.dp, 2, thick))
    case.add_boundary("beach", *sph.beach(slope, x_end, top, s.dp, 2, thick))
    case.add_boundary("box", *sph.solid_layers(box, s.dp, 2, thick))
    water = sph.Box((0, 0, -depth), (x_end, 0, 0))
    case.add_fluid(sph.fluid_fill(water, s.dp, 2, exclude=[slope, box]), surface=0.0)
    body = sph.RigidBody.from_shape("box", box, s.dp, 2, density=500.0, dofs=("heave",),
                                    forces=[sph.spring_damper(0.0, 5.0)], record=True)
    piston = sph.Piston.from_wave("piston", RegularWave(0.01, 1.2, depth=depth), ramp=2.0)
    beach_zone = sph.DampingZone((2.0, 0, 0), (1, 0, 0), 0.6, factor=(1, 0, 1))
    sim = sph.Simulation(case, s, hooks=[piston, body, beach_zone],
                         probes=[sph.Probe("eta", "elevation", (0.5, 0, 0))])
    sim.run(0.02, progress=False)
    heave = body.series()["heave"]  # [m], one value per step
"""

from wectool.sph.bodies import (
    RigidBody,
    body_shape,
    mass_properties,
    revolved,
    spring_damper,
)
from wectool.sph.boundaries import PrescribedMotion
from wectool.sph.damping import DampingZone, Polyline, Slope, beach
from wectool.sph.generator import (
    Box,
    Case,
    Cylinder,
    Mesh,
    fluid_fill,
    lattice,
    layers_for,
    paddle_layers,
    solid_layers,
    tank_walls,
)
from wectool.sph.neighbours import Periodic, Symmetry
from wectool.sph.output import Probe
from wectool.sph.particles import Particles
from wectool.sph.runner import Simulation
from wectool.sph.settings import DAMBREAK_COEFH, WEC_COEFH, Settings
from wectool.sph.stability import (
    BodyLeftTank,
    DensityOutOfBounds,
    Diagnosis,
    NonFiniteState,
    PaddleWaveBreaking,
    ParticleLeftDomain,
    SoundSpeedExceeded,
    TimeStepCollapse,
)
from wectool.sph.wavemaker import Flap, Piston
from wectool.sph.wavetheory import Components, focused_wave


def run(case: Case, settings: Settings, t_end: float, **kwargs) -> Simulation:
    """Build a :class:`Simulation` and run it to ``t_end``; keyword arguments go to
    ``Simulation`` (domain, periodic, symmetry, hooks, probes) or ``Simulation.run``."""
    sim_keys = {"domain", "periodic", "symmetry", "hooks", "probes"}
    sim = Simulation(case, settings, **{k: v for k, v in kwargs.items() if k in sim_keys})
    return sim.run(t_end, **{k: v for k, v in kwargs.items() if k not in sim_keys})


__all__ = ["Settings", "Case", "Simulation", "run", "Box", "Cylinder", "Mesh", "revolved", "body_shape",
           "fluid_fill", "solid_layers", "tank_walls", "paddle_layers", "layers_for", "lattice", "Slope",
           "Polyline", "beach", "DampingZone", "Periodic", "Symmetry", "Probe", "PrescribedMotion", "Piston", "Flap", "Components", "focused_wave",
           "RigidBody", "mass_properties", "spring_damper", "Particles", "WEC_COEFH", "DAMBREAK_COEFH",
           "Diagnosis", "NonFiniteState", "DensityOutOfBounds", "SoundSpeedExceeded", "ParticleLeftDomain",
           "TimeStepCollapse", "BodyLeftTank", "PaddleWaveBreaking"]
