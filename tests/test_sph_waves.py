"""SPH wave side: piston transfer function, absorption gauge, damping zones, beach,
reflection analysis (fast, analytic references) and a short coarse flume run."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numba
import numpy as np
import pytest

from wectool.domain.errors import SceneError
from wectool.domain.waves import IrregularWave, RegularWave, wavenumber
from wectool.sph.damping import DampingZone, Slope, beach, damp_velocities
from wectool.sph.particles import Particles
from wectool.sph.reflection import harmonic, reflection_regular, reflection_spectral, separate
from wectool.sph.wavemaker import Components, Piston, evanescent_wavenumbers, gauge_transfer, stroke_ratio
from wectool.validation import cases


@pytest.fixture
def one_thread():
    """Small SPH cases are bound by the parallel-launch overhead (per kernel launch, more than
    the work itself at a few thousand particles): one thread runs them faster."""
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


# -- piston transfer function ---------------------------------------------------------------

def test_stroke_ratio_limits():
    kh = np.array([1e-4, 1e-3, 1e-2])
    np.testing.assert_allclose(stroke_ratio(kh) * kh, 1.0, rtol=1e-4)  # shallow: S/H = 1/(kh)
    np.testing.assert_allclose(stroke_ratio([8.0, 20.0, 400.0]), 0.5, rtol=1e-5)  # deep: 1/2
    # Dean & Dalrymple, Fig. 6.4: H/S = 2(cosh 2kh - 1)/(sinh 2kh + 2kh) = 0.9818 at kh = 1
    assert 1.0 / stroke_ratio(1.0) == pytest.approx(0.98178, abs=2e-5)
    assert np.all(np.diff(stroke_ratio(np.linspace(0.05, 6, 200))) < 0)


def test_evanescent_modes_and_gauge_transfer():
    omega, h = 2 * math.pi / 1.54, 2.0
    kap = evanescent_wavenumbers(omega, h, 50)
    np.testing.assert_allclose(omega**2 + 9.81 * kap * np.tan(kap * h), 0.0, atol=1e-8)
    m = np.arange(1, 51)
    assert np.all((kap * h > (m - 0.5) * np.pi) & (kap * h < m * np.pi))
    k = float(wavenumber(omega, h))
    # far from the paddle only the progressive wave is left
    assert gauge_transfer(omega, h, 3 * h) == pytest.approx(np.exp(-1j * k * 3 * h), abs=2e-3)
    # deep water: a strong evanescent field, in quadrature, near the face
    g0 = gauge_transfer(omega, h, 0.0)
    assert g0.real == pytest.approx(1.0) and -0.6 < g0.imag < -0.4
    # shallow water: the piston matches the long-wave profile, evanescent part negligible
    w_sh = math.sqrt(9.81 * 0.05 * math.tanh(0.05)) / 1.0  # kh = 0.05 at h = 1
    assert abs(gauge_transfer(w_sh, 1.0, 0.0) - 1.0) < 0.01


def test_piston_regular_motion():
    wave = RegularWave(0.09, 1.54, depth=2.0)
    pad = Piston.from_wave("piston", wave, x0=-1.0, ramp=3.0)
    s_over_h = stroke_ratio(wave.k * 2.0)
    t = np.linspace(5.0, 5.0 + wave.period, 2001)
    x, u = np.array([pad.nominal(ti) for ti in t]).T
    assert 0.5 * (x.max() - x.min()) == pytest.approx(0.5 * wave.height * s_over_h, rel=1e-4)
    np.testing.assert_allclose(np.gradient(x, t), u, atol=2e-4)
    # the paddle velocity is in phase with the progressive elevation at the paddle
    eta_pad = wave.elevation(t, -1.0)
    assert np.corrcoef(u, eta_pad)[0, 1] > 0.9999
    # ramp: starts at rest, velocity consistent with displacement through the ramp
    assert pad.nominal(0.0) == (0.0, 0.0)
    tr = np.linspace(0, 3.0, 3001)
    xr, ur = np.array([pad.nominal(ti) for ti in tr]).T
    np.testing.assert_allclose(np.gradient(xr, tr)[1:-1], ur[1:-1], atol=3e-4)


def test_piston_irregular_components():
    wave = IrregularWave(hs=0.1, tp=1.6, depth=2.0, duration=100.0, seed=3)
    pad = Piston.from_wave(1, wave, ramp=5.0)
    big = np.abs(wave.amplitudes) > 1e-4 * np.abs(wave.amplitudes).max()
    w, a = wave.omega[big], wave.amplitudes[big]
    kh = wavenumber(w, 2.0) * 2.0
    np.testing.assert_allclose(np.abs(pad.stroke), np.abs(a) * stroke_ratio(kh))
    # X_n lags the elevation by 90 degrees (velocity in phase with it)
    ph = np.angle(pad.stroke / a)
    np.testing.assert_allclose(ph, -np.pi / 2, atol=1e-12)
    assert pad.peak_period == pytest.approx(1.6, rel=0.03)


def test_components_from_signal_round_trip():
    t = np.arange(0, 20, 0.01)
    eta = 0.02 * ((t - 2) / 0.4) * np.exp(-(((t - 2) / 0.4) ** 2))
    c = Components.from_signal(t, eta, depth=0.4)
    rec = np.real(np.exp(1j * np.outer(t, c.omega)) @ c.amplitudes)
    np.testing.assert_allclose(rec, eta, atol=1e-12)
    with pytest.raises(SceneError):
        Piston.from_wave(1, "not a wave")
    with pytest.raises(SceneError):
        Piston.from_wave(1, RegularWave(0.1, 2.0))  # infinite depth


# -- reflection analysis --------------------------------------------------------------------

def _two_wave_records(x, t, a_i, a_r, omega, depth, noise=0.0, seed=0):
    k = float(wavenumber(omega, depth))
    rng = np.random.default_rng(seed)
    return np.array([np.real(a_i * np.exp(1j * (omega * t - k * xp))
                             + a_r * np.exp(1j * (omega * t + k * xp)))
                     + noise * rng.standard_normal(len(t)) for xp in x])


def test_two_and_three_probe_regular():
    omega, depth = 2 * math.pi / 1.58, 2.0
    t = np.arange(0, 20, 0.02)
    a_i, a_r = 0.055 * np.exp(0.3j), 0.055 * 0.23 * np.exp(-1.1j)
    L = 2 * math.pi / float(wavenumber(omega, depth))
    x2 = [3.0, 3.0 + L / 4]
    r2 = reflection_regular(t, _two_wave_records(x2, t, a_i, a_r, omega, depth), x2, omega, depth)
    assert r2["kr"] == pytest.approx(0.23, rel=1e-6)
    assert r2["height"] == pytest.approx(0.11, rel=1e-6)
    x3 = [3.0, 3.0 + L / 10, 3.0 + L / 4]
    r3 = reflection_regular(t, _two_wave_records(x3, t, a_i, a_r, omega, depth, noise=0.004), x3,
                            omega, depth)
    assert r3["kr"] == pytest.approx(0.23, abs=0.01)
    assert r3["height"] == pytest.approx(0.11, rel=0.01)
    with pytest.raises(SceneError):
        separate([0.1, 0.1], [0.0, L / 2], 2 * math.pi / L)  # k*dx = pi: singular pair
    assert abs(harmonic(t, 0.3 + np.cos(omega * t + 0.5), omega) - np.exp(0.5j)) < 1e-12


def test_spectral_reflection():
    depth = 2.0
    wave = IrregularWave(hs=0.1, tp=1.6, depth=depth, duration=64.0, seed=1)
    t = np.arange(0, 64.0, 0.02)
    x = np.array([3.0, 3.3, 3.9])
    k = wavenumber(wave.omega, depth)
    a = wave.amplitudes
    etas = [np.real(np.exp(1j * (np.outer(t, wave.omega) - k * xp)) @ a
                    + np.exp(1j * (np.outer(t, wave.omega) + k * xp)) @ (0.15 * a)) for xp in x]
    r = reflection_spectral(t, etas, x, depth, band=(0.5 * wave.omega.min() + 2.5, 8.0))
    assert r["kr"] == pytest.approx(0.15, rel=1e-6)


# -- damping zones and beach ----------------------------------------------------------------

def _fluid(points, vel):
    n = len(points)
    pos = np.asarray(points, float).T.copy()
    return Particles(pos, np.tile(np.asarray(vel, float)[:, None], (1, n)), np.full(n, 1000.0),
                     np.zeros(n, np.int32), np.zeros((3, n)), pos.copy(), np.arange(n), 0, 1.0)


def test_damping_rate_quadratic_ramp():
    zone = DampingZone((2.0, 0, 0), (1, 0, 0), length=1.0, rate=8.0, overlimit=0.5,
                       factor=(1.0, 0.0, 0.5))
    x = np.array([1.5, 2.25, 2.5, 3.0, 3.4, 3.6])
    p = _fluid(np.column_stack([x, 0 * x, 0 * x]), (1.0, 1.0, 1.0))
    dt, n = 1e-3, 500
    sim = SimpleNamespace(particles=p, t=0.0)
    for i in range(n):
        sim.t = (i + 1) * dt
        zone(sim, sim.t - 0.5 * dt, 0.5 * dt)  # predictor call: ignored
        zone(sim, sim.t, dt)
    t = n * dt
    rate = 8.0 * np.array([0, 0.25, 0.5, 1.0, 1.0, 0.0]) ** 2
    np.testing.assert_allclose(zone.rate_at(p.pos.T), rate)
    np.testing.assert_allclose(p.vel[0], np.exp(-rate * t), rtol=0, atol=2e-3)  # designed rate
    np.testing.assert_allclose(p.vel[1], 1.0)  # y not selected
    np.testing.assert_allclose(p.vel[2], np.exp(-0.5 * rate * t), atol=2e-3)


def test_damping_kernel_respects_boundary_block():
    pos = np.array([[2.5, 2.5], [0, 0], [0, 0]])
    vel = np.ones((3, 2))
    damp_velocities(pos, vel, 1, np.array([2.0, 0, 0]), np.array([1.0, 0, 0]), 1.0, np.inf,
                    0.1, np.ones(3))
    assert np.all(vel[:, 0] == 1.0) and np.allclose(vel[:, 1], 1 - 0.1 * 0.25)
    with pytest.raises(SceneError):
        DampingZone((0, 0, 0), (0, 0, 0), 1.0)


def test_beach_layers_and_ghosts():
    dp, th = 0.02, 0.08
    sl = Slope(1.0, -0.5, 0.5)
    x, g = beach(sl, 3.0, 0.3, dp, 2, th)
    d = sl.sdf(x)
    assert np.all((d < 0) & (d > -th)) and np.all(x[:, 2] > -0.5) and np.all(x[:, 0] < 3.0)
    # ghosts mirror across the slope: same distance on the fluid side
    np.testing.assert_allclose(sl.sdf(x + g), -d, atol=1e-12)
    # about th/dp layers along the slope length
    slope_len = math.hypot(1.6, 0.8)  # from the toe up to z_top
    assert len(x) == pytest.approx(slope_len * th / dp**2, rel=0.1)


# -- a short, coarse flume run ----------------------------------------------------------------

def test_coarse_flume_generates_target_wave(one_thread):
    """Shallow flume (h = 0.3 m, kh = 0.78) at dp = h/10 with a beach, 4.8 s: the paddle
    follows first-order wavemaker theory, and one wavelength away the developed wave has the
    target height within 20 % at this coarse resolution (H = 1.5 dp); the water level stays
    put. The validation report's case."""
    comparison = cases.flume_wave()
    assert not comparison.failures(), comparison.failures()
