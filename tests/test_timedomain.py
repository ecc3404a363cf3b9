"""Cummins model: impulse response, A_inf, state-space fit against analytic truth; steady state
against the frequency domain; state space against convolution; nonlinear hydrostatics; a
divergent closed loop."""

import numpy as np
import pytest
from conftest import A_INF, analytic_hydro, analytic_irf, analytic_k

from wectool.domain.control import PIController
from wectool.domain.errors import InstabilityError
from wectool.domain.metrics import harmonic_fit
from wectool.domain.signals import MonochromaticForce
from wectool.domain.waves import IrregularWave
from wectool.fast.coefficients import Correction
from wectool.fast.cummins import Cummins
from wectool.fast.frequency import FrequencyModel
from wectool.fast.radiation import added_mass_inf, fit_radiation, radiation_irf
from wectool.validation import cases

CASE130 = MonochromaticForce(800.0, 0.60, ramp_time=5.0)


def _last_periods(ts, f_hz, n=10):
    return ts.t >= ts.t[-1] - n / f_hz


def test_irf_from_damping_matches_analytic(analytic_wavebot_hydro):
    t = np.linspace(0.02, 10.0, 200)
    k = radiation_irf(analytic_wavebot_hydro.omega, analytic_wavebot_hydro.radiation_damping[:, 0, 0], t)
    assert np.max(np.abs(k - analytic_irf(t))) < 1e-3 * analytic_irf(0.0)


def test_a_inf_from_ogilvie(wavebot_device):
    hydro = analytic_hydro(wavebot_device, with_a_inf=False)
    assert added_mass_inf(hydro) == pytest.approx(A_INF, rel=1e-3)


def test_state_space_fit_reproduces_a_and_b(analytic_wavebot_hydro):
    rad = fit_radiation(analytic_wavebot_hydro)
    w = 2 * np.pi * np.linspace(0.2, 2.0, 300)
    k = analytic_k(w)
    b_true, a_true = k.real, A_INF + k.imag / w
    assert np.max(np.abs(rad.damping(w) - b_true)) < 0.02 * b_true.max()
    assert np.max(np.abs(rad.added_mass(w) - a_true) / a_true) < 0.02
    assert np.all(np.linalg.eigvals(rad.Ar).real < 0)  # stable
    assert rad.passive and rad.min_damping >= -1e-3 * rad.k_scale
    assert rad.order <= 8
    t = np.linspace(0.0, 8.0, 100)
    assert np.max(np.abs(rad.irf(t) - analytic_irf(t))) < 0.03 * analytic_irf(0.0)


def test_case130_steady_state_matches_frequency_domain(wavebot_hydro):
    """Case130 (800 N at 0.60 Hz) on the BEM WaveBot (deep water; the tank is 1.5 m deep):
    the Cummins steady state within 1 % in amplitude and 0.01 rad in phase of the frequency
    domain, d1 over 0.99; the validation report's case."""
    comparison = cases.cummins_steady_state(wavebot_hydro)
    assert not comparison.failures(), comparison.failures()


def test_state_space_agrees_with_convolution(wavebot_device, analytic_wavebot_hydro):
    ss = Cummins(wavebot_device, analytic_wavebot_hydro).run(60.0, 0.01, CASE130)
    cv = Cummins(wavebot_device, analytic_wavebot_hydro, radiation="convolution", memory=15.0).run(60.0, 0.01, CASE130)
    scale = np.max(np.abs(cv.z))
    assert np.max(np.abs(ss.z - cv.z)) < 0.01 * scale
    assert np.max(np.abs(ss.f_rad - cv.f_rad)) < 0.01 * np.max(np.abs(cv.f_rad))


def test_irregular_wave_power_matches_frequency_domain(wavebot_device, analytic_wavebot_hydro):
    pto = PIController(3527.0, -1754.0)
    sea = IrregularWave(hs=0.2, tp=1.6, duration=100.0, seed=4)
    fd = FrequencyModel(wavebot_device, analytic_wavebot_hydro, pto=pto).response_to_sea(sea)
    ts = Cummins(wavebot_device, analytic_wavebot_hydro, pto=pto).run(200.0, 0.01, sea)
    # the record repeats after 100 s: the mean over the last period is the FD sum
    assert ts.mean_power(100.0) == pytest.approx(fd.power, rel=0.01)


def test_nonlinear_hydrostatics_change_large_motion_only(wavebot_device, wavebot_hydro):
    """The WaveBot's vertical wall spans z = -0.16 m to the 0.2 m freeboard: up to 0.16 m of
    heave the exact volume is linear in z, and the nonlinear run is the linear one shifted by
    the static offset (rho V - M) g / K_hs = -0.8 mm (the hull displaces 856.1 kg, the float
    weighs 858 kg): after removing the means the records agree to 0.2 % at 800 N, 0.60 Hz
    (0.131 m). At 1500 N (0.246 m linear amplitude, 0.09 m into the cone) they differ by more
    than 20 % of the amplitude (measured: 36 %)."""
    k_hs = wavebot_device.hydrostatics().stiffness
    offset = wavebot_device.restoring_force(0.0) / k_hs
    diff = {}
    for force in (800.0, 1500.0):
        sig = MonochromaticForce(force, 0.6, ramp_time=5.0)
        runs = {}
        for nl in (False, True):
            ts = Cummins(wavebot_device, wavebot_hydro, nonlinear_hydrostatics=nl).run(100.0, 0.01, sig)
            runs[nl] = ts.z[_last_periods(ts, 0.6)]
        lin, non = runs[False], runs[True]
        if force == 800.0:
            assert np.max(np.abs(lin)) < 0.16
            assert np.mean(non) - np.mean(lin) == pytest.approx(offset, rel=0.05)
        diff[force] = np.max(np.abs((non - non.mean()) - (lin - lin.mean()))) / np.max(np.abs(lin))
    assert diff[800.0] < 2e-3
    assert diff[1500.0] > 0.2


def test_unstable_gains_diverge_and_are_flagged(wavebot_device, analytic_wavebot_hydro):
    bad = PIController(3527.0, 3000.0)
    model = FrequencyModel(wavebot_device, analytic_wavebot_hydro)
    poles = model.poles(bad)
    assert np.max(poles.real) > 0
    solver = Cummins(wavebot_device, analytic_wavebot_hydro, pto=bad)
    with pytest.raises(InstabilityError) as info:
        solver.run(200.0, 0.01, z0=0.01)
    assert info.value.cause == "divergent closed loop"
    # before it leaves the range, the run grows at the rate of the unstable pole pair
    ts = solver.run(6.0, 0.01, z0=0.01)
    peak = lambda a, b: np.max(np.abs(ts.z[(ts.t >= a) & (ts.t < b)]))  # noqa: E731
    assert np.log(peak(5.0, 6.0) / peak(3.0, 4.0)) / 2.0 == pytest.approx(np.max(poles.real), rel=0.03)
    good = Cummins(wavebot_device, analytic_wavebot_hydro, pto=PIController(3527.0, -1754.0))
    assert np.max(np.abs(good.run(60.0, 0.01, z0=0.05).z[-500:])) < 1e-3


def test_closed_loop_lti_matches_frequency_model(wavebot_device, analytic_wavebot_hydro):
    pto = PIController(3527.0, -1754.0)
    model = FrequencyModel(wavebot_device, analytic_wavebot_hydro, pto=pto)
    sys = model.closed_loop()
    w = 2 * np.pi * np.array([0.3, 0.6, 1.0, 1.5])
    h = np.array([sys(1j * wi) for wi in w])  # (n, 2 outputs, 1 input): F -> (z, v)
    v_lti = h[:, 1, 0]
    assert np.allclose(v_lti, 1.0 / model.impedance(w, include_pto=True), rtol=0.01)


def test_quadratic_drag_matches_describing_function(wavebot_device, wavebot_hydro):
    """-0.5 rho Cd A_p |v| v in the time domain against the frequency model's describing
    function b_eq = (8/(3 pi)) 0.5 rho Cd A_p |v| (Cd = 2, b_f = 100 N s/m, Case130 force):
    fundamental amplitude within 1 %, dissipated power within 1 %; the drag cuts the motion
    by a third, so the check is not trivial."""
    corr = Correction(b_f=100.0, cd=2.0)
    fd = FrequencyModel(wavebot_device, wavebot_hydro, correction=corr).response_to_force(800.0, CASE130.omega)
    free = FrequencyModel(wavebot_device, wavebot_hydro).response_to_force(800.0, CASE130.omega)
    ts = Cummins(wavebot_device, wavebot_hydro, correction=corr).run(100.0, 0.01, CASE130)
    last = _last_periods(ts, 0.6)
    amp = harmonic_fit(ts.t[last], ts.z[last], 0.6)
    assert abs(amp) == pytest.approx(abs(fd.z), rel=0.01)
    assert -np.mean(ts.f_visc[last] * ts.v[last]) == pytest.approx(0.5 * (fd.b_eq + 100.0) * abs(fd.v) ** 2, rel=0.01)
    assert abs(fd.z) < 0.75 * abs(free.z)
