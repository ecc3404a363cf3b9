"""The general SPH tank: a :class:`~wectool.tanks.spec.TankSpec` built into a Simulation's parts.

An open-top box tank x in [x_lo, length] (y in [0, width] in 3D), floor z = -depth, walls up
to z = top, filled with water at rest to z = 0 in front of the piston's face (or the left
wall), all on one lattice of spacing dp (``lattice``: cell-centred or on the nodes; every
face drawn on a lattice plane gets its mDBC interface on the drawn surface, see
:mod:`wectool.sph.generator`). With a piston (:class:`~wectool.sph.wavemaker.Piston`, first
order, optional AWAS) the left wall stands behind the face by the boundary thickness, the
paddle's largest excursion and 2 dp (x_lo). A beach (:class:`~wectool.sph.damping.Slope` or
``Polyline``) rises to the walls' top at the end wall; damping zones, bodies
(:class:`~wectool.sph.bodies.RigidBody`, fixed or floating in their DOFs, with a spring-damper
or PI PTO in heave) and gauges (:class:`~wectool.sph.output.Probe`) are as the spec says.
Boundary groups, in order: "tank", "piston", "beach", then one per body (its name).
The fluid is hydrostatic (Tait) for the surface z = 0 (:func:`wectool.sph.generator.hydrostatic`).
It is the same scene the public API builds by hand (examples/box2d_waves.py).

Mirror sides (``spec.mirror``) are symmetry planes (:class:`~wectool.sph.neighbours.Symmetry`)
instead of walls; a body they cut is simulated in part and its fluid load scaled by
1/fraction. ``fill = "compressed"`` cuts fluid, floor, piston block, beach and bodies from the
one pre-compressed lattice of :mod:`wectool.tanks.fill` (the surface settles at z = 0 and the
floor lies within dp/2 of -depth); such a tank has no walls: the y sides are mirrors, x_lo is
the piston block (reaching back to x_lo) or a mirror, x_hi is the beach (reaching the walls'
top there) or a mirror, and the Simulation's domain is the tank's box plus 4 h. ``axisymmetric``:
the 2D tank is the r-z meridian (x = r) of a cylindrical tank, its axis the mirror x_lo.
The WaveBot tanks are such specs (:mod:`wectool.tanks.presets`).
"""

from __future__ import annotations

import math

import numpy as np

from wectool.domain.errors import SceneError
from wectool.sph.bodies import RigidBody, spring_damper
from wectool.sph.damping import DampingZone, Polyline, Slope, beach
from wectool.sph.generator import (
    Box,
    Case,
    fluid_fill,
    layers_for,
    paddle_layers,
    solid_layers,
    tank_walls,
)
from wectool.sph.neighbours import Symmetry
from wectool.sph.output import Probe
from wectool.sph.settings import Settings
from wectool.sph.wavemaker import Piston
from wectool.tanks.fill import still_water
from wectool.tanks.spec import (
    SIDE_PLANES,
    BodySpec,
    TankSpec,
    bed_height,
    body_fraction,
    body_geometry,
    check_layout,
    water_start,
)
from wectool.tanks.tank import Tank


def wave_piston(spec: TankSpec) -> Piston | None:
    """The spec's piston (group "piston"), ramped over two peak periods unless told, the
    wave's phases given at x = ``reference`` (default its face): a_n(face) = a_n exp(i k_n
    (reference - face))."""
    w = spec.wavemaker
    if w is None:
        return None
    wave = w.wave
    period = getattr(wave, "period", None) or wave.tp
    pad = Piston.from_wave("piston", wave, x0=w.position, ramp=2.0 * period if w.ramp is None else w.ramp,
                           absorb=w.absorb)
    if w.reference is not None:
        pad = Piston("piston", w.position, pad.omega, pad.amplitude * np.exp(1j * pad.k * (w.reference - w.position)),
                     pad.depth, absorb=w.absorb, ramp=pad.ramp, g=pad.g)
    return pad


def _forces(body: BodySpec) -> tuple:
    """The body's prescribed force signal, then its PTO."""
    forces = () if body.force is None else (body.force,)
    if body.pto is None:
        return forces
    p = body.pto
    if p.law == "spring_damper":
        return forces + (spring_damper(p.a, p.b, p.max_force),)
    from wectool.domain.control import PIController

    return forces + (PIController(k_pto=p.a, b_pto=p.b, max_force=p.max_force),)


def rigid_body(body: BodySpec, spec: TankSpec, settings: Settings) -> RigidBody:
    """The hook of a body: a Device's mass properties (shape "device" without density or
    mass), else its lattice cells' at its density or scaled to its mass, each overridden by
    a given centre of gravity or inertia; its share cut by mirrors (:func:`body_fraction`)."""
    kw = {"forces": _forces(body), "offset": np.asarray(body.offset, float), "fraction": body_fraction(body, spec)}
    if body.shape == "device" and body.density is None and body.mass is None:
        return RigidBody.from_device(spec.device, body.name, position=body.position, dofs=body.dofs, **kw)
    return RigidBody.from_shape(body.name, body_geometry(body, spec), settings.dp, spec.dim, density=body.density,
                                mass=body.mass, center_of_gravity=body.center_of_gravity, inertia=body.inertia,
                                dofs=body.dofs, centring=spec.lattice, gravity=settings.gravity, **kw)


def symmetry_planes(spec: TankSpec) -> list:
    """The mirror sides as Symmetry planes (x_lo, x_hi, y_lo, y_hi in that order)."""
    return [Symmetry(SIDE_PLANES[m][0], spec.plane(m), SIDE_PLANES[m][1])
            for m in ("x_lo", "x_hi", "y_lo", "y_hi") if m in spec.mirror]


def _simulated(points, planes) -> np.ndarray:
    """Mask of the points on the simulated side of every mirror plane."""
    keep = np.ones(len(points), bool)
    for p in planes:
        keep &= p.side * (points[:, p.axis] - p.position) > 0
    return keep


def general_tank(spec: TankSpec, settings: Settings, extra_bodies=()) -> Tank:
    """The :class:`~wectool.tanks.tank.Tank` of a spec (see the module doc).
    ``extra_bodies``: (shape, RigidBody) pairs a caller builds itself (a prescribed motion,
    say), placed after the spec's bodies, their group the RigidBody's."""
    s, dim, dp = settings, spec.dim, settings.dp
    if s.dim != dim:
        raise SceneError("sph.tank.dim", f"{dim}; the settings are {s.dim}D")
    if s.axisymmetric != spec.axisymmetric:
        raise SceneError("sph.tank.axisymmetric", f"{spec.axisymmetric}; the settings say {s.axisymmetric}")
    if spec.depth < 4 * dp or spec.length < 8 * dp or (dim == 3 and spec.width < 4 * dp):
        raise SceneError("sph.dp", f"{dp:g} m is too coarse for the tank (at least 4 particles over the depth "
                         "and the width, 8 along it)")
    check_layout(spec)
    thick = layers_for(s.h, dp)
    top, y_hi, x0 = spec.top, spec.width if dim == 3 else 0.0, water_start(spec)
    piston = wave_piston(spec)
    # room behind the face: the boundary, the stroke (twice with the AWAS correction) and 2 dp
    stroke = 0.0 if piston is None else (2.0 if spec.wavemaker.absorb else 1.0) * piston.max_excursion
    x_lo = x0 if piston is None else x0 - dp * math.ceil((thick + stroke + 2 * dp) / dp)
    bed = None
    if spec.beach is not None:
        b = spec.beach
        bed = Polyline(b.points) if b.points is not None else Slope(toe_x=b.toe, toe_z=-spec.depth, slope=b.slope)
    shapes = [(body.name, body_geometry(body, spec, displaced=True)) for body in spec.bodies]
    shapes += [(rb.group, shape) for shape, rb in extra_bodies]
    planes = symmetry_planes(spec)
    build = _compressed if spec.fill == "compressed" else _hydrostatic
    case, z_floor = build(spec, s, piston, x_lo, bed, shapes, planes)
    for name, _ in shapes:
        if len(case.groups[name][0]) == 0:
            raise SceneError("sph.dp", f"{dp:g} m is too coarse for body {name!r}: no particle inside it")
    bodies = [rigid_body(body, spec, s) for body in spec.bodies] + [rb for _, rb in extra_bodies]
    hooks = [] if piston is None else [piston]
    hooks += [DampingZone(z.origin, z.direction, z.length, rate=z.rate, factor=z.factor) for z in spec.damping]
    probes = [Probe(g.name, g.kind, g.position) for g in spec.gauges]
    domain = None
    if spec.fill == "compressed":
        margin = 4.0 * s.h
        domain = (np.array([x_lo - margin, -margin if dim == 3 else 0.0, z_floor - thick - margin]),
                  np.array([spec.length + margin, y_hi + margin if dim == 3 else 0.0, top + margin]))
    nf, nb = len(case.fluid[0][0]), sum(len(g[0]) for g in case.groups.values())
    axis = "r" if spec.axisymmetric else "x"
    plan = f"{axis} in [{x_lo:.3g}, {spec.length:g}] m" + (f", y in [0, {spec.width:g}] m" if dim == 3 else "")
    kind = "r-z (axisymmetric)" if spec.axisymmetric else f"{dim}D"
    desc = (f"{kind} tank {plan}, depth {-z_floor:.4g} m" + (", piston" if piston else "")
            + (", beach" if spec.beach else "") + (f", mirrors {'/'.join(spec.mirror)}" if spec.mirror else "")
            + f", {len(bodies)} bod{'y' if len(bodies) == 1 else 'ies'}, "
            f"{len(probes)} gauge{'' if len(probes) == 1 else 's'}, dp = {dp:g} m: {nf} fluid + {nb} boundary particles")
    recorded = [rb for rb, b in zip(bodies, spec.bodies) if b.record] + [rb for _, rb in extra_bodies]
    return Tank(case, s, domain, symmetry=planes, hooks=hooks, probes=probes, bodies=bodies, description=desc,
                recorded=recorded)


def _hydrostatic(spec, s, piston, x_lo, bed, shapes, planes):
    """Walls, piston, beach and bodies in their own layers; water on the lattice with
    hydrostatic density for the surface z = 0. Returns (case, z of the floor)."""
    dim, dp, c = spec.dim, s.dp, spec.lattice
    thick, top, y_hi, x0 = layers_for(s.h, dp), spec.top, spec.width if dim == 3 else 0.0, water_start(spec)
    case = Case(dim=dim, dp=dp)

    def add(name, pts, ghost):
        keep = _simulated(pts, planes)
        case.add_boundary(name, pts[keep], ghost[keep])

    add("tank", *tank_walls((x_lo, 0.0, -spec.depth), (spec.length, y_hi, top), dp, dim, thick, c))
    if piston is not None:
        add("piston", *paddle_layers(x0, -spec.depth, top, dp, dim, thick, y_range=(0.0, y_hi), centring=c))
    solids = []
    if bed is not None:
        add("beach", *beach(bed, spec.length, top, dp, dim, thick, y_range=(0.0, y_hi), centring=c))
        solids.append(bed)
    for name, shape in shapes:
        add(name, *solid_layers(shape, dp, dim, thick, centring=c))
        solids.append(shape)
    water = Box((x0, 0.0, -spec.depth), (spec.length, y_hi, 0.0))
    case.add_fluid(fluid_fill(water, dp, dim, exclude=solids, centring=c), surface=0.0)
    return case, -spec.depth


def _compressed(spec, s, piston, x_lo, bed, shapes, planes):
    """Everything cut from the pre-compressed lattice (:func:`wectool.tanks.fill.still_water`);
    the floor under the beach where it lies a boundary thickness above it is left out.
    Returns (case, z of the floor)."""
    dim, dp = spec.dim, s.dp
    thick, top, y_hi, x0 = layers_for(s.h, dp), spec.top, spec.width if dim == 3 else 0.0, water_start(spec)
    need = {"y_lo", "y_hi"} - set(spec.mirror) if dim == 3 else set()
    if need:
        raise SceneError("sph.tank.mirror", f"fill = 'compressed' has no side walls: {sorted(need)} must be mirrors")
    if piston is None and "x_lo" not in spec.mirror:
        raise SceneError("sph.tank.mirror", "fill = 'compressed' closes x_lo by the piston or a mirror")
    if "x_hi" not in spec.mirror and (bed is None or float(bed_height(spec, [spec.length])[0]) < top - dp):
        raise SceneError("sph.tank.mirror", "fill = 'compressed' closes x_hi by a mirror or a beach that reaches the "
                         f"walls' top ({top:g} m) at the end x = {spec.length:g} m")
    solids = []
    if piston is not None:  # the paddle block behind the face
        solids.append(Box((x_lo - 10.0, -10.0 - y_hi, -spec.depth - 10.0), (x0, 10.0 + 2 * y_hi, top + 10.0)))
    solids += [shape for _, shape in shapes]
    if bed is not None:
        solids.append(bed)
    w = still_water(s, spec.depth, (x_lo, 0.0), (spec.length, y_hi), solids=solids, top=top)
    parts = list(w["solids"])
    case = Case(dim=dim, dp=dp)
    floor, ghost = w["floor"], w["floor_ghost"]
    if bed is not None:  # the beach covers the floor where it is a boundary thickness above it
        seen = bed_height(spec, floor[:, 0] - dp) + spec.depth < thick
        floor, ghost = floor[seen], ghost[seen]
    case.add_boundary("tank", floor, ghost)
    if piston is not None:
        case.add_boundary("piston", *parts.pop(0))
    bodies = [parts.pop(0) for _ in shapes]
    if bed is not None:
        case.add_boundary("beach", *parts.pop(0))
    for (name, _), (pts, g) in zip(shapes, bodies):
        case.add_boundary(name, pts, g)
    case.add_fluid(w["fluid"], surface=w["surface"])
    return case, w["z_floor"]
