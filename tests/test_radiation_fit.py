"""The radiation model behind the Cummins run, on the BEM WaveBot at a scene's default [bem]
settings: the state-space fit meets its tolerance against the BEM data (or the run falls back
to the direct convolution, saying so), the Cummins power at the complex-conjugate optimum
matches the frequency model's |F|^2/(8 B), and the BEM damping stays physical (Haskind's
relation, B >= 0) wherever the mesh is used, the band beyond it being refused."""

import math
import warnings

import numpy as np
import pytest

import wectool
from wectool import bem
from wectool.domain.control import PIController
from wectool.domain.errors import SceneError
from wectool.domain.waves import RegularWave, group_velocity, wavenumber
from wectool.fast.cummins import Cummins
from wectool.fast.frequency import FrequencyModel
from wectool.fast.radiation import fit_radiation
from wectool.scene import BemSettings


@pytest.fixture(scope="module")
def default_hydro(wavebot_device):
    """BEM of the WaveBot over a scene's default band and mesh (deep water)."""
    settings = BemSettings()
    return bem.solve(wavebot_device, settings.omega, depth=math.inf, **settings.mesh_options(wavebot_device.hull))


def _data_error(rad, hydro):
    """max |K_fit - K| / max |K| at the BEM's own frequencies, K = B + i w (A - A_inf)."""
    a, b, _, _ = hydro.heave()
    k = b + 1j * hydro.omega * (a - rad.a_inf)
    return np.max(np.abs(rad.transfer(hydro.omega) - k)) / np.max(np.abs(k))


def test_default_fit_meets_its_tolerance(default_hydro):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a fit that misses must not pass quietly here
        rad = fit_radiation(default_hydro)
        tight = Cummins(wectool.wavebot(), default_hydro).rad
    for fit, tol in ((rad, 0.02), (tight, 0.005)):
        assert fit.meets_tolerance and np.all(np.linalg.eigvals(fit.Ar).real < 0)
        assert _data_error(fit, default_hydro) <= tol


def test_a_fit_that_misses_falls_back_to_the_convolution(wavebot_device, default_hydro):
    with pytest.warns(UserWarning, match=r"order \d+ reaches error [0-9.e-]+ \(tol 0.0001\).*convolution"):
        solver = Cummins(wavebot_device, default_hydro, fit_tol=1e-4)
    assert solver.radiation_mode == "convolution"
    with pytest.warns(UserWarning, match=r"radiation fit: order \d+ reaches error"):
        fit_radiation(default_hydro, tol=1e-4)


@pytest.mark.parametrize("f_hz", [0.3, 0.6])
def test_cummins_power_matches_frequency_model(wavebot_device, default_hydro, f_hz):
    """Regular wave of 0.125 m height, the lossless complex-conjugate PI optimum: the
    frequency model gives |F|^2/(8 B); the default Cummins run within 1 % of it."""
    model = FrequencyModel(wavebot_device, default_hydro)
    k_pto, b_pto, p_fd = model.optimal_gains(0.125, 1.0 / f_hz)
    assert p_fd == pytest.approx(abs(complex(model.coeffs.excitation(2 * np.pi * f_hz))) ** 2 * 0.0625**2
                                 / (8 * float(model.coeffs.damping(2 * np.pi * f_hz))), rel=1e-9)
    period = 1.0 / f_hz
    ts = Cummins(wavebot_device, default_hydro, pto=PIController(k_pto, b_pto)).run(
        60 * period, 0.01, RegularWave(0.125, period), ramp_time=10 * period)
    assert ts.mean_power(40 * period) == pytest.approx(p_fd, rel=0.01)


def test_wavebot_damping_physical_where_the_mesh_resolves_the_waves(wavebot_device):
    """3-6 Hz at the default panel size: the band the panels do not resolve is refused with
    its range; from 3 Hz up to that limit B33 >= -0.5 % of its peak and within 0.5 % of the
    peak of Haskind's k|X|^2/(4 rho g Cg)."""
    size = BemSettings().panel_size
    with pytest.raises(SceneError, match=r"resolves the waves up to 4\.\d+ Hz.*band 4\.\d+-6 Hz is refused"):
        bem.solve(wavebot_device, 2 * np.pi * np.arange(3.0, 6.01, 0.5), panel_size=size, infinite_frequency=False)
    om = 2 * np.pi * np.array([0.6, 0.7, 3.0, 3.5, 4.0, 4.4])  # the peak, then the high band
    hd = bem.solve(wavebot_device, om, panel_size=size, infinite_frequency=False)
    _, b, x, _ = hd.heave()
    haskind = wavenumber(om) * np.abs(x) ** 2 / (4 * hd.rho * hd.g * group_velocity(om))
    peak = np.max(b)
    assert np.min(b[2:]) >= -0.005 * peak
    assert np.max(np.abs(b[2:] - haskind[2:])) <= 0.005 * peak


def test_negative_bem_damping_is_reported(wavebot_device):
    """Without the lid the WaveBot's first irregular frequency near 1.83 Hz drives B33 < 0."""
    with pytest.warns(UserWarning, match=r"heave damping is negative .* in 1\.8\d*-1\.8\d* Hz"):
        bem.solve(wavebot_device, 2 * np.pi * np.array([1.8, 1.825, 1.85]), panel_size=0.1, lid=False,
                  infinite_frequency=False)
