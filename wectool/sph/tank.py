"""SPH tanks sized from the scene: model no more than the scene needs.

Radiation tank (calm water; the study's Case130/Case063): depth 1.5 m, square plan
7.2 m x 7.2 m with periodic sides, the float at the centre, quadratic velocity damping
within 0.60 m of the sides and 0.20 m of the bottom. The float only heaves and the
problem is axisymmetric, so only the quarter x, y in [0, L] (L = 3.6 m) is simulated,
with symmetry planes at x = 0 and y = 0. A periodic full tank [-L, L] that is even about
x = 0 is also even about x = L (f(L + s) = f(-L + s) = f(L - s)), so the periodic sides
become symmetry planes at x = L and y = L too: four mirror planes and a floor; no walls.
The body's fluid load on the quarter is scaled by 1/fraction (fraction = 1/4).

2D (x-z) variants (fraction 1/2, symmetry at x = 0 and x = L) serve fast tests.

The still-water level is z = 0 for the weakly compressible fluid at rest: the fluid lattice
is filled to the uncompressed height H whose hydrostatic compression (Tait,
p = rho0*g*(mass above)) gives depth D,  D = 7/(6a)*((1 + a*H)^(6/7) - 1), a = 7g/c0^2,
and the floor is moved by less than dp/2 so that the column holds a whole number of layers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import SceneError
from .bodies import RigidBody, hull_shape
from .damping import DampingZone
from .generator import Case, layers_for, lattice
from .neighbours import Symmetry
from .runner import Simulation
from .settings import Settings

RADIATION_DEPTH, RADIATION_PLAN = 1.5, 7.2  # [m], the study's tank
SIDE_DAMPING, BOTTOM_DAMPING = 0.60, 0.20  # [m]


@dataclass
class Tank:
    """Everything a :class:`Simulation` of a tank needs, plus what it contains."""

    case: Case
    settings: Settings
    domain: tuple
    symmetry: list = field(default_factory=list)
    periodic: list = field(default_factory=list)
    hooks: list = field(default_factory=list)
    probes: list = field(default_factory=list)
    bodies: list = field(default_factory=list)
    description: str = ""

    def simulation(self) -> Simulation:
        return Simulation(self.case, self.settings, domain=self.domain, periodic=self.periodic,
                          symmetry=self.symmetry, hooks=self.bodies + self.hooks, probes=self.probes)

    @property
    def particles(self) -> tuple:
        """(fluid, boundary) particle counts."""
        nf = sum(len(f[0]) for f in self.case.fluid)
        return nf, sum(len(g[0]) for g in self.case.groups.values())


def compressed_height(a: float, h: float) -> float:
    """Height [m] of a Tait fluid column at rest whose uncompressed height is h [m]."""
    return 7.0 / (6.0 * a) * ((1.0 + a * h) ** (6.0 / 7.0) - 1.0)


def uncompressed_height(a: float, depth: float) -> float:
    """Inverse of :func:`compressed_height`."""
    return ((1.0 + 6.0 * a * depth / 7.0) ** (7.0 / 6.0) - 1.0) / a


def still_water(settings: Settings, depth: float, lo_xy, hi_xy, solid=None, top: float = 0.0):
    """Fluid at rest over [lo_xy, hi_xy] whose free surface settles at z = 0, its floor and
    the particles of a solid standing in it, all on one lattice (spacing dp everywhere
    across the fluid-solid contact, as in DualSPHysics' GenCase; the mDBC ghosts carry
    the exact geometry).

    The lattice is the uncompressed one; a point at lattice height z sits, once the fluid is
    compressed hydrostatically, at zc = z_f + C(s - z_f) - C(s - z) (C:
    :func:`compressed_height`, s the uncompressed surface; zc = z - s above it). Fluid and
    solid are told apart at zc; the fluid is returned uncompressed (the generator compresses
    it for the hydrostatic ``surface`` s), the solid's particles at zc. ``top`` [m]: highest
    solid point to generate. Returns a dict: fluid, surface, floor, floor_ghost, solid,
    solid_ghost, z_floor.
    """
    s, dim = settings, settings.dim
    dp = s.dp
    a = 7.0 * s.gravity / s.sound_speed(depth) ** 2
    n_layers = max(2, round(uncompressed_height(a, depth) / dp))
    z_f = -compressed_height(a, n_layers * dp)
    surface = z_f + n_layers * dp
    origin = (0.0, 0.0, z_f)
    thick = layers_for(s.h, dp)
    pts = lattice((lo_xy[0], lo_xy[1], z_f), (hi_xy[0], hi_xy[1], max(surface, surface + top)), dp, dim, origin)
    zc = pts.copy()
    below = pts[:, 2] <= surface
    zc[:, 2] = np.where(below, z_f + compressed_height(a, surface - z_f)
                        - compressed_height(a, np.maximum(surface - pts[:, 2], 0.0)), pts[:, 2] - surface)
    out = {"surface": surface, "z_floor": z_f}
    if solid is not None:
        d = solid.sdf(zc)
        inside = (d < 0) & (d > -thick)
        out["solid"] = zc[inside]
        ghost = 2.0 * (solid.closest_surface(zc[inside]) - zc[inside])
        if dim == 2:
            ghost[:, 1] = 0.0
        out["solid_ghost"] = ghost
        fluid = below & (d >= 0)
    else:
        fluid = below
    out["fluid"] = pts[fluid]
    floor = lattice((lo_xy[0], lo_xy[1], z_f - thick), (hi_xy[0], hi_xy[1], z_f), dp, dim, origin)
    ghost = np.zeros_like(floor)
    ghost[:, 2] = 2.0 * (z_f - floor[:, 2])
    out["floor"], out["floor_ghost"] = floor, ghost
    return out


def calm_tank(settings: Settings, depth: float, half_width: float, *, body_shape=None,
              body: RigidBody | None = None, side_damping: float = SIDE_DAMPING,
              bottom_damping: float = BOTTOM_DAMPING, headroom: float = 0.5) -> Tank:
    """A calm-water tank, mirrored at x = 0 and x = L (and y = 0, y = L in 3D), L =
    ``half_width`` rounded to whole dp, with a floor at depth ``depth`` [m] and, if given,
    a body of shape ``body_shape`` (generator shape: sdf, closest_surface, bounds) driven by
    ``body`` (its group name, mass and DOFs). Damping zones: ``side_damping`` [m] inside
    x = L (and y = L), ``bottom_damping`` [m] above the floor."""
    s = settings
    dim, dp = s.dim, s.dp
    if half_width < 4 * dp or depth < 4 * dp:
        raise SceneError("sph.dp", f"{dp:g} m is too coarse for a tank {2 * half_width:g} m wide and "
                         f"{depth:g} m deep (need at least 4 particles across each)")
    length = round(half_width / dp) * dp
    hi_xy = (length, length if dim == 3 else 0.0)
    top = 0.0 if body_shape is None else max(float(_top(body_shape)), 0.0) + dp
    w = still_water(s, depth, (0.0, 0.0), hi_xy, solid=body_shape, top=top)
    case = Case(dim=dim, dp=dp)
    case.add_boundary("floor", w["floor"], w["floor_ghost"])
    bodies = []
    if body_shape is not None:
        if len(w["solid"]) == 0:
            raise SceneError("sph.dp", f"{dp:g} m is too coarse for the body: no particle inside its hull")
        case.add_boundary(body.group, w["solid"], w["solid_ghost"])
        bodies.append(body)
    case.add_fluid(w["fluid"], surface=w["surface"])
    symmetry = [Symmetry(0, 0.0, 1), Symmetry(0, length, -1)]
    if dim == 3:
        symmetry += [Symmetry(1, 0.0, 1), Symmetry(1, length, -1)]
    margin, thick, z_f = 4.0 * s.h, layers_for(s.h, dp), w["z_floor"]
    lo = np.array([-margin, -margin if dim == 3 else 0.0, z_f - thick - margin])
    hi = np.array([length + margin, (length + margin) if dim == 3 else 0.0, top + headroom + margin])
    hooks = damping_hooks(s, length, z_f, side_damping, bottom_damping)
    nf, nb = len(w["fluid"]), sum(len(g[0]) for g in case.groups.values())
    desc = (f"{dim}D calm tank, {'quarter' if dim == 3 else 'half'} domain x{', y' if dim == 3 else ''} "
            f"in [0, {length:g}] m (symmetry planes), depth {-z_f:.4g} m, dp = {dp:g} m: "
            f"{nf} fluid + {nb} boundary particles")
    return Tank(case, s, (lo, hi), symmetry=symmetry, hooks=hooks, bodies=bodies, description=desc)


def _top(shape) -> float:
    if hasattr(shape, "bounds"):
        return shape.bounds()[1][2]
    from .generator import _bbox

    return _bbox(shape)[1][2]


def radiation_tank(device, settings: Settings, *, forces=(), initial_heave: float = 0.0,
                   depth: float = RADIATION_DEPTH, plan: float = RADIATION_PLAN,
                   side_damping: float = SIDE_DAMPING, bottom_damping: float = BOTTOM_DAMPING) -> Tank:
    """The study's radiation tank (quarter domain, see the module doc) with the Device's
    float at the centre, heave only, raised by ``initial_heave`` [m] at the start, driven by
    ``forces`` (PTO objects with force(t, z, v))."""
    if settings.dim != 3:
        raise SceneError("sph.dim", "the radiation tank of an axisymmetric float is 3D (quarter domain)")
    if device.dofs != ("heave",):
        raise SceneError("device.dofs", f"{list(device.dofs)}: the quarter-domain radiation tank "
                         "represents a heave-only float")
    if plan / 2 <= device.hull.max_radius + side_damping:
        raise SceneError("tank.plan", f"{plan:g} m leaves no undamped water around a float of radius "
                         f"{device.hull.max_radius:g} m")
    offset = (0.0, 0.0, float(initial_heave))
    shape = hull_shape(device.hull, offset)
    body = RigidBody.from_device(device, "body", offset=offset, forces=forces, fraction=0.25)
    tank = calm_tank(settings, depth, plan / 2, body_shape=shape, body=body,
                     side_damping=side_damping, bottom_damping=bottom_damping)
    tank.description = f"radiation tank ({device.name}): " + tank.description
    return tank


def damping_hooks(settings: Settings, length: float, z_floor: float, side: float, bottom: float) -> list:
    """Quadratic velocity damping (:class:`damping.DampingZone`) within ``side`` [m] of the
    outer sides (x = L, and y = L in 3D) and ``bottom`` [m] of the floor."""
    zones = []
    if side > 0:
        for axis in range(2 if settings.dim == 3 else 1):
            origin, normal = np.zeros(3), np.zeros(3)
            origin[axis], normal[axis] = length - side, 1.0
            zones.append(DampingZone(tuple(origin), tuple(normal), side))
    if bottom > 0:
        zones.append(DampingZone((0.0, 0.0, z_floor + bottom), (0.0, 0.0, -1.0), bottom))
    return zones


def estimate(sim: Simulation, duration: float, steps: int = 10) -> dict:
    """Time ``steps`` steps of ``sim`` (after compilation) and extrapolate to ``duration`` [s]:
    particles, dt [s], steps, particle-steps/s and estimated wall time [s]."""
    import time

    sim.step()  # compiles the kernels on a first run
    t0, s0, w0 = time.perf_counter(), sim.t, sim.steps
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - t0
    dt = (sim.t - s0) / (sim.steps - w0)
    n_steps = math.ceil(max(duration - sim.t, 0.0) / dt)
    rate = sim.particles.n * steps / wall
    return {"particles": sim.particles.n, "dt": dt, "steps": n_steps,
            "particle_steps_per_s": rate, "wall_s": n_steps * wall / steps}
