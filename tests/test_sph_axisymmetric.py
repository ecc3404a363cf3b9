"""Axisymmetric (r-z) SPH mode: the axis at rest, Archimedes, mass, the continuity rate
at the axis, and the mode choice.

References: hydrostatics (a fixed float in still water feels rho*g*V_submerged, V from the
hull's exact frustum integrals; the fluid stays at rest), the ring masses' conservation,
and the scene rules (axisymmetric only for a hull of revolution heaving in calm water).
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from wectool.domain.device import wavebot
from wectool.domain.errors import SceneError
from wectool.runners.sph import run_scene
from wectool.scene import scene_from_dict
from wectool.sph.axisymmetric import ring_masses
from wectool.sph.bodies import RigidBody, hull_shape
from wectool.sph.settings import Settings
from wectool.tanks.options import options
from wectool.tanks.presets import calm_tank
from wectool.tanks.run import read_series
from wectool.validation import cases, rz_stiffness

DP = 0.06
DEPTH = 1.5


def _preset_settings(dp):
    """The validation cases' r-z WaveBot settings at dp with DEPTH of water."""
    return rz_stiffness.axisymmetric_wavebot_settings(dp, DEPTH)


def _fixed_float(dp=DP, coefh=None):
    dev = wavebot()
    s = _preset_settings(dp)
    if coefh is not None:
        s = dataclasses.replace(s, coefh=coefh)
    body = RigidBody.from_device(dev, "body", dofs=())
    tank = calm_tank(s, DEPTH, 3.6, body_shape=hull_shape(dev.hull), body=body)
    return dev, tank.simulation()


@pytest.fixture(scope="module")
def still_run():
    """A fixed WaveBot in the axisymmetric calm tank: 0.5 s settling, then 2 s recorded."""
    return _still_record(2.0)


def _still_record(duration, coefh=None):
    """The fixed WaveBot of _fixed_float (``coefh``: instead of the preset's) settled 0.5 s,
    then ``duration`` [s] recorded every 20 steps: (device, run, total ring mass before,
    near-axis (r < 2h) and whole-tank fluid speed maxima [m/s], heave force [N])."""
    dev, sim = _fixed_float(coefh=coefh)
    mass0 = ring_masses(sim.particles).sum()
    sim.settle(0.5)
    p = sim.particles
    near_axis, everywhere, force = [], [], []
    while sim.t < duration:
        sim.step()
        if sim.steps % 20 == 0:
            speed = np.sqrt((p.vel[:, p.nb:] ** 2).sum(axis=0))
            near_axis.append(speed[p.pos[0, p.nb:] < 2 * sim.settings.h].max())
            everywhere.append(speed.max())
            force.append(sim.forces["body"][2])
    return dev, sim, mass0, np.array(near_axis), np.array(everywhere), np.array(force)


def test_axis_stays_at_rest(still_run):
    """No spurious jet or void at r = 0: near the axis (r < 2h) the fluid stays below 1 %
    of sqrt(g*h), and so does the whole tank."""
    _, _, _, near_axis, everywhere, _ = still_run
    limit = 0.01 * math.sqrt(9.81 * DEPTH)
    assert near_axis.max() < limit, f"near-axis speed {near_axis.max():.4f} m/s >= {limit:.4f}"
    assert everywhere.max() < limit, f"fluid speed {everywhere.max():.4f} m/s >= {limit:.4f}"


LATTICE_SHEAR = ("alternate rows of the fluid lattice near the bed slide radially in opposite directions from "
                 "about 1.3 s after the settling (e-folding 0.24 s, the same in the planar 2D tank): the mode keeps "
                 "every density, and at h/dp 2.12 the pressure's repulsion on the lattice does not resist it (its "
                 "lattice sum over the odd rows is negative); the flow saturates at 0.045-0.05 m/s and turns up "
                 "at the axis, 1.2-1.3 % of sqrt(g*h)")


@pytest.mark.slow
@pytest.mark.xfail(reason=LATTICE_SHEAR, strict=True)
def test_axis_stays_at_rest_for_five_seconds():
    """The still tank of test_axis_stays_at_rest, 5 s after its settling: the near-axis
    fluid stays below 1 % of sqrt(g*h)."""
    near_axis = _still_record(5.0)[3].max()
    limit = 0.01 * math.sqrt(9.81 * DEPTH)
    assert near_axis < limit, f"near-axis speed {near_axis:.4f} m/s >= {limit:.4f}"


@pytest.mark.slow
def test_axis_stays_at_rest_for_five_seconds_where_the_lattice_resists_sliding_rows():
    """The tank of test_axis_stays_at_rest_for_five_seconds at h/dp 1.98 (coefh 1.4), where the
    lattice sum of the pressure's repulsion over the odd rows is positive: no row mode, the
    near-axis fluid stays below a tenth of the 1 % of sqrt(g*h) for 5 s (its stiffness there is
    2.4-2.8 % high, which is why the presets keep h/dp 2.12; docs/axisymmetric.md)."""
    near_axis = _still_record(5.0, coefh=1.4)[3].max()
    limit = 0.001 * math.sqrt(9.81 * DEPTH)
    assert near_axis < limit, f"near-axis speed {near_axis:.4f} m/s >= {limit:.4f}"


def test_archimedes(still_run):
    """The ring-summed pressure force on the fixed float is its buoyancy rho*g*V (2.5 %)."""
    dev, sim, _, _, _, force = still_run
    buoyancy = sim.settings.rho0 * 9.81 * dev.hydrostatics().volume
    assert abs(force.mean() / buoyancy - 1.0) < 0.025, (force.mean(), buoyancy)


def test_ring_mass_conserved(still_run):
    """The total ring mass is conserved to round-off (1e-13 relative): the ring-mass
    exchange trades r0 between neighbours in equal and opposite amounts, and sums taken in
    another order differ only in the last bits."""
    _, sim, mass0, _, _, _ = still_run
    assert ring_masses(sim.particles).sum() == pytest.approx(mass0, rel=1e-13)


def _heaved_float(settings, z, dz_dt, radius, **damping):
    """The validation cases' heaved WaveBot in a calm r-z tank of ``radius`` and DEPTH."""
    return cases.heaved_wavebot(settings, z, dz_dt, radius, DEPTH, **damping)


def test_hydrostatic_stiffness_below_dp():
    """The validation report's case: the r-z WaveBot (dp 0.08 m) moved slowly down by dp/2
    and held feels the rise of its exact hydrostatic force (domain.hull frusta, the closed
    tank's level rise included) within 1 %, and the fluid within h of its hull, deeper than
    h, carries rho*g*depth within 1 %. Weighing the body's boundary rings by their own
    radius instead of sqrt(r_fluid*r_boundary) makes the sloped hull 3 % short."""
    comparison = cases.rz_quasi_static_stiffness(0.08)
    assert not comparison.failures(), comparison.failures()


FINE_HALF_DP = ("at dp 0.0303 m a move of dp/2 (15 mm) raises the WaveBot's load by 385 N, and the difference of the "
                "moved and held runs' hold means resolves it to about 1 %: 0.9889 at -dp/2, 1.0004 at -dp (770 N)")


@pytest.mark.slow
@pytest.mark.parametrize("hull, dp", [("cylinder", 0.08), ("wavebot", 0.0489), ("cylinder", 0.0489),
                                      pytest.param("wavebot", 0.03, marks=pytest.mark.xfail(reason=FINE_HALF_DP,
                                                                                           strict=True)),
                                      ("cylinder", 0.03)])
def test_quasi_static_stiffness_is_hydrostatic(hull, dp):
    """Hydrostatics of the hull's exact geometry (wectool.domain.hull): the float moved
    slowly to dz = -dp/2 and held feels rho*g*(V(dz - eta) - V(0)) more than the float held
    at 0 (eta: the closed tank's level rise), within 1 %, and the fluid within h of the
    hull, more than h below the surface, carries rho*g*depth within 1 %. dp 0.08 m is about
    a minute on one thread, 0.0489 m about 5 min, 0.03 m about 10 min (the default run has
    the WaveBot at 0.08 m: test_hydrostatic_stiffness_below_dp)."""
    r = rz_stiffness.measure(hull, dp)
    assert abs(r.ratio[-1] - 1.0) < 0.01, (r.rise, r.exact)
    assert abs(r.pressure_ratio - 1.0) < 0.01, r.pressure_ratio


@pytest.mark.slow
def test_radiated_wave_carries_the_bem_radiation_damping():
    """The float heaved at 0.6 Hz, z = Z*sin(w*t) (Z = 0.1 m, ramped in over 2 periods), in
    Case130's r-z tank (radius 7.2 m, 2.4 m of damping): beyond the evanescent near field
    (r = 2-3.5 m, k*r = 3-5) its wave is the outgoing one whose energy flux
    2*pi*r*(rho*g*|eta|^2/2)*c_g carries the BEM's radiation damping B (1,664 N s/m):
    |eta/z| = w*sqrt(B/(2*pi*r*rho*g*c_g)) within 6 %, and its phase falls by k*dr (the
    finite-depth wavenumber) within 5 %, over the last two whole periods of 8 s. The
    tolerances hold the discretisation at dp 0.0733 m (the presets' h/dp 2.12): |eta/z|
    +4.6, 0.0, -5.0, -4.6 % at r = 2, 2.5, 3, 3.5 m, k +4.5 %. The float's own damping (from
    its force) is ~20 % over B: the rest is dissipated at the hull, not radiated."""
    from wectool.bem import solve
    from wectool.domain.metrics import harmonic_fit
    from wectool.domain.waves import group_velocity, wavenumber
    from wectool.sph.output import Probe, sample

    amp, f, duration, radii = 0.1, 0.6, 8.0, (2.0, 2.5, 3.0, 3.5)
    w, ramp = 2.0 * math.pi * f, 2.0 / f
    sim = _heaved_float(
        _preset_settings(0.075), lambda t: amp * min(t / ramp, 1.0) * math.sin(w * t),
        lambda t: amp * (min(t / ramp, 1.0) * w * math.cos(w * t) + (math.sin(w * t) / ramp if t < ramp else 0.0)),
        7.2, side_damping=2.4, bottom_damping=0.0)
    probes = [Probe(f"eta_{r:g}", "elevation", (r, 0.0, 0.0)) for r in radii]
    sim.settle(1.0)
    rows = []
    while sim.t < duration:
        sim.step()
        if sim.steps % 5 == 0 and sim.t > duration - 2.0 / f:  # two whole periods
            eta = sample(sim, probes)
            rows.append([sim.t] + [float(eta[pr.name][0]) for pr in probes])
    t, *etas = np.array(rows).T
    z = harmonic_fit(t, amp * np.sin(w * t), f)
    ratio = np.array([harmonic_fit(t, e, f) / z for e in etas])
    dev = wavebot()
    hd = solve(dev, [w], depth=DEPTH)
    b = float(hd.radiation_damping.ravel()[0])
    far = w * np.sqrt(b / (2.0 * math.pi * np.array(radii) * hd.rho * dev.g * group_velocity(w, DEPTH, dev.g)))
    phase = np.unwrap(np.angle(ratio))
    k_sph, k = (phase[0] - phase[-1]) / (radii[-1] - radii[0]), float(wavenumber(w, DEPTH, dev.g))
    print("|eta/z| SPH / far field of the BEM's B: " + ", ".join(f"r {r:g} m: {a:.3f}/{c:.3f}" for r, a, c in
                                                                 zip(radii, abs(ratio), far))
          + f"; k {k_sph:.3f} vs {k:.3f} 1/m")
    assert np.all(np.abs(abs(ratio) / far - 1.0) < 0.06)
    assert abs(k_sph / k - 1.0) < 0.05


@pytest.mark.parametrize("dp", [0.05, 0.04, 0.03, 0.025])
def test_fluid_meets_the_hull_at_its_waterline_radius(dp):
    """With dp rounded by waterline_dp (as the tanks do) the face between the hull's outer
    particle column and the fluid's first, just below the waterline, is the WaveBot's
    radius 0.88 m, to rounding: the SPH float has the device's waterplane area. The plain
    lattice at dp 0.05 m puts it at 0.90 m (A_wp 4.6 % too large)."""
    dev = wavebot()
    s = _preset_settings(dp)
    body = RigidBody.from_device(dev, "body", dofs=())
    tank = calm_tank(s, DEPTH, 3.6, body_shape=hull_shape(dev.hull), body=body)
    hull, _ = tank.case.groups["body"]
    fluid = np.concatenate([f[0] for f in tank.case.fluid])
    band = lambda p: p[(p[:, 2] < 0.0) & (p[:, 2] > -0.1), 0]  # noqa: E731  (the wall above the cone)
    outer_hull, inner_fluid = band(hull).max() + 0.5 * s.dp, band(fluid).min() - 0.5 * s.dp
    assert abs(s.dp / dp - 1.0) < 0.5 * dp / 0.88 + 1e-12
    assert outer_hull == pytest.approx(0.88, abs=1e-9) and inner_fluid == pytest.approx(0.88, abs=1e-9)


@pytest.mark.parametrize("r_over_dp", [0.05, 0.25, 0.5, 1.5])
def test_continuity_near_the_axis(r_over_dp):
    """The continuity rate of a particle at radius r in the linear field u = a*r, w = b*z is
    -rho*div v, div v = (1/r) d(r u)/dr + dw/dz = 2a + b: within 2 % on the lattice (r =
    1.5 dp), within 20 % for one particle moved from dp/2 towards the axis, into r < r_min =
    dp/2, where the divergence is blended with its on-axis limit (0.86, 0.94, 0.99 of it at
    r/dp = 0.05, 0.25, 0.5: the lattice it left is no longer regular). A divergence that is
    only r-weighted gives r/r_min of it there (0.1 at r/dp = 0.05) and fails."""
    from wectool.sph.generator import Case, lattice
    from wectool.sph.runner import Simulation

    dp, a, b = 0.05, 1.0, 0.5
    s = Settings(dim=2, dp=dp, axisymmetric=True, coefsound=10.0, coefh=1.0, h_water=0.5, delta=0.0)
    pts = lattice((0.0, 0.0, -0.5), (0.5, 0.0, 0.0), dp, 2)
    k = int(np.argmin(np.hypot(pts[:, 0] - 0.5 * dp, pts[:, 2] + 0.25)))  # a first-column particle
    if r_over_dp < 1.0:
        pts[k, 0] = r_over_dp * dp
    else:
        k = int(np.argmin(np.hypot(pts[:, 0] - r_over_dp * dp, pts[:, 2] + 0.25)))
    vel = np.zeros_like(pts)
    vel[:, 0], vel[:, 2] = a * pts[:, 0], b * pts[:, 2]
    case = Case(dim=2, dp=dp)
    case.add_fluid(pts, velocity=vel)
    sim = Simulation(case, s)
    p = sim.particles
    i = int(np.flatnonzero(np.isclose(p.pos[0], pts[k, 0]) & np.isclose(p.pos[2], pts[k, 2]))[0])
    rate = -sim.drho[i] / p.rho[i]
    assert abs(rate / (2 * a + b) - 1.0) < (0.2 if r_over_dp < 1.0 else 0.02), (rate, 2 * a + b)


@pytest.mark.parametrize("r_lo", [1.0, 0.0])
def test_pressure_work_balances_between_real_rings(r_lo):
    """Energy: between real rings the pressure force and the continuity of the module doc
    are a compatible pair (the pressure work of a pair is the internal energy p/rho^2 drho
    it stores), so sum_a M_a (v_a.dv_a/dt + p_a/rho_a^2 drho_a/dt) over the pair terms is 0
    but for the density ratio of a pair (hydrostatic here, ~1e-3 over 2h), 5e-5 of the pair
    power sum_a |M_a v_a.dv_a/dt| in water at r = 1-1.5 m and at r = 0-0.5 m with random
    velocities (bound 5e-4). Near the axis the pairs with the mirror images make energy
    (5.6e-3 of the pair power in this field), and :func:`pressure_work_imbalance` must give
    the runner's own rates' imbalance, real and mirror, to round-off."""
    from wectool.sph.diagnostics import pressure_work_imbalance
    from wectool.sph.generator import Case, lattice
    from wectool.sph.runner import Simulation

    dp = 0.05
    s = Settings(dim=2, dp=dp, axisymmetric=True, coefsound=10.0, coefh=1.5, h_water=0.5, delta=0.0, alpha=0.0)
    pts = lattice((r_lo, 0.0, -0.5), (r_lo + 0.5, 0.0, 0.0), dp, 2)
    vel = np.random.default_rng(1).normal(0.0, 0.1, pts.shape)
    vel[:, 1] = 0.0
    case = Case(dim=2, dp=dp)
    case.add_fluid(pts, velocity=vel, surface=0.0)
    sim = Simulation(case, s)  # walls none, viscosity and diffusion off: rates are the pair terms
    p, ring = sim.particles, ring_masses(sim.particles)
    kinetic = ring * (p.vel[0] * sim.ace[0] + p.vel[2] * (sim.ace[2] + s.gravity))
    total = (kinetic + ring * sim.pressure() / p.rho ** 2 * sim.drho).sum()
    real, mirror = pressure_work_imbalance(sim)
    gross = np.abs(kinetic).sum()
    print(f"r from {r_lo} m: imbalance real {real / gross:.1e}, mirror {mirror / gross:.1e} of {gross:.0f} W")
    assert abs(total - mirror) < 5e-4 * gross  # the runner's rates, but for the mirror pairs
    assert abs(total - real - mirror) < 1e-9 * gross


def _scene(**extra):
    raw = {"scene": {"name": "t", "test": "forced_radiation", "method": "sph"},
           "device": {"preset": "wavebot"},
           "force": {"signal": "monochromatic", "amplitude": 800.0, "frequency": 0.6},
           "tank": {"depth": 1.5}, "run": {"duration": 2.0, "dt": 0.01}}
    for table, values in extra.items():
        raw.setdefault(table, {}).update(values)
    return scene_from_dict(raw)


def test_mode_is_chosen_from_the_scene():
    opts = options(_scene())
    assert opts.axisymmetric and opts.settings(1.5).dim == 2 and opts.coefh == 1.5
    assert not options(_scene(sph={"mode": "3d"})).axisymmetric
    assert not options(_waves()).axisymmetric
    with pytest.raises(SceneError, match="sph.mode: 'axisymmetric' is not possible: .*waves"):
        options(_waves(sph={"mode": "axisymmetric"}))


def _waves(**extra):
    raw = {"scene": {"name": "w", "test": "fixed_body_waves", "method": "sph"},
           "device": {"preset": "wavebot"}, "tank": {"depth": 2.0},
           "waves": {"type": "regular", "height": 0.09, "period": 1.54},
           "run": {"duration": 2.0, "dt": 0.01}, **extra}
    return scene_from_dict(raw)


def test_bad_mode_is_refused():
    with pytest.raises(SceneError, match="sph.mode: 'wedge' is not allowed"):
        options(_scene(sph={"mode": "wedge"}))
    with pytest.raises(SceneError, match="sph.axisymmetric"):
        Settings(dim=3, axisymmetric=True)


def _scene_run(tmp_path, name, **tables):
    """Run a WaveBot calm-water scene through wectool.runners.sph.run_scene; returns the series."""
    raw = {"scene": {"name": name, "test": "forced_radiation", "method": "sph"},
           "device": {"preset": "wavebot"}, "tank": {"depth": 1.5},
           "force": {"signal": "monochromatic", "amplitude": 800.0, "frequency": 0.6},
           "run": {"duration": 26.0, "dt": 0.01}}
    for table, values in tables.items():
        if values is None:
            raw.pop(table, None)
        else:
            raw.setdefault(table, {}).update(values)
    run_scene(scene_from_dict(raw), tmp_path, progress=False)
    return read_series(tmp_path / f"{name}_sph.h5")


def test_float_released_at_design_draft_stays(tmp_path):
    """Buoyancy: the WaveBot released at rest at its design draft (free in heave, no force)
    stays there: mean heave drift below dp/2 over 5 s, with the particle hull as it is
    (trim off). Ballasted to its draft from the load at rest (trim on, the default) it
    stays within dp/10, and the ballast is a small part of its weight: the particle hull
    displaces the Device's mass to within 3 %."""
    dp = 0.08
    raw = _scene_run(tmp_path, "rest", force={"amplitude": 0.0}, run={"duration": 5.0},
                     sph={"dp": dp, "every": 0.05, "trim": False})
    assert abs(raw["heave"].mean()) < dp / 2, raw["heave"].mean()
    assert np.abs(raw["heave"]).max() < dp, np.abs(raw["heave"]).max()
    trimmed = _scene_run(tmp_path, "trimmed", force={"amplitude": 0.0}, run={"duration": 5.0},
                         sph={"dp": dp, "every": 0.05})
    trim, weight = trimmed["attrs"]["trim_body"], 858.0 * 9.81
    print(f"rest at dp {dp:g} m: mean heave {raw['heave'].mean() * 1e3:.2f} mm untrimmed, "
          f"{trimmed['heave'].mean() * 1e3:.2f} mm with the trim {trim:+.1f} N ({100 * trim / weight:+.2f} %)")
    assert abs(trim) < 0.03 * weight
    assert abs(trimmed["heave"].mean()) < dp / 10, trimmed["heave"].mean()


@pytest.mark.slow
def test_free_decay_period_matches_linear_model(tmp_path):
    """Released 0.05 m high, the float's decay period is within 5 % of the linear model's
    (Cummins with the BEM coefficients, the same crossing analysis); at dp 0.0489 m (0.05
    rounded to the waterline) it is 2.4 % long (1.656 s against 1.617 s)."""
    from wectool.cache import scene_hydro
    from wectool.hybrid.comparison import fast_prediction

    raw = {"scene": {"name": "decay", "test": "free_decay", "method": "sph"}, "device": {"preset": "wavebot"},
           "tank": {"depth": 1.5}, "run": {"duration": 8.0, "dt": 0.005, "initial_heave": 0.05},
           "sph": {"dp": 0.05, "every": 0.005}}
    scene = scene_from_dict(raw)
    run_scene(scene, tmp_path, progress=False)
    s = read_series(tmp_path / "decay_sph.h5")
    fast = fast_prediction(scene, s["time"], scene_hydro(scene))

    def period(t, z):
        """First full period: the 1st to the 3rd crossing of the final level. The decay is
        fast (radiation damping): after that the motion is below dp/5 and the SPH
        fluid's noise moves the later crossings."""
        z = z - z[t > 6.0].mean()
        i = np.flatnonzero((z[:-1] > 0) != (z[1:] > 0))[:3]
        tc = t[i] - z[i] * (t[i + 1] - t[i]) / (z[i + 1] - z[i])
        return tc[2] - tc[0]

    t_sph, t_lin = period(s["time"], s["heave"]), period(fast.t, fast.z)
    print(f"free decay period: SPH {t_sph:.3f} s, linear {t_lin:.3f} s")
    assert abs(t_sph / t_lin - 1.0) < 0.05


@pytest.mark.slow
def test_small_amplitude_against_linear_model(tmp_path):
    """Case130 scaled down to 100 N: heave against the Cummins model with BEM coefficients,
    d1 >= 0.95 (the linear regime, where viscosity is negligible). The heave (0.014 m) is
    below dp, where a lattice stiff below dp shows (see test_hydrostatic_stiffness_below_dp).
    At dp 0.05 -> 0.0489 m with the presets' free-slip walls the run gives d1_z 0.950 (heave
    13.8 mm against 14.4 mm linear), so the bound is tight: the Stokes layer of viscous walls
    (visco_bound 1) damps the float to 13.5 mm, d1_z 0.918, and fails it."""
    s = _scene_run(tmp_path, "small", force={"amplitude": 100.0}, sph={"dp": 0.05})
    d1 = s["attrs"]["d1_z"]
    print(f"100 N: d1_z = {d1:.3f}, amplitude SPH {s['attrs']['amplitude_z_sph']:.4f} m, "
          f"linear {s['attrs']['amplitude_z_fast']:.4f} m")
    assert d1 >= 0.95


CASE130 = Path(__file__).resolve().parents[1] / "examples" / "case130_radiation.toml"


def _case130_series(settings, duration, radii=(1.5, 2.0)):
    """Case130 in the quarter-domain tests' tank (14.4 m across, 2.4 m of side damping, no
    bottom damping) run with ``settings``: settled 1 s, ballasted to the design draft as
    run_scene does, then to ``duration`` [s]. Returns (rows, rest): rows (columns, every 5th
    step) t [s], heave [m], heave velocity [m/s], the whole float's heave force [N] and the
    elevation [m] at each of ``radii`` [m]; rest (the fluid's load on the float at rest,
    before the trim, and its weight) [N]."""
    from wectool.scene import load_scene
    from wectool.sph.output import Probe, sample
    from wectool.tanks.general import general_tank
    from wectool.tanks.presets import radiation_spec

    scene = load_scene(CASE130)
    tank = general_tank(radiation_spec(scene.device, settings, force=scene.force, plan=14.4, side_damping=2.4,
                                       bottom_damping=0.0), settings)
    sim = tank.simulation()
    sim.settle(1.0)
    body, rows = tank.bodies[0], []
    trim = body.trim_to(sim)
    probes = [Probe(f"eta_{r:g}", "elevation", (r, 0.0, 0.0)) for r in radii]
    while sim.t < duration:
        sim.step()
        if sim.steps % 5 == 0:
            eta = sample(sim, probes)
            rows.append((sim.t, body.heave, body.heave_velocity, body.fluid_force[2] / body.fraction,
                         *(float(eta[pr.name][0]) for pr in probes)))
    weight = body.mass * body.gravity
    return np.array(rows).T, (weight - trim, weight)


def _on_grid(t, rows):
    """Heave, heave velocity and heave force of :func:`_case130_series` rows interpolated to t."""
    return [np.interp(t, rows[0], rows[i]) for i in (1, 2, 3)]


@pytest.fixture(scope="module")
def axi_and_3d():
    """Case130 in the same tank (:func:`_case130_series`) at the same dp (0.15 m, what a
    quarter domain costs here, rounded to the waterline as the r-z runs round it: 0.88/6 =
    0.1467 m; the 3D lattice's points inside the hull then cover a disc of radius 0.876 m,
    at 0.15 m one of 0.896 m) and the same h (h/dp = 2.12, the axisymmetric presets' coefh
    1.5; coefh = 1.5*sqrt(2/3) in 3D), axisymmetric and 3D quarter domain, both with the
    presets' particle shifting and free-slip walls: {name: (t, z, v, F)} on one grid from
    0.5 s. It prints each float's load at rest (before the trim) and the radiated wave per
    unit heave at r = 1.5 and 2 m, |eta/z| at 0.6 Hz over the second half."""
    dp, duration = 0.15, 6.0
    t = np.arange(0.5, duration - 0.1, 0.01)
    out = {}
    axi = _preset_settings(dp)
    for name, s in (("axi", axi), ("3d", rz_stiffness.quarter_settings(axi))):
        r, (rest, weight) = _case130_series(s, duration)
        out[name] = (t, *_on_grid(t, r))
        heave = _late_amplitude(r[0], r[1])
        wave = [_late_amplitude(r[0], r[k]) / heave for k in (4, 5)]
        print(f"{name}: rest load {rest:.0f} N on a {weight:.0f} N float; |eta/z| at 1.5 m {wave[0]:.3f}, "
              f"at 2 m {wave[1]:.3f}")
    return out


def _late_amplitude(t, x):
    """Amplitude at the 0.6 Hz forcing of x(t) over the second half of the record."""
    from wectool.domain.metrics import harmonic_fit

    late = t > t[-1] / 2
    return abs(harmonic_fit(t[late], x[late], 0.6))


def _force_damping(t, z, force):
    """Damping [N s/m] the fluid force carries at the 0.6 Hz forcing over the second half of
    the record: -Im(F/z)/omega of the harmonic fits (F = -(K - omega^2 A) z - B dz/dt)."""
    from wectool.domain.metrics import harmonic_fit

    late, omega = t > t[-1] / 2, 2.0 * math.pi * 0.6
    ratio = harmonic_fit(t[late], force[late] - force[late].mean(), 0.6) / harmonic_fit(t[late], z[late], 0.6)
    return -ratio.imag / omega


QUARTER_AT_6_DP = ("at 6 dp per float radius the r-z and 3D quarter-domain hulls make the same wave (|eta/z| within "
                   "1 % at r = 1.5-2 m) but their forces' damping differs by 11-16 %, and the coarse float is forced at "
                   "its resonance, where it heaves as 1/damping: the r-z float heaves 8-11 % more (134 vs 121 mm), "
                   "its force is 8.7 % larger, d1_z 0.954, d1_v 0.953")


@pytest.mark.slow
@pytest.mark.xfail(reason=QUARTER_AT_6_DP, strict=True)
def test_force_matches_3d_quarter_domain(axi_and_3d):
    """The fluid force amplitude on the float over the second half, axisymmetric vs 3D
    quarter domain at the same dp and h: within 3 %."""
    (t, _, _, fa), (_, _, _, fb) = axi_and_3d["axi"], axi_and_3d["3d"]
    a, b = _late_amplitude(t, fa), _late_amplitude(t, fb)
    print(f"force amplitude: axisymmetric {a:.0f} N, 3D quarter {b:.0f} N")
    assert abs(a / b - 1.0) < 0.03


@pytest.mark.slow
@pytest.mark.xfail(reason=QUARTER_AT_6_DP, strict=True)
def test_motion_matches_3d_quarter_domain(axi_and_3d):
    """Heave z and v from 0.5 s, axisymmetric vs 3D quarter domain at the same dp and h:
    index of agreement d1 >= 0.98."""
    from wectool.domain.metrics import index_of_agreement

    (t, za, va, _), (_, zb, vb, _) = axi_and_3d["axi"], axi_and_3d["3d"]
    d1_z, d1_v = index_of_agreement(za, zb), index_of_agreement(va, vb)
    amp = [_late_amplitude(t, z) * 1e3 for z in (za, zb)]
    print(f"axisymmetric vs 3D quarter: d1_z = {d1_z:.3f}, d1_v = {d1_v:.3f}, heave amplitude {amp[0]:.0f} vs "
          f"{amp[1]:.0f} mm, mean {za.mean() * 1e3:.1f} vs {zb.mean() * 1e3:.1f} mm")
    assert d1_z >= 0.98 and d1_v >= 0.98


def _quarter_reference(n: int) -> Path:
    """The stored 3D quarter-domain run of Case130 at dp 0.88/n (n cells per float radius;
    tests/data/make_case130_quarter_reference.py writes it)."""
    return Path(__file__).parent / "data" / f"case130_quarter_3d_n{n}.csv"


STORED_3D = {  # (n_rz, n_3d): the reason a pair is below the target (xfail), or None
    (11, 11): None,
    (15, 12): None,  # the corner 2.73 dp down, outside the band of lattice phase that adds damping
    (22, 12): None,  # the quick preset's 0.04 m: the corner on a row face (4.00 dp down)
    (12, 12): "at 0.0733 m the fluid's rows put the hull's wall-cone corner (z = -0.16 m, 2.18 dp down) 0.18 dp "
              "below a row face, where the r-z float's force carries 10 % more damping (B 2120 against the 3D quarter's "
              "1931 N s/m; moving the corner to 0.13 or 0.19 m gives 1918 and 1906; docs/axisymmetric.md), which the 3D "
              "lattice averages around the circumference: d1_z 0.964, d1_v 0.963, force -6.3 %",
    (18, 12): "at 0.0489 m the corner is 3.27 dp down, in the same band of lattice phase (B 1988 N s/m against the 3D "
              "quarter's 1931): d1_z 0.978, d1_v 0.982, force -2.2 %",
}


@pytest.mark.slow
@pytest.mark.parametrize("n_rz, n_3d", [
    pytest.param(*pair, marks=() if why is None else pytest.mark.xfail(reason=why, strict=True))
    for pair, why in STORED_3D.items()])
def test_run_matches_stored_3d_quarter_domain(n_rz, n_3d):
    """The r-z float at dp 0.88/n_rz against the 3D quarter domain stored at 0.88/n_3d: heave
    z and v d1 >= 0.98 from 0.5 s, the force within 3 % over the second half: at the same
    dp (n_rz = n_3d), and the r-z float at finer dp (n_rz 15, 18: the study's 0.0489 m,
    22: the quick preset's 0.04 m) against the finer stored 3D run. The two
    stored 3D runs (n = 11 and 12) agree with each other at d1_z 0.987."""
    from wectool.domain.metrics import index_of_agreement

    ref = np.loadtxt(_quarter_reference(n_3d), delimiter=",").T
    rows, _ = _case130_series(_preset_settings(0.88 / n_rz), ref[0, -1])
    t = np.arange(0.5, ref[0, -1] - 0.1, 0.01)
    (za, va, fa_t), (zb, vb, fb_t) = _on_grid(t, rows), _on_grid(t, ref)
    d1_z, d1_v = index_of_agreement(za, zb), index_of_agreement(va, vb)
    fa, fb = (_late_amplitude(t, f) for f in (fa_t, fb_t))
    damping = [_force_damping(t, z, f) for z, f in ((za, fa_t), (zb, fb_t))]
    print(f"r-z at {0.88 / n_rz:.4f} m vs the stored 3D quarter at {0.88 / n_3d:.4f} m: d1_z = {d1_z:.3f}, "
          f"d1_v = {d1_v:.3f}, force {fa:.0f} vs {fb:.0f} N, damping {damping[0]:.0f} vs {damping[1]:.0f} N s/m")
    assert d1_z >= 0.98 and d1_v >= 0.98
    assert abs(fa / fb - 1.0) < 0.03
