"""The WaveBot tanks as presets of the general tank (wectool.tanks.presets -> general_tank).

Each scene of the four WaveBot tests (forced radiation r-z and 3D quarter, free decay,
fixed float in waves, float with its PI PTO in waves) is built at a coarse dp by
``build_tank`` and checked against references that do not come from the builder: the Tait
column at rest integrated numerically (its mass is the uncompressed lattice's), the water
volume of the tank less the float's displaced volume (the hull's exact hydrostatics, scaled
by the share of the float simulated), the Device's mass and centre of gravity, the float's
waterplane radius, the mirror planes of the quarter, half and r-z domains, and the wave
tank's layout (float one wavelength from the paddle, phases referenced at it). Then the new
general-tank options (fill, mirror, axisymmetric, a body's force) as a scene file writes
them, and their validation.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wectool.domain.errors import SceneError
from wectool.domain.waves import wavenumber
from wectool.scene import load_scene, scene_from_dict
from wectool.sph.wavemaker import Piston
from wectool.tanks.geometry import build_tank
from wectool.tanks.options import options

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
RHO = 1000.0

# name: (scene file, [sph] overrides, dp [m] (None: the preset's))
CASES = {
    "case130_rz": ("case130_radiation.toml", {}, 0.05),
    "case130_quarter": ("case130_radiation.toml", {"mode": "3d"}, 0.15),
    "decay_rz": ("free_decay.toml", {}, 0.05),
    "case004_fixed": ("case004_fixed.toml", {}, 0.2),
    "case149_pto": ("case149_closed_loop.toml", {}, 0.2),
}


def _built(name):
    f, over, dp = CASES[name]
    scene = load_scene(EXAMPLES / f)
    scene.sph.update(over)
    opts = options(replace(scene, method="sph"))
    if dp is not None:
        opts = replace(opts, dp=dp)
    return scene, opts, build_tank(scene, opts)


def _layers(fluid, dp):
    """Number of lattice layers of the fluid column (its distinct heights)."""
    return len(np.unique(np.round(fluid[:, 2] / dp, 6)))


def _tait_column_mass(settings, z_floor):
    """Mass per unit area [kg/m^2] of a Tait column at rest from z = 0 down to z_floor,
    integrating dM/dz = -rho(p = g M), rho = rho0 (1 + 7 g M/(rho0 c0^2))^(1/7) (RK4)."""
    c0, g = settings.sound_speed(-z_floor), settings.gravity

    def rho(m):
        return RHO * (1.0 + 7.0 * g * m / (RHO * c0 * c0)) ** (1.0 / 7.0)

    n, m = 4000, 0.0
    h = -z_floor / n
    for _ in range(n):
        k1 = rho(m)
        k2 = rho(m + 0.5 * h * k1)
        k3 = rho(m + 0.5 * h * k2)
        k4 = rho(m + h * k3)
        m += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
    return m


@pytest.mark.parametrize("name", list(CASES))
def test_wavebot_preset_against_its_invariants(name):
    scene, opts, tank = _built(name)
    s, dp, dev = tank.settings, opts.dp, scene.device
    fluid = np.concatenate([f[0] for f in tank.case.fluid])
    floor = tank.case.groups["tank"][0]
    z_floor = float(floor[:, 2].max()) + 0.5 * dp  # the floor's top layer lies dp/2 below it
    depth = 1.5 if scene.waves is None else scene.depth
    # the floor within dp/2 of the depth; the compressed column's Tait mass is the lattice's
    assert abs(z_floor + depth) <= 0.5 * dp + 1e-12
    layers = _layers(fluid, dp)
    assert _tait_column_mass(s, z_floor) == pytest.approx(RHO * layers * dp, rel=1e-7)
    assert float(fluid[:, 2].max()) == pytest.approx(z_floor + (layers - 0.5) * dp, abs=1e-9)

    planes = [(p.axis, p.position, p.side) for p in tank.symmetry]
    everything = np.concatenate([fluid] + [g[0] for g in tank.case.groups.values()])
    for axis, pos, side in planes:  # every particle on the simulated side of every mirror
        assert np.all(side * (everything[:, axis] - pos) > 0)
    (body,) = tank.bodies
    hull = tank.case.groups["body"][0]
    radius = dev.hull.max_radius
    assert body.mass == dev.mass
    offset = (0.0, 0.0, scene.run.initial_heave)
    if scene.waves is None:
        length = round((7.2 if s.axisymmetric else 3.6) / dp) * dp
        share = 1.0 if s.axisymmetric else 0.25
        expect = [(0, 0.0, 1), (0, length, -1)] + ([] if s.axisymmetric else [(1, 0.0, 1), (1, length, -1)])
        assert planes == [(a, pytest.approx(p), d) for a, p, d in expect]
        assert body.fraction == share and body.dofs == ("heave",)
        assert body.center_of_gravity == pytest.approx(dev.center_of_gravity)
        assert body.forces == tuple(f for f in (scene.force,) if f is not None)
        # water: the lattice's uncompressed volume is the column height times the plan less
        # the float's displaced volume (its share); r-z: each particle a ring of 2 pi r dp^2.
        # The lattice counts the hull's cells by their centres: within 10 % at these dp
        # (2.4 % r-z at 0.05 m, 5.7 % quarter at 0.15 m); a whole float in the quarter
        # would be 300 % off, no float 100 %.
        weight = 2 * np.pi * fluid[:, 0] * dp**2 if s.axisymmetric else np.full(len(fluid), dp**3)
        plan = np.pi * length**2 if s.axisymmetric else length**2
        displaced = share * dev.submerged_volume(offset[2])
        assert plan * layers * dp - weight.sum() == pytest.approx(displaced, rel=0.1)
    else:
        k = wavenumber(np.array([scene.waves.omega]), scene.depth, scene.waves.g)[0]
        x_b = round(2 * np.pi / k / dp) * dp
        half = round(5.23 / 2 / dp) * dp
        assert planes == [(1, 0.0, 1), (1, pytest.approx(half), -1)]
        assert body.fraction == 0.5
        assert body.center_of_gravity == pytest.approx(dev.center_of_gravity + [x_b, 0.0, 0.0])
        if scene.test == "fixed_body_waves":
            assert body.dofs == () and body.forces == ()
        else:
            assert body.dofs == ("heave",) and body.forces == (scene.pto,)
        piston = next(h for h in tank.hooks if isinstance(h, Piston))
        assert piston.amplitude[0] * np.exp(-1j * k * x_b) == pytest.approx(scene.waves.amplitude)  # phase at the float
        assert tank.probes[0].point == pytest.approx((x_b, half - 1.2, 0.0))
        assert fluid[:, 0].min() > 0.0  # no water behind the paddle
        # water: paddle face to beach toe at the full depth, the 1:2 wedge of the beach, less
        # half the float, all compressed by depth/(column height): within 0.4 % (0.03 %
        # measured; the half float is 1 % of it)
        toe = round((x_b + radius + 0.5 * 2 * np.pi / k) / dp) * dp
        geometric = half * (toe * depth + depth**2 / (2 * 0.5)) - 0.5 * dev.submerged_volume(0.0)
        assert len(fluid) * dp**3 * depth / (layers * dp) == pytest.approx(geometric, rel=0.004)
    # the float's waterplane: the outermost hull particles just below z = 0 lie within dp of
    # the hull's radius (their cells' centres inside it)
    band = hull[(hull[:, 2] < 0.0) & (hull[:, 2] > -0.15) & (hull[:, 2] > offset[2] - 0.15)]
    r = np.hypot(band[:, 0] - body.center_of_gravity[0], band[:, 1])
    assert radius - dp < r.max() < radius


def _toml_quarter(dp, **tank):
    """The 3D quarter radiation tank of the WaveBot written as a test = "tank" scene."""
    length = round(3.6 / dp) * dp
    return {"scene": {"name": "q", "test": "tank", "method": "sph"}, "device": {"preset": "wavebot"},
            "sph": {"dp": dp, "coefsound": 6.0, "coefh": 1.0,
                    "tank": {"dim": 3, "length": length, "width": length, "depth": 1.5, "wall_height": 1.0,
                             "fill": "compressed", "mirror": ["x_lo", "x_hi", "y_lo", "y_hi"], **tank},
                    "body": [{"name": "body", "shape": "device", "position": [0.0, 0.0, 0.0], "dofs": ["heave"],
                              "force": {"signal": "monochromatic", "amplitude": 800.0, "frequency": 0.6}}]}}


def test_the_quarter_radiation_tank_written_as_a_tank_scene_is_the_preset():
    """The preset's options are scene-file options: the quarter tank as TOML gives the
    preset's particles (to the bit), mirrors, float share and force."""
    dp = 0.2
    raw = _toml_quarter(dp)
    user = scene_from_dict(raw)
    mine = build_tank(user, options(user))
    scene, opts, preset = _built("case130_quarter")
    opts = replace(opts, dp=dp)
    preset = build_tank(scene, opts)
    for (na, (pa, ga)), (nb, (pb, gb)) in zip(mine.case.groups.items(), preset.case.groups.items(), strict=True):
        assert na == nb and np.array_equal(pa, pb) and np.array_equal(ga, gb)
    assert np.array_equal(mine.case.fluid[0][0], preset.case.fluid[0][0])
    assert [(p.axis, p.position) for p in mine.symmetry] == [(p.axis, p.position) for p in preset.symmetry]
    assert mine.bodies[0].fraction == 0.25 and mine.bodies[0].forces == preset.bodies[0].forces


def test_a_hydrostatic_tank_mirrored_at_its_left_wall_holds_half_a_box():
    """2-D, hydrostatic fill, mirror at x = 0 through a box float (0.2 m wide, 0.1 m below
    the still water): the left wall is gone, half the box is simulated (share 1/2), and the
    water is the tank less the half box's submerged area, L D - b d/2."""
    dp, length, depth = 0.02, 1.0, 0.3
    raw = {"scene": {"name": "m", "test": "tank", "method": "sph"},
           "sph": {"dp": dp, "tank": {"dim": 2, "length": length, "depth": depth, "mirror": ["x_lo"]},
                   "body": [{"name": "box", "shape": "box", "size": [0.2, 0.2], "position": [0.0, 0.0],
                             "density": 500.0, "dofs": ["heave"]}]}}
    scene = scene_from_dict(raw)
    tank = build_tank(scene, options(scene))
    assert [(p.axis, p.position, p.side) for p in tank.symmetry] == [(0, 0.0, 1)]
    for pts, _ in tank.case.groups.values():
        assert pts[:, 0].min() > 0.0
    assert tank.bodies[0].fraction == 0.5
    assert len(tank.case.fluid[0][0]) * dp**2 == pytest.approx(length * depth - 0.1 * 0.1, rel=1e-9)


def _set(raw, path, value):
    node = raw
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return raw


BAD = [  # (path into the quarter scene, value, field named, words of the message)
    (("sph", "tank", "lattice"), "node", "sph.tank.mirror", "lattice = 'cell'"),
    (("sph", "tank", "mirror"), ["x_lo", "y_lo", "z_lo"], "sph.tank.mirror", "distinct sides"),
    (("sph", "tank", "mirror"), ["x_lo", "x_hi", "y_lo"], "sph.tank.mirror", "['y_hi'] must be mirrors"),
    (("sph", "tank", "fill"), "dense", "sph.tank.fill", "hydrostatic, compressed"),
    (("sph", "tank", "axisymmetric"), True, "sph.tank.axisymmetric", "2D"),
    (("sph", "body", 0, "position"), [0.3, 0.0, 0.0], "sph.body[0].position", "off its centre"),
    (("sph", "body", 0, "dofs"), ["heave", "sway"], "sph.body[0].dofs", "along the plane"),
    (("sph", "body", 0, "dofs"), ["surge"], "sph.body[0].force", "acts in heave"),
]


@pytest.mark.parametrize("path,value,field,words", BAD, ids=[f"{b[2]}={b[1]!r}" for b in BAD])
def test_bad_mirror_fill_and_axisymmetric_options_are_named(path, value, field, words):
    raw = _set(_toml_quarter(0.2), path, value)
    with pytest.raises(SceneError) as err:
        scene = scene_from_dict(raw)
        build_tank(scene, options(scene))
    assert err.value.field == field, err.value
    assert words in err.value.problem, err.value


def test_an_rz_tank_scene_is_the_axisymmetric_preset_mode():
    """axisymmetric = true: a 2-D meridian whose axis is the mirror x_lo, the WaveBot hull
    on it simulated whole (share 1), run by the r-z settings."""
    dp = 0.05
    raw = {"scene": {"name": "rz", "test": "tank", "method": "sph"}, "device": {"preset": "wavebot"},
           "sph": {"dp": dp, "tank": {"dim": 2, "length": 3.0, "depth": 1.0, "wall_height": 0.5, "fill": "compressed",
                                      "mirror": ["x_lo", "x_hi"], "axisymmetric": True},
                   "body": [{"name": "float", "shape": "device", "position": [0.0, 0.0], "dofs": ["heave"]}]}}
    scene = scene_from_dict(raw)
    opts = options(scene)
    tank = build_tank(scene, opts)
    assert opts.axisymmetric and tank.settings.axisymmetric and tank.settings.dim == 2
    assert tank.bodies[0].fraction == 1.0
    fluid = tank.case.fluid[0][0]
    layers = _layers(fluid, dp)
    ring = 2 * np.pi * fluid[:, 0] * dp**2
    assert math.pi * 3.0**2 * layers * dp - ring.sum() == pytest.approx(scene.device.submerged_volume(0.0), rel=0.1)
    raw["sph"]["body"][0]["position"] = [0.5, 0.0]
    with pytest.raises(SceneError, match="on the axis"):
        bad = scene_from_dict(raw)
        build_tank(bad, options(bad))
