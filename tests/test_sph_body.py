"""SPH rigid bodies: hull particles, rigid-body integration with the PTO, hydrostatics.

References: exact hull geometry (wectool.domain.hull), closed-form rigid-body motion (free fall,
mass on a spring, a driven mass), Archimedes (rho g V on a fixed body; a float at its design
draft stays there).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

import wectool
from wectool.domain.control import PIController
from wectool.domain.signals import MonochromaticForce
from wectool.sph import Box, Case, Settings, Simulation, fluid_fill, layers_for, solid_layers, tank_walls
from wectool.sph.bodies import RigidBody, hull_layers, hull_shape, rotation, rotation_vector
from wectool.tanks.fill import compressed_height, uncompressed_height
from wectool.tanks.presets import calm_tank


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    """Tiny cases: one numba thread avoids thread start-up and contention overhead."""
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


# --- geometry -----------------------------------------------------------------------------


def test_revolved_hull_distances_and_ghosts():
    dev = wectool.wavebot()  # r = 0.88 m to z = -0.16, cone to r = 0.35 at z = -0.53, top at 0.2
    shape = hull_shape(dev.hull, (0.5, -0.2, 0.1))
    o = np.array([0.5, -0.2, 0.1])
    pts = o + np.array([[0.0, 0.0, -0.7], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.6, -0.1]])
    cone = (0.53 * 0.06 + 0.37 * 0.28) / math.hypot(0.53, 0.37)  # (r, z) = (0.6, -0.1) to the cone
    np.testing.assert_allclose(shape.sdf(pts), [0.17, 0.12, -0.2, -cone], atol=1e-12)
    np.testing.assert_allclose(shape.closest_surface(pts[:2]), o + [[0, 0, -0.53], [0.88, 0, 0]], atol=1e-12)
    dp = 0.05
    x, ghost = hull_layers(shape, dp, 3, 5 * dp)
    # every ghost node is the mirror image: as far outside as the particle is inside
    np.testing.assert_allclose(shape.sdf(x + ghost), -shape.sdf(x), atol=1e-9)
    full, _ = hull_layers(shape, dp, 3, 10.0)
    volume = dev.hull.submerged_volume(-dev.hull.z_top)  # the whole solid
    assert abs(len(full) * dp**3 / volume - 1) < 0.01


def test_rotation_round_trip():
    th = np.array([0.3, -0.2, 0.5])
    r = rotation(th)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(rotation_vector(r), th, atol=1e-12)


def test_still_water_column_compresses_to_depth():
    a = 7 * 9.81 / 12.0**2
    d = 1.5
    assert compressed_height(a, uncompressed_height(a, d)) == pytest.approx(d, rel=1e-12)
    # the closed form against a direct quadrature of the Tait column
    h = uncompressed_height(a, d)
    u = np.linspace(0.0, h, 200001)
    assert np.trapezoid((1 + a * (h - u)) ** (-1 / 7), u) == pytest.approx(d, rel=1e-8)


# --- rigid-body dynamics without fluid contact ----------------------------------------------


def _dry_body_sim(body_kw, dp=0.02):
    """A small 2D tank of water and a body hanging well above it."""
    s = Settings(dim=2, dp=dp, coefsound=10.0, h_water=0.2)
    case = Case(dim=2, dp=dp)
    case.add_fluid(fluid_fill(Box((0, 0, -0.2), (0.4, 0, 0)), dp, 2), surface=0.0)
    thick = layers_for(s.h, dp)
    case.add_boundary("tank", *tank_walls((0, 0, -0.2), (0.4, 0, 0.1), dp, 2, thick))
    case.add_boundary("body", *solid_layers(Box((0.1, 0, 0.6), (0.3, 0, 0.7)), dp, 2, thick))
    body = RigidBody("body", center_of_gravity=(0.2, 0.0, 0.65), inertia=np.eye(3), dim=2, **body_kw)
    sim = Simulation(case, s, hooks=[body], domain=((-0.2, 0, -0.4), (0.6, 0, 1.0)))
    return sim, body


def test_free_fall_is_exact():
    sim, body = _dry_body_sim({"mass": 2.0})
    z0 = sim.particles.pos[2, sim.group_index("body")].copy()
    while sim.t < 0.1:
        sim.step()
    assert body.heave == pytest.approx(-0.5 * 9.81 * sim.t**2, rel=1e-9)
    assert body.heave_velocity == pytest.approx(-9.81 * sim.t, rel=1e-9)
    # the particles move rigidly with the body and carry its velocity
    idx = sim.group_index("body")
    np.testing.assert_allclose(np.sort(sim.particles.pos[2, idx]), np.sort(z0) + body.heave, atol=1e-12)
    np.testing.assert_allclose(sim.particles.vel[2, idx], body.heave_velocity, atol=1e-12)


def test_closed_loop_spring_pto_and_record(tmp_path):
    """M z'' = -M g + k z (PI law, k < 0): z = z_eq (1 - cos(w t)), z_eq = -M g/|k|."""
    from wectool.tanks.run import Recorder, read_series

    mass, w = 1.5, 2 * math.pi / 0.15
    pto = PIController(k_pto=-mass * w**2, b_pto=0.0)
    sim, body = _dry_body_sim({"mass": mass, "forces": (pto,)})
    rec = Recorder(tmp_path / "body.h5", sim, [body], 0.005, {"dp": 0.02})
    sim.run(0.2, progress=False, callback=rec)
    rec.close()
    series = read_series(tmp_path / "body.h5")
    z_eq = -mass * 9.81 / abs(pto.k_pto)
    t = series["time"]
    np.testing.assert_allclose(series["heave"], z_eq * (1 - np.cos(w * t)), atol=2e-3 * abs(z_eq))
    # the recorded actuator force is the PI law of the recorded state
    np.testing.assert_allclose(series["pto_force"], pto.k_pto * series["heave"], rtol=1e-12)
    assert series["position"].shape == (len(t), 3)


def test_prescribed_motion_is_followed():
    amp, w = 0.01, 2 * math.pi
    disp = lambda t: np.array([0.0, 0.0, amp * math.sin(w * t)])  # noqa: E731
    vel = lambda t: np.array([0.0, 0.0, amp * w * math.cos(w * t)])  # noqa: E731
    sim, body = _dry_body_sim({"mass": 1.0, "prescribed": (disp, vel)})
    while sim.t < 0.05:
        sim.step()
    assert body.heave == pytest.approx(amp * math.sin(w * sim.t), abs=1e-14)
    np.testing.assert_allclose(sim.particles.vel[2, sim.group_index("body")], amp * w * math.cos(w * sim.t))


def test_symmetry_cut_body_may_only_heave():
    with pytest.raises(wectool.SceneError, match="may only heave"):
        RigidBody("b", 1.0, (0, 0, 0), np.eye(3), dofs=("heave", "pitch"), fraction=0.25)


def test_trim_ballasts_only_a_free_float_at_its_design_position():
    """F_trim = M g - F_z/fraction from the load at rest; a body that is fixed, driven, or
    released away from its design position (a free decay) is left untrimmed."""
    from types import SimpleNamespace

    sim = SimpleNamespace(settled_forces={"b": np.array([0.0, 0.0, 2400.0])})
    body = RigidBody("b", 1000.0, (0, 0, 0), np.eye(3), fraction=0.25)
    assert body.trim_to(sim) == pytest.approx(1000.0 * 9.81 - 4 * 2400.0)
    body.fluid_force = np.array([0.0, 0.0, 2400.0])
    a, _ = body.accelerations(0.0)
    assert a[2] == pytest.approx(0.0)  # the settled load plus the trim hold it
    for kw in ({"dofs": ()}, {"offset": (0.0, 0.0, 0.05)},
               {"prescribed": (lambda t: np.zeros(3), lambda t: np.zeros(3))}):
        other = RigidBody("b", 1000.0, (0, 0, 0), np.eye(3), **kw)
        assert other.trim_to(sim) is None and other.trim == 0.0
    assert RigidBody("c", 1.0, (0, 0, 0), np.eye(3)).trim_to(sim) is None  # no load measured


# --- hydrostatics in a 2D calm tank ---------------------------------------------------------


def _box_float(dp, dofs, draft=0.1, beam=0.3, duration=1.0, depth=0.3, half_width=0.45):
    """A 2D box float (per metre of width: mass rho*beam*draft) in a half tank x >= 0."""
    s = Settings(dim=2, dp=dp, coefsound=10.0, h_water=depth)
    shape = Box((-beam / 2, 0.0, -draft), (beam / 2, 0.0, 0.1))
    body = RigidBody("body", 1000.0 * beam * draft, (0, 0, 0), np.eye(3), dofs=dofs, fraction=0.5, dim=2)
    tk = calm_tank(s, depth, half_width, body_shape=shape, body=body, side_damping=0.0, bottom_damping=0.0)
    sim = tk.simulation()
    t, z, f = [], [], []
    while sim.t < duration:
        sim.step()
        t.append(sim.t)
        z.append(body.heave)
        f.append(body.fluid_force[2] / body.fraction)
    return np.array(t), np.array(z), np.array(f), 1000.0 * 9.81 * beam * draft


def test_fixed_body_hydrostatic_force_coarse():
    """Archimedes: vertical fluid force rho g A on a fixed body (per metre), draft = 5 dp,
    within 7 %: the SPH force is first order in dp, 5 % low at dp/draft = 0.2 and 0.6 % at
    0.1 (the slow test below, 2 %)."""
    t, _, f, ref = _box_float(0.02, (), duration=0.6)
    mean = f[t > 0.3].mean()
    assert abs(mean / ref - 1) < 0.07


@pytest.mark.slow
def test_fixed_body_hydrostatic_force_fine():
    t, _, f, ref = _box_float(0.01, (), duration=0.6)
    assert abs(f[t > 0.3].mean() / ref - 1) < 0.02


def test_float_at_design_draft_stays():
    """Released at its design draft (mass = displaced mass), the mean heave over 5 s stays
    within dp/2 of the design position."""
    dp = 0.025
    t, z, f, ref = _box_float(dp, ("heave",), duration=5.0)
    assert abs(z.mean()) < dp / 2
    assert np.all(np.isfinite(z)) and np.max(np.abs(z)) < 2 * dp


# --- 3D WaveBot in the radiation tank (quick preset), slow ------------------------------------


@pytest.mark.slow
def test_wavebot_stays_at_design_draft():
    """Archimedes in 3D: the WaveBot released at rest at its design draft (mass = displaced
    mass) in the quarter-domain radiation tank at the quick preset keeps its mean heave over
    5 s within dp/2 of the design position. The particle hull is not ballasted here: at dp
    0.1 m it carries ~5 % more than the weight, which lifts the float by ~0.2 dp."""
    from wectool.tanks.general import general_tank
    from wectool.tanks.options import PRESETS
    from wectool.tanks.presets import radiation_spec

    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    quick = PRESETS["quick"]
    dp = quick["dp"]
    s = Settings(dim=3, dp=dp, coefsound=quick["coefsound"], coefh=quick["coefh"], h_water=1.5)
    tk = general_tank(radiation_spec(wectool.wavebot(), s), s)
    sim, body = tk.simulation(), tk.bodies[0]
    z = [body.heave]
    while sim.t < 5.0:
        sim.step()
        z.append(body.heave)
    assert abs(np.mean(z)) < dp / 2, np.mean(z)


def test_monochromatic_open_loop_force_reaches_body():
    """An open-loop prescribed force is applied at the stage times: a dry body driven by
    F = F0 cos(w t) against its weight follows z'' = -g + F/M."""
    f0, w, mass = 30.0, 2 * math.pi / 0.1, 2.0
    sim, body = _dry_body_sim({"mass": mass, "forces": (MonochromaticForce(f0, w / (2 * math.pi)),)})
    while sim.t < 0.1:
        sim.step()
    t = sim.t
    exact = -0.5 * 9.81 * t**2 + f0 / (mass * w**2) * (1 - math.cos(w * t))
    assert body.heave == pytest.approx(exact, abs=1e-4 * f0 / (mass * w**2))
