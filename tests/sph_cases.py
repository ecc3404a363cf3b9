"""Small 2D/3D SPH cases shared by the SPH tests (tanks, columns, sloshing)."""

from __future__ import annotations

import numpy as np

from wectool import sph


def tank_case(dim, dp, length, depth, wall=None, width=None, **settings):
    """Still water of ``depth`` in a box tank [0, length] (x) (x [0, width] in 3D)."""
    s = sph.Settings(dim=dim, dp=dp, **settings)
    w = 0.0 if dim == 2 else (width or length)
    case = sph.Case(dim, dp)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (length, w, depth)), dp, dim), surface=depth)
    case.add_boundary("tank", *sph.tank((0, 0, 0), (length, w, wall or 1.5 * depth), dp, dim,
                                        sph.layers_for(s.h, dp)))
    return case, s


def dambreak_case(dp, **settings):
    """Koshizuka & Oka (1996): 1 m x 2 m column at the left wall of a 4 m tank."""
    s = sph.Settings(dim=2, dp=dp, **settings)
    t = sph.layers_for(s.h, dp)
    case = sph.Case(2, dp)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (1.0, 0, 2.0)), dp, 2), surface=2.0)
    case.add_boundary("tank", *sph.tank((0, 0, 0), (4.0, 0, 2.5), dp, 2, t))
    domain = ((-t - 0.2, 0, -t - 0.2), (4 + t + 0.2, 0, 4.0))
    return case, s, domain


def speeds(sim) -> np.ndarray:
    p = sim.particles
    return np.sqrt((p.vel[:, p.fluid] ** 2).sum(axis=0))
