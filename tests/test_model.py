"""Frequency-domain model against analytic truth, energy balance, Falnes' optimum and the
published Case149 figures."""

import math

import numpy as np
import pytest
from conftest import A_INF, analytic_k

from wectool.domain.control import PIController
from wectool.domain.errors import SceneError
from wectool.domain.signals import MultisineForce
from wectool.domain.waves import IrregularWave, group_velocity, wavenumber
from wectool.fast.coefficients import Correction
from wectool.fast.frequency import FrequencyModel
from wectool.validation import references

CASE149 = PIController(3527.0, -1754.0)


@pytest.fixture(scope="module")
def model(wavebot_device, analytic_wavebot_hydro):
    return FrequencyModel(wavebot_device, analytic_wavebot_hydro)


def _true_zi(device, model, w):
    k = analytic_k(w)
    return k.real + 1j * (w * (device.mass + A_INF + k.imag / w) - model.stiffness / w)


def test_impedance_matches_analytic_between_nodes(model, wavebot_device):
    # cubic spline between the data nodes against the exact K(s) model
    w = 2 * np.pi * np.linspace(0.2, 2.0, 157)
    zi = model.impedance(w)
    assert np.max(np.abs(zi - _true_zi(wavebot_device, model, w)) / np.abs(zi)) < 1e-4
    lin = FrequencyModel(wavebot_device, model.hydro, interpolation="linear")
    assert np.max(np.abs(lin.impedance(w) - zi) / np.abs(zi)) < 5e-3


def test_resonance_is_zero_of_reactance(model, wavebot_device):
    wr = model.resonance()
    assert abs(_true_zi(wavebot_device, model, np.array([wr]))[0].imag) < 1e-3 * model.stiffness / wr
    # the WaveBot-like test model resonates near the study's 0.65 Hz
    assert 0.6 < wr / (2 * np.pi) < 0.7


def test_out_of_band_raises(model):
    with pytest.raises(SceneError, match="omega"):
        model.impedance(100.0)


def test_energy_balance_with_pi_pto(model):
    # excitation power in = radiated + absorbed: 0.5 Re(F conj v) = 0.5 B |v|^2 + P_abs
    res = model.response_to_wave(0.11, 1.58, pto=CASE149)
    p_in = 0.5 * np.real(res.force * np.conj(res.v))
    p_rad = 0.5 * model.coeffs.damping(res.omega) * abs(res.v) ** 2
    assert res.power == pytest.approx(p_in - p_rad, rel=1e-10)
    assert res.power == pytest.approx(-0.5 * CASE149.b_pto * abs(res.v) ** 2, rel=1e-12)


def test_pi_response_solves_the_equation_of_motion(model, wavebot_device):
    # (-w^2 (M + A) + i w B + K) z = F_exc + k z + b i w z with the exact A, B of K(s) and the
    # exact Haskind excitation (the model interpolates them from the data nodes)
    w = np.array([2 * np.pi / 1.58, 2 * np.pi * 0.45, 2 * np.pi * 1.3])
    res = model.response_to_wave(0.11, 2 * np.pi / w, pto=CASE149)
    k = analytic_k(w)
    a, b = A_INF + k.imag / w, k.real
    kw = wavenumber(w)
    f_exc = 0.055 * np.sqrt(4 * 1000.0 * 9.81 * group_velocity(w) * b / kw) * np.exp(-0.2j * kw)
    lhs = (-w**2 * (wavebot_device.mass + a) + 1j * w * b + model.stiffness) * res.z
    rhs = f_exc + (CASE149.k_pto + 1j * w * CASE149.b_pto) * res.z
    assert np.max(np.abs(lhs - rhs) / np.abs(f_exc)) < 1e-3
    assert np.allclose(res.f_pto, CASE149.k_pto * res.z + CASE149.b_pto * res.v, rtol=1e-12)


def test_conjugate_optimum_reaches_falnes_bound(model, analytic_wavebot_hydro):
    # Haskind-consistent excitation: P_max = |F|^2/(8B) = J/k (heave of an axisymmetric body)
    h, t = 0.1, 1.6
    k_pto, b_pto, p = model.optimal_gains(h, t)
    w = 2 * np.pi / t
    j = 0.5 * 1000.0 * 9.81 * group_velocity(w) * (h / 2) ** 2
    assert p == pytest.approx(j / wavenumber(w), rel=1e-3)
    res = model.response_to_wave(h, t, pto=PIController(k_pto, b_pto))
    assert res.power == pytest.approx(p, rel=1e-9)
    # no neighbouring gain pair does better
    for dk, db in ((500, 0), (-500, 0), (0, 50), (0, -50)):
        assert model.response_to_wave(h, t, pto=PIController(k_pto + dk, b_pto + db)).power < p


def test_drag_describing_function_fixed_point_and_optimum(wavebot_device, analytic_wavebot_hydro):
    m = FrequencyModel(wavebot_device, analytic_wavebot_hydro, correction=Correction(b_f=50.0, cd=1.0))
    res = m.response_to_force(800.0, 2 * np.pi * 0.6)
    c = 8 / (3 * np.pi) * 0.5 * 1000.0 * 1.0 * wavebot_device.hydrostatics().waterplane_area
    assert res.b_eq == pytest.approx(c * abs(res.v), rel=1e-9)
    assert abs(res.v) == pytest.approx(800.0 / abs(m.impedance(2 * np.pi * 0.6) + res.b_eq), rel=1e-9)
    # the closed-form optimum beats a brute-force scan of b (reactance cancelled)
    k_opt, b_opt, p_opt = m.optimal_gains(0.1, 1.6)
    scan = [m.response_to_wave(0.1, 1.6, pto=PIController(k_opt, b)).power for b in np.linspace(b_opt - 300, b_opt + 300, 61)]
    assert max(scan) <= p_opt * (1 + 1e-9)
    assert max(scan) > p_opt * (1 - 1e-3)


def test_case149_published_amplitudes(wavebot_device, wavebot_hydro):
    """Case149 (F = k z + b v on the float): the linear model on the project's BEM agrees with
    the single-DOF equation of motion solved directly from the BEM's nodes, and lies 20-50 %
    above the published amplitudes (no viscous loss in the model); the resonance sits at the
    study's reading."""
    case = references.wavebot_study()["dynamic_case149_mask3"]
    h, t = case["wave_height_m"], case["wave_period_s"]
    pto = PIController(case["kPTO_N_per_m"], case["bPTO_Ns_per_m"])
    model = FrequencyModel(wavebot_device, wavebot_hydro)
    res = model.response_to_wave(h, t, pto=pto)
    assert res.stable
    w = 2 * np.pi / t
    a, b, x, k_hs = wavebot_hydro.heave()
    a, b = np.interp(w, wavebot_hydro.omega, a), np.interp(w, wavebot_hydro.omega, b)
    x = np.interp(w, wavebot_hydro.omega, x.real) + 1j * np.interp(w, wavebot_hydro.omega, x.imag)
    z_direct = 0.5 * h * x / (k_hs - pto.k_pto - w**2 * (wavebot_device.mass + a) + 1j * w * (b - pto.b_pto))
    assert abs(res.z - z_direct) < 0.02 * abs(z_direct)  # cubic spline vs linear interpolation
    z, f = abs(res.z), abs(res.f_pto)
    assert 1.2 < z / case["heave_amplitude_m"] < 1.5
    assert 1.2 < f / case["actuator_force_amplitude_N"] < 1.5
    resonance = references.wavebot_study()["radiation_multisine_case063_mask2b"]["resonance_hz_all_methods"]
    assert model.resonance() / (2 * np.pi) == pytest.approx(resonance, abs=0.03)


def test_unstable_gains_reported_not_computed(model):
    bad = PIController(3527.0, 3000.0)  # PTO injects more damping than radiation removes
    assert not model.is_stable(bad)
    res = model.response_to_wave(0.11, 1.58, pto=bad)
    assert not res.stable and math.isnan(res.power) and np.isnan(res.z)
    assert not model.is_stable(PIController(1.2 * model.stiffness, -500.0))  # negative net stiffness
    assert model.is_stable(CASE149)


def test_multisine_superposition(model):
    sig = MultisineForce(0.25, 1.0, 100.0, 300.0, seed=2)
    res = model.response_to_multisine(sig)
    w, amp = sig.spectrum()
    assert np.allclose(res.v, amp / model.impedance(w), rtol=1e-12)
    one = model.response_to_force(amp[7], w[7])
    assert res.z[7] == pytest.approx(one.z, rel=1e-12)


def test_sea_state_power_and_matrix(model):
    sea = IrregularWave(hs=0.2, tp=1.6, duration=400.0, seed=3)
    res = model.response_to_sea(sea, pto=CASE149)
    assert res.energy_fraction > 0.999
    assert res.power == pytest.approx(np.sum(-0.5 * CASE149.b_pto * np.abs(res.v) ** 2), rel=1e-12)
    # the spectral (expected) power agrees with the random-phase realisation's components
    p_spec = model.sea_power(CASE149.k_pto, CASE149.b_pto, 0.2, 1.6, n=400)
    assert res.power == pytest.approx(p_spec, rel=0.03)
    pm = model.power_matrix([0.1, 0.2], [1.4, 1.8], pto=CASE149)
    assert np.allclose(pm.power[1], 4 * pm.power[0], rtol=1e-9)  # linear model: P ~ Hs^2
    k, b, p = model.optimal_gains_sea(0.2, 1.6)
    assert p >= p_spec and p >= model.sea_power(*model.optimal_gains(1.0, 1.6)[:2], 0.2, 1.6)
    assert model.is_stable(PIController(k, b))
    # a PI law cannot beat complex-conjugate control of every component: sum |F_i|^2/(8 B_i)
    w, w2f = model.spectral_excitation(0.2, 1.6)
    assert p < np.sum(w2f / (4 * analytic_k(w).real))
    # the optimised matrix at Hs = 0.2 m (scaled from the 0.1 m row) equals the direct optimum
    best = model.power_matrix([0.1, 0.2], [1.6], optimise=True)
    assert best.power[1, 0] == pytest.approx(p, rel=1e-4)
    assert (best.k_pto[1, 0], best.b_pto[1, 0]) == pytest.approx((k, b), rel=1e-2)
