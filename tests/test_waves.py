"""Dispersion relation, Airy kinematics and spectra against analytic references."""

import math

import numpy as np
import pytest

from wectool.domain.errors import SceneError
from wectool.domain.waves import IrregularWave, RegularWave, group_velocity, jonswap, pierson_moskowitz
from wectool.validation import cases

G = 9.81


def test_dispersion_against_closed_forms():
    """Residual of omega^2 = g k tanh(kh) at machine precision over depths 0.01 m-10 km, the
    deep (exact at infinite depth) and shallow limits, and the study's wavelengths (3.70 m
    at T = 1.54 s, 3.90 m at T = 1.58 s in 2 m of water) within 2 cm: the validation
    report's case."""
    comparison = cases.dispersion()
    assert not comparison.failures(), comparison.failures()


def test_group_velocity_limits():
    w = 3.0
    assert group_velocity(w, math.inf) == pytest.approx(0.5 * G / w)
    assert group_velocity(0.01, 1.0) == pytest.approx(math.sqrt(G * 1.0), rel=1e-4)


def test_airy_kinematics_satisfy_continuity_and_bernoulli():
    wave = RegularWave(0.1, 1.6, depth=2.0)
    t, x, z, d = 0.3, 0.7, -0.5, 1e-5
    u = lambda x, z: wave.velocity(t, x, z)[0]
    w = lambda x, z: wave.velocity(t, x, z)[1]
    div = (u(x + d, z) - u(x - d, z)) / (2 * d) + (w(x, z + d) - w(x, z - d)) / (2 * d)
    assert abs(div) < 1e-6
    # kinematic surface condition d(eta)/dt = w(z=0)
    deta = (wave.elevation(t + d, x) - wave.elevation(t - d, x)) / (2 * d)
    assert deta == pytest.approx(w(x, 0.0), rel=1e-6)
    # dynamic pressure at z = 0 equals rho g eta
    assert wave.pressure(t, x, 0.0) == pytest.approx(1000 * G * wave.elevation(t, x), rel=1e-10)


def test_breaking_wave_refused():
    with pytest.raises(SceneError, match="breaking"):
        RegularWave(0.5, 1.0, depth=2.0)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
def test_spectra_integrate_to_hs(gamma):
    hs, tp = 0.2, 2.5
    w = np.linspace(1e-3, 60.0, 400001)
    m0 = np.trapezoid(jonswap(w, hs, tp, gamma), w)
    assert 4 * math.sqrt(m0) == pytest.approx(hs, rel=1e-4)
    peak = w[np.argmax(jonswap(w, hs, tp, gamma))]
    assert peak == pytest.approx(2 * math.pi / tp, rel=1e-3)


def test_pierson_moskowitz_closed_form():
    # Bretschneider: S = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (wp/w)^4), whose m0 = Hs^2/16 exactly
    hs, tp = 1.0, 8.0
    wp = 2 * math.pi / tp
    w = np.array([0.5, 0.8, 1.2, 2.0])
    ref = 5 / 16 * hs**2 * wp**4 * w**-5 * np.exp(-1.25 * (wp / w) ** 4)
    assert np.allclose(pierson_moskowitz(w, hs, tp), ref, rtol=1e-8)


def test_irregular_record_statistics_and_seed():
    sea = IrregularWave(hs=0.15, tp=2.0, duration=400.0, seed=3)
    t = np.arange(0, 400.0, 0.05)
    eta = sea.elevation(t)
    assert 4 * np.std(eta) == pytest.approx(0.15, rel=0.03)  # whole period: exact up to tail truncation
    assert np.array_equal(eta, IrregularWave(hs=0.15, tp=2.0, duration=400.0, seed=3).elevation(t))
    assert not np.allclose(eta, IrregularWave(hs=0.15, tp=2.0, duration=400.0, seed=4).elevation(t))
