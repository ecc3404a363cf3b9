"""Fitting the viscous correction: recovers known b_f and Cd from describing-function data."""

import math

import numpy as np
import pytest

from wectool.correction import ViscousCorrection, describing_factor, fit_correction


def test_describing_function_of_quadratic_drag():
    """The first harmonic of |v| v for v = V cos(wt) is (8/(3 pi)) V^2: the equivalent damping."""
    V = 0.37
    t = np.linspace(0, 2 * np.pi, 20001)[:-1]
    v = V * np.cos(t)
    first = 2 * np.mean(np.abs(v) * v * np.cos(t))
    assert first / V == pytest.approx(describing_factor(V), rel=1e-6)
    # Gaussian velocity: E[|v| v * v] / E[v^2] = sqrt(8/pi) sigma
    rng = np.random.default_rng(1)
    s = rng.normal(0, 0.2, 2_000_000)
    assert np.mean(np.abs(s) * s * s) / np.mean(s * s) == pytest.approx(describing_factor(0.2, multisine=True), rel=5e-3)


def test_fit_recovers_friction_and_drag(tmp_path):
    area, rho, bf, cd = 2.43, 1000.0, 120.0, 0.8
    omega = np.repeat(2 * np.pi * np.array([0.4, 0.6, 0.8]), 3)
    vamp = np.tile([0.05, 0.15, 0.3], 3)
    cv = describing_factor(vamp)
    d = bf + cv * 0.5 * rho * cd * area
    d_noisy = d + np.random.default_rng(0).normal(0, 2.0, d.shape)
    corr = fit_correction(omega, d_noisy, cv, area, rho)
    assert corr.b_f(1.0) == pytest.approx(bf, abs=5.0)
    assert corr.cd == pytest.approx(cd, rel=0.05)
    assert corr.residual_rms < 4.0
    path = corr.save(tmp_path / "c.h5")
    again = ViscousCorrection.load(path)
    assert again.cd == corr.cd and np.array_equal(again.b_f_coeffs, corr.b_f_coeffs)
    assert again.equivalent_damping(3.0, 0.1) == pytest.approx(bf + describing_factor(0.1) * 0.5 * rho * cd * area, rel=0.05)


def test_single_amplitude_gives_linear_friction_only():
    omega = 2 * np.pi * np.linspace(0.25, 1.0, 20)
    cv = np.full_like(omega, describing_factor(0.1, multisine=True))
    corr = fit_correction(omega, 150.0 + 30.0 * omega, cv, area=2.4, degree=1)
    assert corr.cd == 0.0 and "not identifiable" in corr.notes
    assert corr.b_f(2.0) == pytest.approx(210.0, rel=1e-9)
    # time-domain force is a damping: opposes velocity
    assert corr.force(0.5, omega_ref=3.0) < 0 and corr.force(-0.5, omega_ref=3.0) > 0
