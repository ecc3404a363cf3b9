"""Quasi-static heave stiffness of a float in the axisymmetric (r-z) SPH tank.

A float of revolution with the WaveBot's waterline radius (0.88 m) is held in a calm r-z
tank (the validation settings of :func:`axisymmetric_wavebot_settings`), moved slowly
(a half-cosine over ``ramp`` s) to each heave offset dz of a list and held there for
``hold`` s; the same float is also run held at z = 0 from the same settled state. The
fluid force of the moved run less the held run's (the still tank's slow drift cancels),
averaged over the second half of each hold (at least one period of the tank's first
sloshing mode, ~2 s), is compared with the exact hydrostatic rise of the hull
(wectool.domain.hull, exact frusta) in the closed tank,

    dF = rho*g*(V(dz - eta) - V(0)),   eta*A_tank = V(dz - eta) - V(0)

(eta: the level's rise), rho*g*A_wp*dz*(1 + A_wp/(A_tank - A_wp)) for small dz. The
pressure of the fluid rings within one smoothing length of the hull's wetted surface (and
more than h below the level) is compared with rho*g*(eta - z). The same bench runs the 3D
quarter tank (``dim=3``: x, y in [0, L] with mirrors on all four sides, the float a quarter
body, h/dp 2.12 as in r-z) for comparison at coarse dp. SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wectool.domain.device import Device, float_device, wavebot
from wectool.domain.hull import AxisymmetricHull

RADIUS = 0.88  # waterline radius of every hull [m]
HULLS = ("cylinder", "wavebot", "cone", "sphere")


def hull_device(name: str) -> Device:
    """The float ``name``, waterline radius RADIUS at z = 0: ``cylinder`` (draft 0.3 m),
    ``wavebot`` (wectool.domain.device.wavebot), ``cone`` (45 degrees, r = 0.88 + z, apex
    0.88 m down) or ``sphere`` (radius 0.88 m, centre on the waterline, 48 chords)."""
    if name == "cylinder":
        return float_device(RADIUS, 0.3, 0.0, RADIUS, mass=1.0, name="cylinder")
    if name == "wavebot":
        return wavebot()
    if name == "cone":
        top = 0.2
        return Device(AxisymmetricHull(np.array([(0.0, top), (RADIUS + top, top), (0.0, -RADIUS)]), "cone"),
                      mass=1.0, name="cone")
    if name == "sphere":
        a = np.linspace(0.5 * math.pi, -0.5 * math.pi, 49)
        profile = np.column_stack([RADIUS * np.cos(a), RADIUS * np.sin(a)])
        profile[0, 0] = profile[-1, 0] = 0.0
        return Device(AxisymmetricHull(profile, "sphere"), mass=1.0, name="sphere")
    raise ValueError(f"hull {name!r}: choose from {', '.join(HULLS)}")


def hydrostatic_rise(hull, dz: float, tank_area: float, rho: float, g: float) -> float:
    """Exact rise [N] of the buoyancy of ``hull`` moved by dz [m] in a closed tank of plan
    area ``tank_area`` [m^2] (fixed point of the level's rise eta, see the module doc)."""
    v0, eta = hull.submerged_volume(0.0), 0.0
    for _ in range(50):
        eta = (hull.submerged_volume(dz - eta) - v0) / tank_area
    return rho * g * (hull.submerged_volume(dz - eta) - v0)


def axisymmetric_wavebot_settings(dp: float, depth: float = 1.5):
    """r-z Settings at ``dp`` (rounded to the WaveBot's waterline, as the tanks do) with the
    quick preset's h, shifting and free-slip walls, ``depth`` [m] of water."""
    from wectool import sph
    from wectool.sph.axisymmetric import waterline_dp
    from wectool.tanks.options import AXISYMMETRIC_PRESETS

    preset = AXISYMMETRIC_PRESETS["quick"]
    return sph.Settings(dim=2, dp=waterline_dp(wavebot().hull, dp), axisymmetric=True, coefsound=10.0,
                        coefh=preset["coefh"], h_water=depth, shifting=preset["shifting"],
                        visco_bound=preset["visco_bound"])


def _profile(offsets, ramp: float, hold: float):
    """Heave z(t) [m] and dz/dt(t) [m/s]: half-cosine moves of ``ramp`` s between the
    offsets, each held for ``hold`` s."""
    legs = list(zip([0.0] + list(offsets[:-1]), offsets))

    def leg(t):
        k = min(int(t // (ramp + hold)), len(legs) - 1)
        return legs[k], min((t - k * (ramp + hold)) / ramp, 1.0)

    def z(t):
        (za, zb), x = leg(t)
        return za + (zb - za) * 0.5 * (1.0 - math.cos(math.pi * x))

    def v(t):
        (za, zb), x = leg(t)
        return 0.0 if x >= 1.0 else (zb - za) * 0.5 * math.pi / ramp * math.sin(math.pi * x)

    return z, v


def quarter_settings(axisymmetric):
    """The 3D quarter-tank Settings that match the r-z ``axisymmetric`` ones: the same dp,
    h (h/dp 2.12: coefh*sqrt(2/3) in 3D), sound speed, shifting and walls."""
    from wectool import sph

    a = axisymmetric
    return sph.Settings(dim=3, dp=a.dp, coefsound=a.coefsound, coefh=a.coefh * math.sqrt(2.0 / 3.0),
                        h_water=a.h_water, shifting=a.shifting, visco_bound=a.visco_bound)


def _force_series(dev, settings, offsets, ramp, hold, radius, depth):
    """(t, heave force of the whole float) after 1 s of settling, the float moved through
    ``offsets`` [m]; the Simulation at the end and the load at rest."""
    from wectool.sph.bodies import RigidBody, hull_shape
    from wectool.tanks.presets import calm_tank

    z, v = _profile(offsets, ramp, hold)
    share = 0.25 if settings.dim == 3 else 1.0  # the quarter tank holds a quarter of the float
    body = RigidBody.from_device(dev, "body", dofs=("heave",), fraction=share, prescribed=(
        lambda t: np.array([0.0, 0.0, z(t)]), lambda t: np.array([0.0, 0.0, v(t)])))
    sim = calm_tank(settings, depth, radius, body_shape=hull_shape(dev.hull), body=body).simulation()
    sim.settle(1.0)
    ts, fs = [], []
    while sim.t < len(offsets) * (ramp + hold):
        sim.step()
        ts.append(sim.t)
        fs.append(sim.forces["body"][2] / share)
    return np.array(ts), np.array(fs), sim, sim.settled_forces["body"][2] / share


def _hold_means(t, f, n: int, ramp: float, hold: float) -> np.ndarray:
    """Mean of f over the second half of each of the n holds."""
    k = np.floor(t / (ramp + hold)).astype(int)
    late = t - k * (ramp + hold) > ramp + 0.5 * hold
    return np.array([np.mean(f[late & (k == i)]) for i in range(n)])


def hull_pressure_ratio(sim, dev, dz: float) -> float:
    """Mean p/(rho*g*(eta - z)) of the fluid rings within h of the wetted hull (the float at
    heave dz [m]) and more than h below the level eta (kernel-sum elevation 1 m outside
    the waterline)."""
    from wectool.sph.output import Probe, sample
    from wectool.sph.physics import pressure

    s, p = sim.settings, sim.particles
    eta = float(sample(sim, [Probe("eta", "elevation", (RADIUS + 1.0, 0.0, 0.0))])["eta"][0])
    x, z = np.hypot(p.pos[0, p.nb:], p.pos[1, p.nb:]), p.pos[2, p.nb:]  # the radius (y = 0 in r-z)
    wall = dev.hull.radius_at(np.clip(z - dz, -dev.hull.draft, dev.hull.z_top))
    bottom = dz - dev.hull.draft
    near = (((z < bottom) & (z > bottom - s.h) & (x < wall))
            | ((z >= bottom) & (x >= wall) & (x < wall + s.h))) & (z < eta - s.h)
    if not near.any():
        raise ValueError(f"dp {s.dp:g} m: no fluid ring within h of the hull below the level less h")
    ratio = pressure(p.rho[p.nb:][near], s, sim.c0) / (s.rho0 * s.gravity * (eta - z[near]))
    return float(np.mean(ratio))


@dataclass
class Stiffness:
    """One hull at one dp: offsets [m], force rise of the SPH float and the exact
    hydrostatic rise [N] at each, their ratio, the hull pressure ratio at the last offset,
    the load at rest over rho*g*V(0), dp used [m], and the series (t [s], force of the
    moved float less the held one's, exact hydrostatic rise at the moved float's heave [N],
    every 20th step)."""

    offsets: np.ndarray
    rise: np.ndarray
    exact: np.ndarray
    pressure_ratio: float
    rest_ratio: float
    dp: float
    series: tuple

    @property
    def ratio(self) -> np.ndarray:
        return self.rise / self.exact


def measure(hull: str, dp: float, offsets=(-0.5,), ramp: float = 2.0, hold: float = 4.0,
            radius: float = 3.6, depth: float = 1.5, shifting: bool = True, dim: int = 2) -> Stiffness:
    """Quasi-static stiffness of hull ``hull`` (:data:`HULLS`) at ``dp`` [m] (rounded to
    the waterline), heave ``offsets`` in units of dp, in an r-z tank of ``radius`` and
    ``depth`` [m] (``dim=3``: the 3D quarter tank of half-width ``radius``), particle
    shifting as the presets (or off): see the module doc."""
    if dim not in (2, 3):
        raise ValueError(f"dim {dim!r}: 2 (the r-z tank) or 3 (the 3D quarter tank)")
    dev = hull_device(hull)
    s = axisymmetric_wavebot_settings(dp, depth)
    if not shifting:
        s.shifting = 0.0
    if dim == 3:
        s = quarter_settings(s)
    dzs = np.array([o * s.dp for o in offsets])
    t, moved, sim, rest = _force_series(dev, s, dzs, ramp, hold, radius, depth)
    t_held, held, _, _ = _force_series(dev, s, np.zeros_like(dzs), ramp, hold, radius, depth)
    held_t = np.interp(t, t_held, held)
    rise = _hold_means(t, moved - held_t, len(dzs), ramp, hold)
    half_width = round(radius / s.dp) * s.dp
    tank_area = (2.0 * half_width) ** 2 if dim == 3 else math.pi * half_width**2
    exact = np.array([hydrostatic_rise(dev.hull, dz, tank_area, s.rho0, s.gravity) for dz in dzs])
    buoyancy = s.rho0 * s.gravity * dev.hull.submerged_volume(0.0)
    z, _ = _profile(dzs, ramp, hold)
    t = t[::20]
    along = np.array([hydrostatic_rise(dev.hull, z(ti), tank_area, s.rho0, s.gravity) for ti in t])
    return Stiffness(dzs, rise, exact, hull_pressure_ratio(sim, dev, dzs[-1]), rest / buoyancy, s.dp,
                     (t, moved[::20] - held_t[::20], along))
