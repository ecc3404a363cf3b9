"""Impedance identification, index of agreement and harmonic analysis."""

import numpy as np
import pytest

from wectool.domain.control.sysid import impedance_fft, impedance_lsq, smooth_spectrum
from wectool.domain.errors import SceneError
from wectool.domain.metrics import harmonic_fit, index_of_agreement
from wectool.domain.signals import MonochromaticForce, MultisineForce
from wectool.fast.cummins import Cummins
from wectool.fast.frequency import FrequencyModel
from wectool.validation import references


def test_index_of_agreement_by_hand():
    e = np.array([1.0, 2.0, 3.0, 4.0])
    c = np.array([1.0, 3.0, 3.0, 5.0])
    # mean(E) = 2.5; sum|C-E| = 2; sum(|C-2.5| + |E-2.5|) = (1.5+0.5+0.5+2.5) + (1.5+0.5+0.5+1.5) = 9
    assert index_of_agreement(c, e) == pytest.approx(1 - 2 / 9)
    assert index_of_agreement(e, e) == 1.0
    with pytest.raises(SceneError):
        index_of_agreement(e, e[:3])


def test_harmonic_fit_amplitude_and_phase():
    t = np.arange(0, 20, 0.01)
    rng = np.random.default_rng(0)
    x = 0.3 + 0.7 * np.cos(2 * np.pi * 0.8 * t + 0.4) + 0.01 * rng.standard_normal(t.size)
    amp = harmonic_fit(t, x, 0.8)
    assert abs(amp) == pytest.approx(0.7, rel=2e-3)
    assert np.angle(amp) == pytest.approx(0.4, abs=3e-3)


def test_fft_impedance_of_a_known_system():
    # a periodic force through a known impedance, synthesised exactly on the FFT bins
    period, dt = 50.0, 0.05
    sig = MultisineForce(0.2, 1.2, period, 100.0, seed=1)
    w, f = sig.spectrum()
    z_true = 300.0 + 1j * (w * 1500.0 - 24000.0 / w)
    t = np.arange(0, 2 * period, dt)
    force = np.real(np.exp(1j * np.outer(t, w)) @ f)
    vel = np.real(np.exp(1j * np.outer(t, w)) @ (f / z_true))
    freq, zi = impedance_fft(t, force, vel, period)
    assert np.allclose(freq, w / (2 * np.pi))
    assert np.allclose(zi, z_true, rtol=1e-9)


def test_multisine_identification_through_cummins(wavebot_device, wavebot_hydro):
    """Pink multisine 0.25-1.00 Hz, 100 s period (the study's Case063 signal) through the
    Cummins model of the BEM WaveBot; Zi by FFT over the last whole period within 2 % of
    the frequency model's Zi; its Im(Zi) crosses zero at the study's reading (+-0.03 Hz)."""
    sig = MultisineForce(0.25, 1.0, 100.0, 300.0, seed=1, ramp_time=10.0)
    ts = Cummins(wavebot_device, wavebot_hydro).run(200.0, 0.01, sig)
    freq, zi = impedance_fft(ts.t[:-1], ts.f_ext[:-1], ts.v[:-1], 100.0, band=(0.25, 1.0), n_periods=1)
    assert len(freq) == 76
    zm = FrequencyModel(wavebot_device, wavebot_hydro).impedance(2 * np.pi * freq)
    assert np.max(np.abs(zi - zm) / np.abs(zm)) < 0.02
    smooth = smooth_spectrum(zi, window=9)
    assert np.max(np.abs(smooth - zm) / np.abs(zm)) < 0.02
    i = np.nonzero(np.diff(np.sign(smooth.imag)))[0][0]
    cross = np.interp(0.0, smooth.imag[i:i + 2], freq[i:i + 2])
    published = references.wavebot_study()["radiation_multisine_case063_mask2b"]["resonance_hz_all_methods"]
    assert cross == pytest.approx(published, abs=0.03)


def test_monochromatic_least_squares_impedance(wavebot_device, analytic_wavebot_hydro):
    sig = MonochromaticForce(800.0, 0.6, ramp_time=5.0)
    ts = Cummins(wavebot_device, analytic_wavebot_hydro).run(100.0, 0.01, sig)
    last = ts.t >= 100.0 - 10 / 0.6
    zi = impedance_lsq(ts.t[last], ts.f_ext[last], ts.v[last], 0.6)
    zm = FrequencyModel(wavebot_device, analytic_wavebot_hydro).impedance(sig.omega)
    assert abs(zi - zm) < 0.01 * abs(zm)


def test_savgol_keeps_quadratics_and_reduces_noise():
    x = np.linspace(0, 1, 101)
    y = 2 + 3 * x - 4 * x**2
    assert np.allclose(smooth_spectrum(y + 1j * y, window=11), y + 1j * y)
    noisy = y + 0.1 * np.random.default_rng(1).standard_normal(x.size)
    assert np.std(smooth_spectrum(noisy, 21) - y) < 0.5 * np.std(noisy - y)


def test_fft_needs_whole_periods():
    t = np.arange(0, 10, 0.03)
    with pytest.raises(SceneError, match="dt"):
        impedance_fft(t, np.sin(t), np.cos(t), period=1.0)
