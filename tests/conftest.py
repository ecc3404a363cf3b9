"""Shared fixtures: an analytic, causal WaveBot-like heave HydroData with exact truth.

The radiation transfer function is a sum of stable second-order sections

    K(s) = sum_j c_j s / (s^2 + 2 zeta_j w_j s + w_j^2),   K(iw) = B(w) + i w (A(w) - A_inf)

so A(w) and B(w) are exactly Kramers-Kronig consistent and passive (B >= 0), with
A(0) = 730 kg falling to A_inf = 500 kg and B peaking at about 500 N s/m near 0.7 Hz. The
impulse response is K(t) = sum_j c_j exp(-zeta_j w_j t) (cos(wd t) - zeta_j w_j/wd sin(wd t)).
Excitation: Haskind magnitude |X| = sqrt(4 rho g Cg B / k) (deep water) with a small
phase lag -0.2 k [rad]. Stiffness: rho g A_wp of the WaveBot hull.

``wavebot_hydro``: the project's own BEM for the WaveBot (deep water, 0.1-1.6 Hz, 31
frequencies, 0.08 m panels with rotational symmetry), for the WaveBot cases; a BEM result that
fails B >= 0 or Haskind's relation fails the tests that use it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import wectool
from wectool import bem
from wectool.domain.hydro import HydroData
from wectool.domain.waves import group_velocity, wavenumber

SECTIONS = ((900.0, 2.4, 0.8), (1400.0, 4.6, 0.45), (500.0, 8.0, 0.6))  # (c [N/m], w_j [rad/s], zeta)
A_INF = 500.0


def analytic_k(omega):
    s = 1j * np.asarray(omega, float)
    return sum(c * s / (s * s + 2 * z * w * s + w * w) for c, w, z in SECTIONS)


def analytic_irf(t):
    t = np.asarray(t, float)
    out = np.zeros_like(t)
    for c, w, z in SECTIONS:
        wd = w * math.sqrt(1 - z * z)
        out += c * np.exp(-z * w * t) * (np.cos(wd * t) - z * w / wd * np.sin(wd * t))
    return out


def analytic_hydro(device, omega=None, with_a_inf=True, depth=math.inf):
    omega = 2 * np.pi * np.linspace(0.05, 4.0, 240) if omega is None else np.asarray(omega, float)
    k = analytic_k(omega)
    b = k.real
    a = A_INF + k.imag / omega
    kw = wavenumber(omega, depth)
    x = np.sqrt(4 * device.rho * device.g * group_velocity(omega, depth) * b / kw) * np.exp(-0.2j * kw)
    khs = device.hydrostatics().stiffness
    return HydroData(omega=omega, dofs=("heave",), headings=[0.0], added_mass=a, radiation_damping=b,
                     excitation_force=x, hydrostatic_stiffness=khs,
                     added_mass_inf=A_INF if with_a_inf else None, depth=depth,
                     provenance={"source": "analytic test model (tests/conftest.py)"})


@pytest.fixture(scope="session")
def wavebot_device():
    return wectool.wavebot()


@pytest.fixture(scope="session")
def analytic_wavebot_hydro(wavebot_device):
    return analytic_hydro(wavebot_device)


@pytest.fixture(scope="session")
def wavebot_hydro(wavebot_device):
    hydro = bem.solve(wavebot_device, 2 * np.pi * np.linspace(0.1, 1.6, 31), depth=math.inf, panel_size=0.08)
    # a broken BEM fails every test built on it: B >= 0 and Haskind's relation B = k|X|^2/(4 rho g Cg)
    _, b, x, _ = hydro.heave()
    w = hydro.omega
    haskind = wavenumber(w) * np.abs(x) ** 2 / (4 * hydro.rho * hydro.g * group_velocity(w))
    assert np.min(b) >= -0.01 * np.max(b), f"the BEM's WaveBot damping is negative: min B = {np.min(b):.4g} N s/m"
    worst = np.max(np.abs(haskind - b)) / np.max(b)
    assert worst <= 0.05, f"the BEM's WaveBot B departs from Haskind's k|X|^2/(4 rho g Cg) by {worst:.1%} of max B"
    return hydro
