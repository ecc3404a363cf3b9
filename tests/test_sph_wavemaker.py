"""Wavemaker theory and paddle options (fast): flap and second-order piston transfer
functions against published limits and linear theory, spectra, focused waves, limits and
bad input, and the absorption gauge at a still-water level away from z = 0."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from wectool.domain.errors import SceneError
from wectool.domain.waves import IrregularWave, RegularWave, jonswap, wavenumber
from wectool.sph.wavemaker import (
    Flap,
    Piston,
    bound_coefficient,
    flap_stroke_ratio,
    focused_wave,
    gauge_transfer,
    second_order_stroke,
    stroke_ratio,
    transfer,
)
from wectool.tanks.flume import flume

G = 9.81


# -- first order: flap against piston --------------------------------------------------------

def test_flap_transfer_function():
    """Dean & Dalrymple (1991) eq. 6.23 for a flap hinged on the floor,
    H/S = 4 sinh(kh)/(kh) * (kh sinh kh - cosh kh + 1)/(sinh 2kh + 2kh); in shallow water
    the flap needs twice the piston stroke (its mean displacement is half), in deep water
    both tend to S/H = 1/2, and a hinge far under the floor is a piston."""
    kh = np.array([0.3, 1.0, 2.5])
    dd = 4 * np.sinh(kh) / kh * (kh * np.sinh(kh) - np.cosh(kh) + 1) / (np.sinh(2 * kh) + 2 * kh)
    np.testing.assert_allclose(flap_stroke_ratio(kh), 1 / dd, rtol=1e-12)
    shallow = np.array([1e-3, 1e-2])
    np.testing.assert_allclose(flap_stroke_ratio(shallow) / stroke_ratio(shallow), 2.0, rtol=1e-4)
    assert flap_stroke_ratio(60.0) == pytest.approx(0.5 / (1 - 1 / 60.0), rel=1e-9)
    np.testing.assert_allclose(flap_stroke_ratio(kh, -1e5), stroke_ratio(kh), rtol=1e-4)
    # a hinge half-way up: between the bottom-hinged flap and the piston
    mid = flap_stroke_ratio(kh, 0.5)
    assert np.all((mid > flap_stroke_ratio(kh)) & (transfer(2 * math.pi / 1.5, 1.0) < 1e9))
    # transfer() in dimensional form: hinge 0.2 m above the floor of 0.4 m water
    w = 2 * math.pi / 1.3
    k = float(wavenumber(w, 0.4))
    assert transfer(w, 0.4, 0.2) == pytest.approx(flap_stroke_ratio(k * 0.4, 0.5), rel=1e-12)
    # far from the flap only the progressive wave is left
    assert gauge_transfer(w, 0.4, 3.0, hinge=0.0) == pytest.approx(np.exp(-1j * k * 3.0), abs=1e-6)
    # the absorption gain's profile factor: depth mean of the displacement profile
    wave = RegularWave(0.02, 1.3, depth=0.4)
    for hinge, mean in ((None, 0.5), (-0.2, 0.25), (-0.8, 0.75)):  # floor, mid-depth, h below the floor
        flap = Flap.from_wave("piston", wave, hinge=hinge)
        assert flap.profile_mean() == pytest.approx(mean, rel=1e-12)
    assert Piston.from_wave("piston", wave).profile_mean() == 1.0


def _flap_mode_velocity(omega, depth, s, modes=4000):
    """Horizontal velocity profile at the face of a bottom-hinged flap per unit i*omega*X,
    rebuilt from the elevation of each mode (progressive and evanescent) that
    gauge_transfer sums: the modes must add up to the paddle's own profile s/h."""
    from wectool.sph.wavetheory import evanescent_wavenumbers

    k = float(wavenumber(omega, depth))
    eta0 = 1j / float(transfer(omega, depth, 0.0))  # progressive elevation per unit X
    u = (G * k / omega) * eta0 * np.cosh(k * s) / np.cosh(k * depth)
    kap = evanescent_wavenumbers(omega, depth, modes)
    y = kap * depth
    kf = (depth * np.sin(y) + (np.cos(y) - 1) / kap) / depth
    eta_m = 4 * np.sin(y) * kf / (np.sin(2 * y) + 2 * y)
    u = u + np.sum(-1j * kap[:, None] * G * eta_m[:, None] * np.cos(np.outer(kap, s))
                   / (omega * np.cos(y)[:, None]), axis=0)
    return u / (1j * omega)


def test_flap_modes_rebuild_the_paddle_profile():
    """Completeness of the wavemaker modal solution (Dean & Dalrymple sec. 6.2): the sum of
    the modes' velocities at the face is the flap's linear profile (s/h)."""
    s = np.linspace(0.05, 0.35, 7)
    u = _flap_mode_velocity(2 * math.pi / 1.3, 0.4, s)
    np.testing.assert_allclose(u.real, s / 0.4, atol=2e-3)
    np.testing.assert_allclose(u.imag, 0.0, atol=2e-3)


# -- second order (piston, regular waves) ------------------------------------------------------

def test_bound_wave_limits():
    """Stokes second-order harmonic (Dean & Dalrymple eq. 11.8; Schaffer 1996 sec. 4):
    deep water k a^2/2, shallow water 3 a^2/(4 k^2 h^3)."""
    k = 2.0
    assert bound_coefficient(k, 50.0) == pytest.approx(k / 2, rel=1e-12)
    h = 0.005
    assert bound_coefficient(k, h) == pytest.approx(3 / (4 * k**2 * h**3), rel=1e-4)


def test_second_order_stroke_shallow_limit_madsen():
    """Madsen (1971, "On the generation of long waves", J. Geophys. Res. 76(36)): the
    second-order piston motion that suppresses the free second harmonic of a long wave is
    H^2/(32h) * (3 cosh(kh)/sinh^3(kh) - 2/m1) in amplitude, m1 = H/S, 90 degrees behind
    the elevation's square; the full-depth condition departs from this long-wave result as
    kh grows (the local terms: 5 % at kh = 0.6)."""
    h, a = 1.0, 0.01
    for kh, tol in ((0.05, 1e-5), (0.1, 1e-4)):
        k = kh / h
        w = math.sqrt(G * k * math.tanh(kh))
        x2 = second_order_stroke(a, w, h)
        madsen = (2 * a) ** 2 / (32 * h) * (3 * math.cosh(kh) / math.sinh(kh) ** 3 - 2 * stroke_ratio(kh))
        assert abs(x2) == pytest.approx(madsen, rel=tol)
        assert x2.imag < 0 and abs(x2.real) < 1e-8 * abs(x2)


@pytest.mark.parametrize("kh, hinge", [(0.4, None), (1.16, None), (2.5, None), (1.16, 0.0), (0.4, 0.3), (2.5, 0.3)])
def test_second_order_solution_satisfies_its_conditions(kh, hinge):
    """The second-order solution of a piston (hinge None) and of flaps hinged on the floor
    and 0.3 h above it, checked numerically against its boundary-value problem (Schaffer
    1996, eqs. for the superharmonics): the first-order modes give the paddle's velocity
    X1_t f(z) at the face and the target progressive amplitude; the forced second-order
    potentials satisfy g phi2_z + phi2_tt = -(|grad phi1|^2)_t + phi1_t (g phi1_z +
    phi1_tt)_z / g at z = 0 with the right side from finite differences of phi1; what they
    leave of the paddle condition phi2_x(0, z) = X2_t f - X1 f phi1_xx(0, z) + X1 f'
    phi1_z(0, z), projected by quadrature on the free mode cosh(k2 (z + h)), vanishes (no
    spurious free wave), and would not without X2 (to 1e-3 for a flap: the trapezoid rule
    on the kink of its profile at the hinge)."""
    from wectool.sph.wavemaker import second_order_solution

    h, a = 1.0, 0.02
    k = kh / h
    w = math.sqrt(G * k * math.tanh(kh))
    sol = second_order_solution(a, w, h, modes=100, hinge=hinge)
    K, P, K2, A2, x1, x2, k2 = sol["K"], sol["P"], sol["K2"], sol["A2"], sol["X1"], sol["X2"], sol["k2"]
    h = sol["depth"]
    s_h = -math.inf if hinge is None else sol["hinge"]

    def profile(z):  # f and f' of the paddle's displacement, s = z + h above the floor
        if math.isinf(s_h):
            return np.ones_like(z), np.zeros_like(z)
        above = z + h >= s_h
        return np.where(above, (z + h - s_h) / (h - s_h), 0.0), np.where(above, 1.0 / (h - s_h), 0.0)

    def phi1(x, z):
        return np.sum(P[:, None] * np.cos(np.outer(K, z + h)) * np.exp(-K * x)[:, None], axis=0)

    def phi2(x, z):
        return np.sum(A2[:, None] * np.cos(np.outer(K2, z + h)) * np.exp(-K2 * x)[:, None], axis=0)

    d = 1e-4
    z_in = np.linspace(-0.85 * h, -0.15 * h, 8)  # (not at a hinge: its kink converges slowly)
    u_face = (phi1(d, z_in) - phi1(-d, z_in)) / (2 * d)
    np.testing.assert_allclose(u_face, 1j * w * x1 * profile(z_in)[0], rtol=0.02, atol=1e-3 * abs(w * x1))
    assert -1j * w / G * P[0] * np.cos(K[0] * h) == pytest.approx(a, rel=1e-12)
    for x in (0.1 * h, 0.5 * h, 1.5 * h):
        zz = np.array([-2 * d, -d, 0.0, d, 2 * d])
        f = phi1(x, zz)
        fx = (phi1(x + d, zz) - phi1(x - d, zz)) / (2 * d)
        fz = np.gradient(f, d)
        bracket_z = np.gradient(G * fz - w * w * f, d)  # (g phi_z + phi_tt)_z
        rhs = -1j * w * (fx[2] ** 2 + fz[2] ** 2) + 0.5j * w / G * f[2] * bracket_z[2]
        p2 = phi2(x, zz)
        lhs = G * (p2[3] - p2[1]) / (2 * d) - 4 * w * w * p2[2]
        assert abs(lhs - rhs) < 1e-3 * abs(rhs)
    z = np.linspace(-h, 0.0, 4001)
    free = np.cosh(k2 * (z + h))
    f, df = profile(z)

    def projected(kv, coef, weight=1.0, mode=np.cos):  # int coef*weight*mode(K (z + h)) cosh(k2 (z + h)) dz
        return sum(coef[i:i + 1000] @ np.trapezoid(mode(np.outer(kv[i:i + 1000], z + h)) * weight * free, z, axis=1)
                   for i in range(0, len(kv), 1000))

    # without X2: -X1 f phi1_xx + X1 f' phi1_z (phi1_z = -K P sin) - phi2_x of the forced potentials
    left = (-0.5 * x1 * projected(K, K * K * P, f) - 0.5 * x1 * projected(K, K * P, df, np.sin)
            - projected(K2, -K2 * A2))
    residual = 2j * w * x2 * np.trapezoid(f * free, z) + left
    assert abs(residual) < (1e-4 if hinge is None else 1e-3) * abs(left)


def test_flap_second_order_stroke_limits():
    """A flap hinged far under the floor (200 h) is a piston at second order too (to the
    0.5 % its profile varies over the depth); in shallow water a flap hinged on the floor
    needs twice the piston's second-order stroke, as at first order: the volume it sweeps,
    X (h + eta)^2/(2h) against the piston's X (h + eta), gives (h/2) X2f_t + (X1f eta1)_t
    = h X2p_t + (X1p eta1)_t with X1f = 2 X1p, i.e. X2f = 2 X2p - X1p a/h, to O((kh)^2)."""
    h, a = 1.0, 0.01
    for kh in (0.05, 0.4, 1.16, 2.5):
        w = math.sqrt(G * kh / h * math.tanh(kh))
        assert second_order_stroke(a, w, h, hinge=-200.0) == pytest.approx(second_order_stroke(a, w, h), rel=0.01)
    for kh in (0.05, 0.1):
        w = math.sqrt(G * kh / h * math.tanh(kh))
        x2p, x2f = second_order_stroke(a, w, h), second_order_stroke(a, w, h, hinge=0.0)
        x1p = -1j * stroke_ratio(kh) * a
        assert abs(x2f / x2p - 2) < 4 * kh**2
        assert abs(x2f - (2 * x2p - x1p * a / h)) < kh**2 * abs(x2f)
    flap = Flap.from_wave("flap", RegularWave(0.04, 1.3, depth=0.4), order=2)  # the paddle moves by it
    assert flap.stroke2 == second_order_stroke(0.02, flap.omega[0], 0.4, hinge=0.0)


# -- target waves -----------------------------------------------------------------------------

@pytest.mark.parametrize("gamma", [1.0, 3.3])
def test_spectrum_and_irregular_components(gamma):
    """JONSWAP / Pierson-Moskowitz (gamma = 1; DNV-RP-C205 sec. 3.5.5) integrates to
    Hs^2/16; the seeded components carry it (to the discretisation) and are reproducible."""
    hs, tp = 0.12, 1.6
    m0 = quad(lambda w: float(jonswap(np.array([w]), hs, tp, gamma)[0]), 0.05, 60, limit=400, points=[3.9])[0]
    assert m0 == pytest.approx(hs**2 / 16, rel=1e-4)
    wave = IrregularWave(hs, tp, gamma, depth=2.0, duration=200.0, seed=7)
    assert 0.5 * np.sum(np.abs(wave.amplitudes) ** 2) == pytest.approx(hs**2 / 16, rel=0.01)
    np.testing.assert_array_equal(wave.amplitudes, IrregularWave(hs, tp, gamma, 2.0, 200.0, seed=7).amplitudes)
    assert not np.allclose(wave.amplitudes, IrregularWave(hs, tp, gamma, 2.0, 200.0, seed=8).amplitudes)
    pad = Piston.from_wave("piston", wave, ramp=5.0)
    assert pad.peak_period == pytest.approx(tp, rel=0.03)


def test_crest_bound_of_a_random_sea_and_its_wave_tank():
    """A sea of many random-phase components is Gaussian with variance m0 = Hs^2/16
    (Longuet-Higgins 1952): the paddle's crest bound is 4.5 rms = 1.125 Hs (the sum of the
    ~2000 magnitudes is eight times that), the sampled record over its repeat period stays
    below it, and the wave tank built for the sea rises above that record's highest crest
    without a wall several metres high; one regular component's bound is its amplitude."""
    from wectool.domain.device import wavebot
    from wectool.sph.settings import Settings
    from wectool.tanks.general import general_tank
    from wectool.tanks.presets import wave_spec

    hs = 0.1
    wave = IrregularWave(hs, 1.6, 3.3, depth=2.0, seed=7)  # 600 s repeat period
    pad = Piston.from_wave("piston", wave, ramp=3.2)
    assert len(pad.omega) > 1000
    assert pad.crest == pytest.approx(4.5 * hs / 4, rel=0.01)
    t = np.arange(0.0, wave.duration, 0.05)
    eta_max = float(np.max(np.abs(wave.elevation(t))))
    assert 2.5 * hs / 4 < eta_max < pad.crest
    assert Piston.from_wave("piston", RegularWave(0.11, 1.58, depth=2.0)).crest == pytest.approx(0.055, rel=1e-12)
    settings = Settings(dim=3, dp=0.1, coefsound=6.0, coefh=1.0, h_water=2.0)
    tank = general_tank(wave_spec(wavebot(), wave, settings), settings)
    top = float(tank.case.groups["piston"][0][:, 2].max())  # the paddle's (and the beach's) top
    assert eta_max < top < 10 * hs


def test_focused_wave_crests_meet_at_focus():
    """NewWave focusing (Tromans et al. 1991): every component's crest is at (x_f, t_f), so
    the elevation there is the linear sum of amplitudes and the largest in space and time;
    in time at the focus the group is the spectrum's autocorrelation,
    eta(x_f, t_f + tau) = crest * int S cos(omega tau) d omega / int S d omega."""
    xf, tf, crest = 4.0, 20.0, 0.04
    c = focused_wave(crest, 1.5, 0.5, xf, tf, duration=80.0)
    k = wavenumber(c.omega, 0.5)
    phase_at_focus = np.angle(c.amplitudes * np.exp(1j * (c.omega * tf - k * xf)))
    np.testing.assert_allclose(phase_at_focus, 0.0, atol=1e-9)
    assert float(c.elevation(tf, xf)) == pytest.approx(crest, rel=1e-12)
    t = np.linspace(tf - 10, tf + 10, 4001)
    assert t[np.argmax(c.elevation(t, xf))] == pytest.approx(tf, abs=0.01)
    lo, hi = 0.5 * 2 * math.pi / 1.5, 3.0 * 2 * math.pi / 1.5

    wq = np.linspace(lo, hi, 20001)  # continuous spectrum, trapezoid rule
    sq = jonswap(wq, 1.0, 1.5)
    m0 = np.trapezoid(sq, wq)
    for tau in (0.5, 1.0, 2.0):
        acf = np.trapezoid(sq * np.cos(wq * tau), wq) / m0
        assert float(c.elevation(tf + tau, xf)) == pytest.approx(crest * acf, abs=0.01 * crest)
    x = np.linspace(0.0, 8.0, 1601)
    eta_x = np.array([float(c.elevation(tf, xi)) for xi in x])
    assert x[np.argmax(eta_x)] == pytest.approx(xf, abs=0.01)
    with pytest.raises(SceneError):
        focused_wave(0.3, 1.5, 0.5, xf, tf)  # 2*crest/L_p beyond the breaking limit


# -- paddle options and bad input -------------------------------------------------------------

def test_start_ramp_and_second_order_motion():
    wave = RegularWave(0.08, 1.3, depth=0.4)
    pad = Piston.from_wave("piston", wave, start=2.0, ramp=2.6, order=2)
    assert pad.nominal(1.99) == (0.0, 0.0)
    t = np.linspace(2.0, 8.0, 6001)
    x, u = np.array([pad.nominal(ti) for ti in t]).T
    np.testing.assert_allclose(np.gradient(x, t)[1:-1], u[1:-1], atol=2e-4)
    late = t > 4.6 + 1e-9
    w = wave.omega
    fit = np.column_stack([np.cos(w * t[late]), -np.sin(w * t[late]), np.cos(2 * w * t[late]),
                           -np.sin(2 * w * t[late])])
    c = np.linalg.lstsq(fit, x[late], rcond=None)[0]
    assert complex(c[0], c[1]) == pytest.approx(pad.stroke[0], abs=1e-12)
    assert complex(c[2], c[3]) == pytest.approx(second_order_stroke(wave.amplitude, w, 0.4), abs=1e-12)


def test_acceleration_and_stroke_limits_refused():
    """A regular wave's steady paddle motion peaks at |X|, w|X|, w^2|X| (the ramp adds
    to the acceleration); limits below these are refused with the need in the message."""
    wave = RegularWave(0.1, 1.5, depth=0.5)
    ref = Piston.from_wave("piston", wave, ramp=15.0)
    x = abs(ref.stroke[0])
    w = wave.omega
    Piston.from_wave("piston", wave, ramp=15.0, max_displacement=1.01 * x, max_velocity=1.01 * w * x,
                     max_acceleration=1.02 * w * w * x)
    for name, need in (("max_displacement", x), ("max_velocity", w * x), ("max_acceleration", w * w * x)):
        with pytest.raises(SceneError, match=name):
            Piston.from_wave("piston", wave, ramp=15.0, **{name: 0.98 * need})
    with pytest.raises(SceneError, match="max_acceleration"):  # a short ramp needs more
        Piston.from_wave("piston", wave, ramp=0.3, max_acceleration=1.02 * w * w * x)
    # during the run the absorption correction may push the paddle past a limit: a warning
    # (once per limit), never a clipped motion
    pad = Piston.from_wave("piston", wave, ramp=15.0, max_displacement=1.01 * x)
    with pytest.warns(RuntimeWarning, match="max_displacement"):
        pad._watch_limits(20.0, 1.2 * x, 0.0)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pad._watch_limits(20.1, 1.3 * x, 0.0)


@pytest.mark.parametrize("kwargs, field", [
    ({"order": 3}, "order"), ({"order": True}, "order"), ({"drift_time": math.inf}, "drift_time"),
    ({"drift_time": 5.0, "drift_correction": False}, "drift_time"), ({"drift_correction": 1}, "drift_correction"),
    ({"start": -1.0}, "start"), ({"still_water": math.nan}, "still_water"), ({"max_velocity": -1.0}, "max_velocity"),
    ({"filter_time": 0.0}, "filter_time"),
])
def test_bad_paddle_options(kwargs, field):
    with pytest.raises(SceneError, match=field):
        Piston.from_wave("piston", RegularWave(0.05, 1.5, depth=0.5), **kwargs)


def test_bad_waves_refused():
    # Miche: H/L <= 0.142 tanh(kh); 0.1 at kh = 0.5 passes the deep-water 1/7 but not this
    h = 0.5
    k = 0.5 / h
    wave = RegularWave(0.1 * 2 * math.pi / k, 2 * math.pi / math.sqrt(G * k * math.tanh(0.5)), depth=h)
    with pytest.raises(SceneError, match="breaking limit"):
        Piston.from_wave("piston", wave)
    with pytest.raises(SceneError):
        Piston("piston", 0.0, [1.0], [math.nan], 0.5)
    with pytest.raises(SceneError):
        Piston("piston", 0.0, [-1.0], [0.01], 0.5)
    with pytest.raises(SceneError):
        RegularWave(0.1, -1.5, depth=0.5)
    with pytest.raises(SceneError, match="order"):
        Piston.from_wave("piston", IrregularWave(0.05, 1.5, depth=0.5, duration=50.0), order=2)
    with pytest.raises(SceneError, match="hinge"):
        Flap.from_wave("piston", RegularWave(0.05, 1.5, depth=0.5), still_water=0.4, hinge=0.5)


def test_absorption_gauge_follows_the_still_water_level(one_thread):
    """With the still water at z = 0.4 m the absorption gauge measures around that level
    (its still-water reading within dp of it); a wavemaker told the wrong level is refused
    instead of absorbing a phantom error."""
    wave = RegularWave(0.04, 1.3, depth=0.4)
    fl = flume(wave, 0.05, still_water=0.4, end="wall", toe=2.0, probe_x=[1.0])
    sim = fl.simulation()
    fl.piston(sim, sim.t, 0.0)
    assert fl.piston.eta_offset == pytest.approx(0.4, abs=0.05)
    assert fl.piston.gauge_z[0] > 0.0  # inside the water column, above the floor
    bad = flume(wave, 0.05, still_water=0.4, end="wall", toe=2.0, probe_x=[1.0])
    bad.piston.still_water = 0.0
    with pytest.raises(SceneError, match="still_water"):
        bad.piston(bad.simulation(), 0.0, 0.0)
    with pytest.raises(SceneError, match="multiple of dp"):
        flume(wave, 0.05, still_water=0.43, end="wall", toe=2.0, probe_x=[1.0])


@pytest.fixture
def one_thread():
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)
