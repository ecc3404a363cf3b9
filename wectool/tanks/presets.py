"""The WaveBot tanks as general tank specs: a scene's test turned into a :class:`TankSpec`.

Radiation tank (calm water; the study's Case130/Case063, and free decay): depth 1.5 m,
square plan 7.2 m x 7.2 m with periodic sides, the float at the centre, quadratic velocity
damping within 0.60 m of the sides and 0.20 m of the bottom. The float only heaves and the
problem is axisymmetric, so only the quarter x, y in [0, L] (L = 3.6 m) is simulated, with
mirrors at x = 0 and y = 0. A periodic full tank [-L, L] that is even about x = 0 is also
even about x = L (f(L + s) = f(-L + s) = f(L - s)), so the periodic sides become mirrors at
x = L and y = L too: four mirrors and a floor; no walls. The float is a quarter body (its
fluid load scaled by 4).

Axisymmetric (r-z) radiation tank (chosen by :mod:`wectool.tanks.options` for a hull of
revolution heaving in calm water): the meridian r in [0, R] of a cylindrical tank whose
outer wall (a mirror) stands behind a radial damping zone. Its defaults differ from the
square tank's because a circular wall focuses what it reflects back onto the float: with
R = 3.6 m and 0.6 m of damping, Case130's heave is 43 % of the linear prediction (dp =
0.05 m, 10 s); with R = 7.2 m and 2.4 m of damping (0.6 wavelength at 0.6 Hz) the
reflections are gone for twice the particles of the small tank, still ~1/50 of the quarter
domain's work. No bottom damping: the BEM's finite-depth floor reflects, and a damping layer
under the float drains the flow there (a void forms at its top edge).

Wave tank (Case004 fixed, Case149 free with its PTO): halved by a mirror y = 0 along the
wave direction, piston (first order + AWAS) at x = 0, the float one wavelength down-wave,
a 1:2 beach from half a wavelength behind it with a damping zone over half a wavelength,
and the periodic sides of the study's 5.23 m wide tank a mirror at y = width/2 with a
damping strip of the transverse velocity.

All of them fill the pre-compressed lattice (``fill = "compressed"``, :mod:`wectool.tanks.fill`):
the still water settles at z = 0 and the floor lies within dp/2 of the depth.
"""

from __future__ import annotations

import math

import numpy as np

from wectool.domain.errors import SceneError
from wectool.domain.hull import AxisymmetricHull
from wectool.sph.bodies import hull_shape, shape_bounds
from wectool.sph.settings import Settings
from wectool.tanks.fill import floor_height
from wectool.tanks.general import general_tank
from wectool.tanks.spec import (
    BedSpec,
    BodySpec,
    DampingSpec,
    GaugeSpec,
    PtoSpec,
    TankSpec,
    WavemakerSpec,
)
from wectool.tanks.tank import Tank

RADIATION_DEPTH, RADIATION_PLAN = 1.5, 7.2  # [m], the study's tank
SIDE_DAMPING, BOTTOM_DAMPING = 0.60, 0.20  # [m]
# the study's wave-tank width [m], and the strip [m] that damps the transverse velocity at
# its side (the mirror plane y = width/2). The float's scattered waves stand between the
# float and the mirror with their v_y node at the plane, where a strip narrower than a
# quarter wavelength barely acts: with 0.40 m (the study's periodic-side strip) they come
# back and Case004's quick-preset force is 359 N against 291 N from the BEM (+23 %, window
# 7.7-12 s); with 1.2 m, a third of the 3.7 m wavelength, 294.3 N (+1.2 %). The incident
# wave has no v_y and passes.
WAVE_WIDTH, TRANSVERSE_DAMPING = 5.23, 1.20
# axisymmetric radiation tank: (diameter, side damping, bottom damping) [m]; see the module doc
AXISYMMETRIC_TANK = (14.4, 2.4, 0.0)
HEADROOM = 0.5  # [m] of domain above the calm tank's highest solid


def calm_spec(settings: Settings, depth: float, half_width: float, *, top: float = 0.0,
              side_damping: float = SIDE_DAMPING, bottom_damping: float = BOTTOM_DAMPING, bodies=(),
              device=None) -> TankSpec:
    """A calm tank mirrored at x = 0 and x = L (and y = 0, y = L in 3D; the r-z meridian
    with ``settings.axisymmetric``), L = ``half_width`` rounded to whole dp, floor at
    ``depth`` [m], lid ``top`` + 0.5 m. Damping zones (:class:`~wectool.sph.damping.DampingZone`,
    quadratic) ``side_damping`` [m] inside x = L (and y = L) and ``bottom_damping`` [m]
    above the floor. A side zone damps only the velocity normal to its side (the radiated
    waves' horizontal orbital velocity, which carries their energy flux): damping the
    vertical velocity too in a zone that ends on the floor turns the hydrostatic settling of
    the fluid into a jet along the floor at the zone's edge (0.07 m/s after 0.9 s of still
    water at dp = 0.05 m; 0.004 m/s with the normal component only). ``bodies``: BodySpecs
    (of shape "device": ``device``'s hull)."""
    s = settings
    dim, dp = s.dim, s.dp
    if half_width < 4 * dp or depth < 4 * dp:
        raise SceneError("sph.dp", f"{dp:g} m is too coarse for a tank {2 * half_width:g} m wide and "
                         f"{depth:g} m deep (need at least 4 particles across each)")
    length = round(half_width / dp) * dp
    zones = []
    if side_damping > 0:
        for axis in range(2 if dim == 3 else 1):
            origin, normal = np.zeros(3), np.zeros(3)
            origin[axis], normal[axis] = length - side_damping, 1.0
            zones.append(DampingSpec(tuple(origin), tuple(normal), side_damping, factor=tuple(normal)))
    if bottom_damping > 0:
        zones.append(DampingSpec((0.0, 0.0, floor_height(s, depth) + bottom_damping), (0.0, 0.0, -1.0),
                                 bottom_damping))
    mirror = ("x_lo", "x_hi") + (("y_lo", "y_hi") if dim == 3 else ())
    return TankSpec(dim=dim, length=length, depth=depth, width=length if dim == 3 else 0.0,
                    wall_height=top + HEADROOM, fill="compressed", mirror=mirror, axisymmetric=s.axisymmetric,
                    damping=tuple(zones), bodies=tuple(bodies), device=device)


def calm_tank(settings: Settings, depth: float, half_width: float, *, body_shape=None, body=None,
              side_damping: float = SIDE_DAMPING, bottom_damping: float = BOTTOM_DAMPING) -> Tank:
    """:func:`calm_spec` built with a body the caller makes (``body_shape``: a generator
    shape, ``body``: its RigidBody, whose fraction the caller sets), or none."""
    top = 0.0 if body_shape is None else max(float(shape_bounds(body_shape)[1][2]), 0.0) + settings.dp
    spec = calm_spec(settings, depth, half_width, top=top, side_damping=side_damping, bottom_damping=bottom_damping)
    return general_tank(spec, settings, () if body_shape is None else ((body_shape, body),))


def radiation_spec(device, settings: Settings, *, force=None, pto=None, initial_heave: float = 0.0,
                   depth: float = RADIATION_DEPTH, plan: float | None = None, side_damping: float | None = None,
                   bottom_damping: float | None = None) -> TankSpec:
    """The study's radiation tank with the Device's float (group "body") at the centre
    (quarter domain, or with ``settings.axisymmetric`` the r-z meridian of a cylindrical tank
    of radius plan/2), heave only, raised by ``initial_heave`` [m] at the start, driven by
    ``force`` (a prescribed force signal) and ``pto``; see the module doc."""
    axi = settings.axisymmetric
    defaults = AXISYMMETRIC_TANK if axi else (RADIATION_PLAN, SIDE_DAMPING, BOTTOM_DAMPING)
    plan, side_damping, bottom_damping = (d if v is None else v for v, d in
                                          zip((plan, side_damping, bottom_damping), defaults))
    if settings.dim != 3 and not axi:
        raise SceneError("sph.dim", "the radiation tank is 3D (quarter domain) or axisymmetric (r-z)")
    if tuple(device.dofs) != ("heave",):
        raise SceneError("device.dofs", f"{list(device.dofs)}: the radiation tank (quarter domain "
                         "or axisymmetric) represents a heave-only float")
    if axi and not isinstance(device.hull, AxisymmetricHull):
        raise SceneError("sph.mode", "an axisymmetric tank needs a hull of revolution; this one is a mesh")
    if plan / 2 <= device.hull.max_radius + side_damping:
        raise SceneError("tank.plan", f"{plan:g} m leaves no undamped water around a float of radius "
                         f"{device.hull.max_radius:g} m")
    offset = (0.0, 0.0, float(initial_heave))
    top = max(float(shape_bounds(hull_shape(device.hull, offset))[1][2]), 0.0) + settings.dp
    body = BodySpec(name="body", shape="device", position=(0.0, 0.0, 0.0), dofs=("heave",), offset=offset,
                    force=force, pto=_pto_spec(pto))
    return calm_spec(settings, depth, plan / 2, top=top, side_damping=side_damping, bottom_damping=bottom_damping,
                     bodies=(body,), device=device)


def _pto_spec(pto):
    """A PIController (a scene's [pto]) as the spec's PtoSpec."""
    from wectool.domain.control import PIController

    if pto is None:
        return None
    if not isinstance(pto, PIController):
        raise SceneError("pto", f"{type(pto).__name__}: the WaveBot tanks take the PI law (a scene's [pto])")
    return PtoSpec("pi", pto.k_pto, pto.b_pto, pto.max_force)


def wave_spec(device, wave, settings: Settings, *, force=None, pto=None, fixed: bool = False,
              width: float = WAVE_WIDTH, strip: float = TRANSVERSE_DAMPING, beach_slope: float = 0.5,
              absorb: bool = True, ramp: float | None = None) -> TankSpec:
    """The study's wave tank, halved by a mirror y = 0 along the wave direction.

    Layout (x down-wave, L = wavelength of the peak component, h = ``wave.depth``):
    piston (first order + AWAS) with its face at x = 0; the float (group "body") centred at
    x_b = L, one wavelength down-wave; beach toe at x_t = x_b + R + L/2 (R: float radius), a
    1:``1/beach_slope`` slope up to above the crests with a damping zone (x and z
    velocities) over L/2 from the toe; the periodic sides of the full tank (``width``, 5.23
    m in the study) become a mirror at y = width/2 with a ``strip`` [m] wide damping strip
    of the transverse velocity and the elevation gauge "eta_side" at its inner edge abreast
    of the float. The wave's phase is referenced at the float (x = x_b), as in the fast
    model. ``fixed``: the float is held at its design position (its force is measured);
    otherwise it heaves under ``force`` and ``pto``.
    """
    from wectool.domain.waves import IrregularWave, RegularWave, wavenumber
    from wectool.sph.wavemaker import Piston

    s, dp = settings, settings.dp
    if s.dim != 3:
        raise SceneError("sph.dim", "the wave tank of a float is 3D (half domain)")
    depth = wave.depth
    if not math.isfinite(depth):
        raise SceneError("tank.depth", "the SPH wave tank needs a finite depth")
    if not isinstance(wave, (RegularWave, IrregularWave)):
        raise SceneError("waves", f"{type(wave).__name__}: expected a regular or irregular wave")
    pad = Piston.from_wave("piston", wave)
    peak = int(np.argmax(np.abs(pad.amplitude)))
    length = 2 * math.pi / float(wavenumber(pad.omega, depth, wave.g)[peak])
    period = 2 * math.pi / float(pad.omega[peak])

    def snap(x):
        return dp * round(x / dp)

    x_b = snap(length)
    half = snap(width / 2)
    x_toe = snap(x_b + device.hull.max_radius + 0.5 * length)
    top = snap(max(device.hull.z_top, 4.0 * pad.crest) + 2 * dp)
    x_end = snap(x_toe + (depth + top) / beach_slope)
    maker = WavemakerSpec(wave=wave, position=0.0, ramp=2.0 * period if ramp is None else ramp, absorb=absorb,
                          reference=x_b)
    zones = (DampingSpec((x_toe, 0.0, 0.0), (1.0, 0.0, 0.0), 0.5 * length, factor=(1.0, 0.0, 1.0)),
             DampingSpec((0.0, half - strip, 0.0), (0.0, 1.0, 0.0), strip, factor=(0.0, 1.0, 0.0)))
    body = BodySpec(name="body", shape="device", position=(x_b, 0.0, 0.0), dofs=() if fixed else ("heave",),
                    force=None if fixed else force, pto=None if fixed else _pto_spec(pto))
    return TankSpec(dim=3, length=x_end, depth=depth, width=half, wall_height=top, fill="compressed",
                    mirror=("y_lo", "y_hi"), beach=BedSpec(slope=beach_slope, toe=x_toe), damping=zones,
                    wavemaker=maker, bodies=(body,),
                    gauges=(GaugeSpec("eta_side", "elevation", (x_b, half - strip, 0.0)),), device=device)


def wavebot_depth(scene) -> float:
    """Water depth [m] of a WaveBot scene's tank: the scene's, or in deep water the radiation
    tank's 1.5 m (a wave tank needs a finite depth)."""
    if not math.isinf(scene.depth):
        return scene.depth
    if scene.test in ("forced_radiation", "free_decay"):
        return RADIATION_DEPTH
    raise SceneError("tank.depth", "the SPH wave tank needs a finite depth (the study: 2 m)")


def wavebot_spec(scene, settings: Settings) -> TankSpec:
    """The spec of a WaveBot scene (test forced_radiation, free_decay: the radiation tank at
    :func:`wavebot_depth`; fixed_body_waves, moving_body_waves: the wave tank), its float
    carrying the scene's force and PTO."""
    if scene.test in ("forced_radiation", "free_decay"):
        return radiation_spec(scene.device, settings, force=scene.force, pto=scene.pto,
                              initial_heave=scene.run.initial_heave, depth=wavebot_depth(scene))
    wavebot_depth(scene)
    return wave_spec(scene.device, scene.waves, settings, force=scene.force, pto=scene.pto,
                     fixed=scene.test == "fixed_body_waves", ramp=scene.run.ramp_time or None)
