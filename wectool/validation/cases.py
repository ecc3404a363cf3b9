"""The validation cases: each model against an independent reference.

A case function runs the model, compares it with its reference (published data, an
analytic solution, a conservation law) and returns a ``Comparison``: the checks with their
tolerances, a table and the curves of its figure. The tests assert ``failures()`` is empty,
and ``python -m wectool.validation`` writes the same comparisons as the validation report,
so the report's figures are the ones the tests assert. SI units throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wectool import sph
from wectool.bem import heave_resonance, solve
from wectool.domain.device import AxisymmetricHull, Device, wavebot
from wectool.domain.metrics import harmonic_fit, index_of_agreement
from wectool.domain.signals import MonochromaticForce
from wectool.domain.waves import RegularWave, wavelength, wavenumber
from wectool.fast.cummins import Cummins
from wectool.fast.frequency import FrequencyModel
from wectool.validation import references
from wectool.validation.rz_stiffness import measure

RHO, G = 1000.0, 9.81


@dataclass(frozen=True)
class Check:
    """One asserted figure: ``value`` must be ``<=`` (or ``>=``) ``limit``."""

    quantity: str
    value: float
    limit: float
    relation: str = "<="

    @property
    def passed(self) -> bool:
        if not math.isfinite(self.value):
            return False
        return self.value <= self.limit if self.relation == "<=" else self.value >= self.limit


@dataclass(frozen=True)
class Curve:
    """A line of a panel, drawn as a "line" or as "points"."""

    label: str
    x: np.ndarray
    y: np.ndarray
    kind: str = "line"


@dataclass(frozen=True)
class Panel:
    xlabel: str
    ylabel: str
    curves: tuple[Curve, ...]


@dataclass
class Comparison:
    """A model against its reference: what ran, what it is checked against, the checks, a
    table (header, rows) and the panels of its figure."""

    key: str
    title: str
    model: str
    reference: str
    checks: list[Check]
    table: tuple[tuple[str, ...], list[tuple]]
    panels: list[Panel] = field(default_factory=list)

    def failures(self) -> list[str]:
        return [f"{c.quantity} = {c.value:.4g}, needs {c.relation} {c.limit:.4g}" for c in self.checks
                if not c.passed]


# -- BEM ---------------------------------------------------------------------------------------

def hemisphere_device(a: float = 1.0) -> Device:
    """A floating hemisphere of radius ``a`` [m], neutrally buoyant, free in surge, heave, pitch."""
    th = np.linspace(0, np.pi / 2, 201)
    prof = np.array([(0, 0.0)] + [(a * np.cos(t), -a * np.sin(t)) for t in th])
    prof[-1, 0] = 0
    return Device(AxisymmetricHull(prof, name="hemisphere"), mass=RHO * 2 / 3 * np.pi * a**3,
                  dofs=("surge", "heave", "pitch"))


def bem_hemisphere(panel_size: float = 0.05) -> Comparison:
    """Heave added mass and damping of a floating hemisphere (a = 1 m, deep water) against
    Hulme (1982) for K a = 0.1-2.5, within 2 %; A(inf) against rho V / 2 (the image of the
    hemisphere in the free surface is a sphere), within 2 %."""
    ref = references.hulme_1982_hemisphere()
    ref = ref[(ref[:, 0] >= 0.1) & (ref[:, 0] <= 3.0)]
    om = np.sqrt(ref[:, 0] * G)
    hd = solve(hemisphere_device(), om, panel_size=panel_size, headings=())
    m = RHO * 2 / 3 * np.pi
    a = hd.added_mass[:, 0, 0] / m
    b = hd.radiation_damping[:, 0, 0] / (m * om)
    err_a, err_b = np.abs(a / ref[:, 1] - 1), np.abs(b / ref[:, 2] - 1)
    a_inf = hd.added_mass_inf[0, 0] / m
    panels = hd.mesh.get("panels")
    return Comparison(
        "bem_hemisphere", "BEM: floating hemisphere in heave",
        f"wectool.bem.solve, {panels} panels of {panel_size} a, irregular-frequency lid, deep water",
        "Hulme (1982), J. Fluid Mech. 121, heave table",
        [Check("max |A/A_Hulme - 1|", float(err_a.max()), 0.02),
         Check("max |B/B_Hulme - 1|", float(err_b.max()), 0.02),
         Check("|A(inf) / (rho V / 2) - 1|", abs(a_inf / 0.5 - 1), 0.02)],
        (("K a", "A / (rho 2/3 pi a^3)", "Hulme", "B / (rho 2/3 pi a^3 omega)", "Hulme"),
         [(k, x, xr, y, yr) for k, x, xr, y, yr in zip(ref[:, 0], a, ref[:, 1], b, ref[:, 2])]),
        [Panel("K a = omega^2 a / g", "A / (rho 2/3 pi a^3),  B / (rho 2/3 pi a^3 omega)", (
            Curve("A, wectool", ref[:, 0], a), Curve("A, Hulme 1982", ref[:, 0], ref[:, 1], "points"),
            Curve("B, wectool", ref[:, 0], b), Curve("B, Hulme 1982", ref[:, 0], ref[:, 2], "points")))])


def wavebot_resonance(panel_size: float = 0.1) -> Comparison:
    """The WaveBot's heave resonance (the zero of Im Zi = omega (M + A) - K / omega, M = 858
    kg) at the study's depths, within 0.03 Hz of the 0.65 Hz the study reads off its
    impedance plot for experiment, SPH and WAMIT alike (an approximate reading)."""
    study = references.wavebot_study()
    mass = study["device"]["rigid_body_mass_kg"]
    f_study = study["radiation_multisine_case063_mask2b"]["resonance_hz_all_methods"]
    dev = wavebot()
    om = 2 * np.pi * np.linspace(0.5, 0.8, 7)
    rows, checks = [], []
    for depth in (math.inf, 2.0, 1.5):
        hd = solve(dev, om, depth=depth, panel_size=panel_size, infinite_frequency=False)
        f_r, _, a_r = heave_resonance(hd, mass)
        rows.append((depth, f_r, a_r, f_study))
        checks.append(Check(f"|f_r - {f_study} Hz|, depth {depth:g} m [Hz]", abs(f_r - f_study), 0.03))
    return Comparison(
        "wavebot_resonance", "BEM: WaveBot heave resonance",
        f"wectool.bem.solve, WaveBot hull, {panel_size} m panels, 0.5-0.8 Hz",
        "Ropero-Giralda et al. (2021): about 0.65 Hz for experiment, SPH and WAMIT",
        checks, (("depth [m]", "f_r [Hz]", "A(f_r) [kg]", "study [Hz]"), rows))


# -- waves and the fast model ------------------------------------------------------------------

def dispersion() -> Comparison:
    """The dispersion relation: residual of omega^2 = g k tanh(k h) at machine precision over
    depths 0.01 m-10 km and omega 1e-3-30 rad/s, its deep (exact at infinite depth) and shallow limits, and the study's wavelengths (3.70 m at
    T = 1.54 s, 3.90 m at T = 1.58 s in 2 m of water) within 2 cm."""
    study = references.wavebot_study()
    omega = np.geomspace(1e-3, 30.0, 400)
    resid = max(float(np.max(np.abs(omega**2 - G * wavenumber(omega, h) * np.tanh(wavenumber(omega, h) * h))
                               / omega**2)) for h in (0.01, 0.5, 2.0, 50.0, 1e4))
    deep = float(np.max(np.abs(wavenumber(omega, 1e3) / (omega**2 / G) - 1)[omega > 1.0]))
    infinite = float(np.max(np.abs(wavenumber(omega, math.inf) / (omega**2 / G) - 1)))
    shallow = float(np.max(np.abs(wavenumber(omega[:50], 1e-4) / (omega[:50] / math.sqrt(G * 1e-4)) - 1)))
    rows, checks = [], [Check("max |omega^2 - g k tanh(kh)| / omega^2", resid, 1e-13),
                        Check("deep water: max |k g / omega^2 - 1|, h = 1 km", deep, 1e-13),
                        Check("infinite depth: max |k g / omega^2 - 1|", infinite, 0.0),
                        Check("shallow water: max |k sqrt(g h) / omega - 1|, h = 0.1 mm", shallow, 1e-4)]
    for case in ("static_case004_mask1", "dynamic_case149_mask3"):
        c = study[case]
        lam = float(wavelength(c["wave_period_s"], study["wave_tank"]["depth_m"]))
        rows.append((case.split("_")[1], c["wave_period_s"], lam, c["wavelength_m"]))
        checks.append(Check(f"|wavelength - study|, T = {c['wave_period_s']} s [m]", abs(lam - c["wavelength_m"]), 0.02))
    return Comparison("dispersion", "Waves: linear dispersion", "wectool.domain.waves.wavenumber (Newton on k h)",
                      "omega^2 = g k tanh(k h) and its limits; Ropero-Giralda et al. (2021) wavelengths",
                      checks, (("case", "T [s]", "wavelength [m]", "study [m]"), rows))


def cummins_steady_state(hydro=None, duration: float = 120.0, dt: float = 0.01) -> Comparison:
    """Case130 (800 N at 0.60 Hz, ramped over 5 s) on the BEM WaveBot: the Cummins model's
    steady state (last 10 periods) against the frequency-domain response, amplitude within
    1 %, phase within 0.01 rad, d1 over 0.99."""
    dev = wavebot()
    if hydro is None:
        hydro = solve(dev, 2 * np.pi * np.linspace(0.1, 1.6, 31), panel_size=0.08)
    force = MonochromaticForce(800.0, 0.60, ramp_time=5.0)
    fd = FrequencyModel(dev, hydro).response_to_force(800.0, force.omega)
    ts = Cummins(dev, hydro).run(duration, dt, force)
    last = ts.t >= ts.t[-1] - 10 / 0.6
    checks, rows = [], []
    for name, ref in (("z", fd.z), ("v", fd.v)):
        x = getattr(ts, name)[last]
        amp = harmonic_fit(ts.t[last], x, 0.6)
        d1 = index_of_agreement(x, np.real(ref * np.exp(1j * force.omega * ts.t[last])))
        rows.append((name, abs(amp), abs(ref), float(np.angle(amp / ref))))
        checks += [Check(f"|{name}| Cummins / frequency - 1", abs(abs(amp) / abs(ref) - 1), 0.01),
                   Check(f"phase of {name}, Cummins - frequency [rad]", abs(float(np.angle(amp / ref))), 0.01),
                   Check(f"d1 of {name} against the frequency-domain response", d1, 0.99, ">=")]
    t = ts.t[last]
    return Comparison(
        "cummins_steady_state", "Fast model: Cummins against the frequency domain",
        f"wectool.fast.cummins.Cummins, {duration:g} s at dt {dt:g} s, BEM WaveBot coefficients (deep water)",
        "the frequency-domain response z = F / (i omega Zi) of the same coefficients",
        checks, (("series", "Cummins amplitude", "frequency-domain amplitude", "phase difference [rad]"), rows),
        [Panel("t [s]", "heave z [m]", (Curve("Cummins", t, ts.z[last]),
                                        Curve("frequency domain", t[::8], np.real(fd.z * np.exp(1j * force.omega * t[::8])),
                                              "points")))])


# -- SPH ---------------------------------------------------------------------------------------

def tank_case(dim, dp, length, depth, wall=None, width=None, **settings):
    """Still water of ``depth`` in a box tank [0, length] (x) (x [0, width] in 3D)."""
    s = sph.Settings(dim=dim, dp=dp, **settings)
    w = 0.0 if dim == 2 else (width or length)
    case = sph.Case(dim, dp)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (length, w, depth)), dp, dim), surface=depth)
    case.add_boundary("tank", *sph.tank_walls((0, 0, 0), (length, w, wall or 1.5 * depth), dp, dim,
                                        sph.layers_for(s.h, dp)))
    return case, s


def dambreak_case(dp, **settings):
    """Koshizuka & Oka (1996): 1 m x 2 m column at the left wall of a 4 m tank."""
    s = sph.Settings(dim=2, dp=dp, **settings)
    t = sph.layers_for(s.h, dp)
    case = sph.Case(2, dp)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (1.0, 0, 2.0)), dp, 2), surface=2.0)
    case.add_boundary("tank", *sph.tank_walls((0, 0, 0), (4.0, 0, 2.5), dp, 2, t))
    domain = ((-t - 0.2, 0, -t - 0.2), (4 + t + 0.2, 0, 4.0))
    return case, s, domain


def dambreak_experiment() -> np.ndarray:
    """Koshizuka & Oka's surge front (t [s], x [m]) while it is still inside the 4 m tank."""
    data = references.koshizuka_oka_1996_dambreak()
    return data[data[:, 1] < 3.95]


def dambreak_fronts(dp, times, **settings) -> np.ndarray:
    """The surge front (the foremost fluid particle's x [m]) of the SPH dam break at ``times``."""
    case, s, domain = dambreak_case(dp, **settings)
    sim = sph.Simulation(case, s, domain=domain)
    out = []
    for t in times:
        sim.run(t, progress=False)
        out.append(sim.particles.pos[0, sim.particles.fluid].max())
    return np.array(out)


def dam_break(dp: float = 0.05, integrator: str = "symplectic", boundary: str = "mdbc") -> Comparison:
    """2-D dam break: the SPH surge front against the experiment with no time shift, d1 at
    least 0.80, and nowhere behind it by more than 0.1 m (an instant release leads the
    experiment's gate opening)."""
    ref = dambreak_experiment()
    x = dambreak_fronts(dp, ref[:, 0], integrator=integrator, boundary=boundary)
    d1 = index_of_agreement(x, ref[:, 1])
    lag = float(np.max(ref[:, 1] - x))
    return Comparison(
        f"dam_break_{integrator}_{boundary}", f"SPH: 2-D dam break ({integrator}, {boundary.upper()})",
        f"wectool.sph, dp {dp:g} m, {integrator} integrator, {boundary.upper()} walls",
        "Koshizuka & Oka (1996), experimental surge front",
        [Check("d1 of the front against the experiment", d1, 0.80, ">="),
         Check("largest lag behind the experiment [m]", lag, 0.1)],
        (("t [s]", "SPH front [m]", "experiment [m]"), list(zip(ref[:, 0], x, ref[:, 1]))),
        [Panel("t [s]", "surge front x [m]", (Curve("SPH", ref[:, 0], x),
                                               Curve("Koshizuka & Oka 1996", ref[:, 0], ref[:, 1], "points")))])


def fluid_speeds(sim) -> np.ndarray:
    """The fluid particles' speeds [m/s]."""
    p = sim.particles
    return np.sqrt((p.vel[:, p.fluid] ** 2).sum(axis=0))


def settle_tank(dim, dp, length, depth, t_end, width=None, **settings) -> dict:
    """Still water in a box tank run to ``t_end`` [s]; over its last 0.25 s (sound waves
    averaged out) the probes' pressure error against rho g (surface - z) at 0.1-0.7 of the
    depth, the largest speed over sqrt(g h), the surface elevation at three gauges, and the
    fluid's particle count and mass at the start and the end."""
    case, s = tank_case(dim, dp, length, depth, width=width, **settings)
    w = 0.0 if dim == 2 else (width or length) / 2
    zs = np.array([0.1, 0.3, 0.5, 0.7]) * depth
    xs = np.linspace(0.25, 0.75, 3) * length
    probes = [sph.Probe(f"p{k}", "pressure", (length / 2, w, z)) for k, z in enumerate(zs)]
    probes += [sph.Probe(f"eta{k}", "elevation", (x, w, 0)) for k, x in enumerate(xs)]
    sim = sph.Simulation(case, s, probes=probes)
    mass0, n0 = sim.particles.mass * sim.particles.nf, sim.particles.nf
    sim.run(t_end - 0.25, progress=False)
    rows, vmax = [], []

    def record(sim):
        rows.append(sim.sample())
        vmax.append(fluid_speeds(sim).max())

    sim.run(t_end, progress=False, callback=record)
    mean = {k: np.mean([r[k] for r in rows], axis=0) for k in rows[0]}
    eta = np.array([mean[f"eta{k}"][0] for k in range(len(xs))])
    surface = eta.mean()
    pressure = np.array([mean[f"p{k}"][0] for k in range(len(zs))])
    hydrostatic = s.rho0 * s.gravity * (surface - zs)
    return dict(z=zs, pressure=pressure, hydrostatic=hydrostatic, p_err=pressure / hydrostatic - 1,
                vmax=max(vmax) / math.sqrt(s.gravity * depth), eta=eta, depth=depth, dp=dp,
                n=(n0, sim.particles.nf), mass=(mass0, sim.particles.mass * sim.particles.nf))


def still_water(dim: int = 2, dp: float = 0.02, length: float = 0.4, depth: float = 0.3, t_end: float = 4.0,
                width=None) -> Comparison:
    """Still water with mDBC walls: pressure within 2 % of hydrostatic, residual speed under
    1 % of sqrt(g h), no particle or mass lost (exactly), the surface flat and at its depth
    within dp / 2."""
    r = settle_tank(dim, dp, length, depth, t_end, width=width)
    return Comparison(
        f"still_water_{dim}d", f"SPH: still water ({dim}-D)",
        f"wectool.sph, {length:g} m tank, {depth:g} m of water, dp {dp:g} m, mDBC, {t_end:g} s",
        "hydrostatics p = rho g (eta - z); rest; mass conservation",
        [Check("max |p / (rho g (eta - z)) - 1|", float(np.max(np.abs(r["p_err"]))), 0.02),
         Check("max speed / sqrt(g h)", r["vmax"], 0.01),
         Check("fluid particles lost", float(r["n"][0] - r["n"][1]), 0.0),
         Check("fluid mass lost [kg]", float(r["mass"][0] - r["mass"][1]), 0.0),
         Check("surface flatness (range of 3 gauges) / dp", float(np.ptp(r["eta"])) / dp, 0.5),
         Check("|mean surface - depth| / dp", abs(float(r["eta"].mean()) - depth) / dp, 0.5)],
        (("z [m]", "SPH p [Pa]", "rho g (eta - z) [Pa]", "error"),
         list(zip(r["z"], r["pressure"], r["hydrostatic"], r["p_err"]))),
        [Panel("pressure [Pa]", "z [m]", (Curve("SPH", r["pressure"], r["z"], "points"),
                                          Curve("rho g (eta - z)", r["hydrostatic"], r["z"])))])


def flume_wave(height: float = 0.045, period: float = 1.5, depth: float = 0.3, duration: float = 4.8) -> Comparison:
    """A 2-D piston flume at dp = h/10 with a beach: the paddle stroke follows first-order
    wavemaker theory (Biesel's transfer function) within 0.1 %, and one wavelength away the
    developed wave has the target height within 20 % (H = 1.5 dp); the mean level stays
    within 5 mm."""
    from wectool.sph.wavemaker import stroke_ratio
    from wectool.tanks.flume import flume

    wave = RegularWave(height, period, depth=depth)
    dp = depth / 10
    fl = flume(wave, dp, toe=1.5 * wave.length, probe_x=[wave.length], ramp=1.5, absorb=False,
               settings=sph.Settings(dim=2, integrator="verlet"))
    fl.piston.record = True
    rec = fl.run(duration, every=0.02)
    hist = np.array(fl.piston.history)
    late = hist[:, 0] > 1.5
    stroke = 0.5 * (hist[late, 1].max() - hist[late, 1].min())
    theory = 0.5 * height * stroke_ratio(wave.k * depth)
    a = fl.analyse(rec, duration - wave.period, duration)
    t = np.asarray(rec["t"])
    eta = np.asarray(rec["wg1"])
    return Comparison(
        "flume_wave", "SPH: regular waves from a piston",
        f"wectool.tanks.flume, h {depth:g} m, dp {dp:g} m, H {height:g} m, T {period:g} s (k h {wave.k * depth:.2f})",
        "first-order piston wavemaker theory (Biesel & Suquet 1951; Dean & Dalrymple 1991, ch. 6)",
        [Check("|stroke / theory - 1|", abs(stroke / theory - 1), 1e-3),
         Check("|wave height / target - 1|, one wavelength out", abs(a["height_wg1"] / height - 1), 0.2),
         Check("|mean level| [m]", abs(float(np.nanmean(eta))), 0.005)],
        (("quantity", "SPH", "theory"), [("paddle half-stroke [m]", stroke, theory),
                                         ("wave height one wavelength out [m]", a["height_wg1"], height)]),
        [Panel("t [s]", "eta one wavelength out [m]", (
            Curve("SPH", t, eta),
            Curve("target crest and trough +-H/2, over the analysed period",
                  np.array([duration - wave.period] * 2 + [duration] * 2), 0.5 * height * np.array([1, -1, 1, -1]),
                  "points")))])


def heaved_wavebot(settings, z, dz_dt, radius: float, depth: float = 1.5, **damping):
    """The WaveBot in a calm r-z tank of ``radius`` and ``depth`` [m] (``damping``: calm_tank's
    side_damping and bottom_damping [m]), its heave prescribed: z(t) [m], dz/dt(t) [m/s]."""
    from wectool.sph.bodies import RigidBody, hull_shape
    from wectool.tanks.presets import calm_tank

    dev = wavebot()
    body = RigidBody.from_device(dev, "body", dofs=("heave",), prescribed=(
        lambda t: np.array([0.0, 0.0, z(t)]), lambda t: np.array([0.0, 0.0, dz_dt(t)])))
    return calm_tank(settings, depth, radius, body_shape=hull_shape(dev.hull), body=body, **damping).simulation()


def rz_quasi_static_stiffness(dp: float = 0.08, hull: str = "wavebot") -> Comparison:
    """The r-z float (the WaveBot by default) moved slowly down by dp/2 and held, against the
    held float (:func:`wectool.validation.rz_stiffness.measure`): its fluid force rises by
    the exact hydrostatic rho g (V(dz - eta) - V(0)) (the closed tank's level rises by eta)
    within 1 %, and the fluid within h of its wetted hull, deeper than h, carries
    rho g depth within 1 %."""
    r = measure(hull, dp)
    t, rise, hydrostatic = r.series
    return Comparison(
        "rz_quasi_static_stiffness", "SPH: r-z float pushed slowly down (hydrostatic stiffness)",
        f"wectool.sph r-z tank (radius 3.6 m, 1.5 m deep), dp {r.dp:.4g} m, h/dp 2.12, the {hull} moved "
        f"by {r.offsets[-1]:.4g} m over 2 s and held 4 s, less the float held at 0",
        "the hull's exact hydrostatics (wectool.domain.hull) in the closed tank: rho g (V(dz - eta) - V(0))",
        [Check("|force rise / hydrostatic - 1|", abs(float(r.ratio[-1]) - 1.0), 0.01),
         Check("|hull pressure / rho g depth - 1|, within h of the hull", abs(r.pressure_ratio - 1.0), 0.01)],
        (("quantity", "value"), [("force rise [N]", float(r.rise[-1])), ("hydrostatic [N]", float(r.exact[-1])),
                                 ("ratio", float(r.ratio[-1])), ("hull pressure / rho g depth", r.pressure_ratio),
                                 ("load at rest / rho g V", r.rest_ratio)]),
        [Panel("t [s]", "fluid force, moved - held [N]", (
            Curve("SPH", t, rise), Curve("hydrostatic", t[::10], hydrostatic[::10], "points")))])


def case130_axisymmetric(preset: str = "quick", out=None) -> Comparison:
    """Case130 (800 N at 0.60 Hz forced heave, calm water, 26 s) in the axisymmetric SPH
    tank against the Cummins model with BEM coefficients: d1 over 0.92 for heave and its
    velocity (the study: 0.96 against the experiment at dp 3 cm)."""
    import tempfile

    from wectool.hybrid.comparison import fast_prediction
    from wectool.runners.sph import run_scene
    from wectool.scene import scene_from_dict
    from wectool.tanks.run import read_series

    study = references.wavebot_study()
    case = study["radiation_monochromatic_case130_mask3"]
    scene = scene_from_dict({
        "scene": {"name": "Case130", "test": "forced_radiation", "method": "sph"},
        "device": {"preset": "wavebot"},
        "force": {"signal": "monochromatic", "amplitude": case["force_amplitude_N"],
                  "frequency": case["frequency_hz"]},
        "tank": {"depth": study["radiation_tank"]["depth_m"]},
        "run": {"duration": case["simulated_time_s"], "dt": 0.005},
        "sph": {"preset": preset}})
    with tempfile.TemporaryDirectory() as tmp:
        h5, _ = run_scene(scene, out or tmp, progress=False)
        s = read_series(h5)
    a, t = s["attrs"], s["time"]
    linear = fast_prediction(scene, t)
    paper = case["runs"][0]
    return Comparison(
        "case130_axisymmetric", "SPH: WaveBot Case130, forced heave (axisymmetric)",
        f"wectool.sph r-z tank, preset {preset}: dp {a['dp']:.4g} m, {a['particles']} particles, "
        f"{a['steps']} steps, {a['wall_s']:.0f} s of wall time",
        f"the Cummins model with BEM coefficients; the study: d1 {paper['d1_z']} against experiment "
        f"at dp {paper['dp_cm']:g} cm ({paper['particles']:.3g} particles, {paper['runtime_h']} GPU-hours)",
        [Check("d1 of heave against the linear model", float(a["d1_z"]), 0.92, ">="),
         Check("d1 of heave velocity against the linear model", float(a["d1_v"]), 0.92, ">="),
         Check("simulated time reached [s]", float(t[-1]), case["simulated_time_s"] - 1e-9, ">=")],
        (("quantity", "wectool", "study"), [("d1_z", a["d1_z"], paper["d1_z"]), ("d1_v", a["d1_v"], paper["d1_v"]),
                                            ("particles", a["particles"], paper["particles"])]),
        [Panel("t [s]", "heave z [m]", (Curve("SPH", t, s["heave"]),
                                        Curve("Cummins, BEM coefficients", linear.t[::10], linear.z[::10], "points")))])


#: The report's cases, cheapest first: (function, keyword arguments, slow). A slow case runs
#: for minutes (its test is marked slow); ``python -m wectool.validation --quick`` leaves it out.
CASES = (
    (dispersion, {}, False),
    (bem_hemisphere, {}, False),
    (wavebot_resonance, {}, False),
    (cummins_steady_state, {}, False),
    (still_water, {}, False),
    (dam_break, {}, False),
    (dam_break, {"integrator": "verlet", "boundary": "dbc"}, False),
    (flume_wave, {}, False),
    (rz_quasi_static_stiffness, {}, False),
    (case130_axisymmetric, {}, True),
)
