"""Constrained optimal control by harmonic balance: the unlimited optimum against the capture
width limit and |F|^2/(8 B33); force and stroke limits against single-harmonic optima derived
here; every optimum confirmed by the Cummins model (saturated PI in closed loop, or the optimal
force prescribed); the stability verdict of the best saturated PI gains."""

import math
import warnings

import numpy as np
import pytest

from wectool.domain.errors import SceneError
from wectool.domain.waves import IrregularWave, RegularWave
from wectool.fast.coefficients import Correction
from wectool.fast.constrained import (
    cummins_power,
    optimal_force,
    optimal_pi,
    saturated_pi,
)
from wectool.fast.frequency import FrequencyModel

TUTORIAL = RegularWave(2 * 0.0625, 1 / 0.3)  # WecOptTool tutorial 1: 0.0625 m amplitude, 0.3 Hz
F_LIMIT = 750.0  # [N]
SEA = IrregularWave(0.2, 3.0, duration=30.0, seed=1)  # repeats every 30 s


@pytest.fixture(scope="module")
def bem_model(wavebot_device, wavebot_hydro):
    return FrequencyModel(wavebot_device, wavebot_hydro)


@pytest.fixture(scope="module")
def analytic_model(wavebot_device, analytic_wavebot_hydro):
    return FrequencyModel(wavebot_device, analytic_wavebot_hydro)


def _time_average_power(opt):
    """-<F_pto v> on a fine grid over one period, from the time series."""
    t = np.linspace(0.0, opt.period, 4096, endpoint=False)
    return float(-np.mean(opt.force(t) * opt.velocity(t)))


def test_unlimited_optimum_is_the_capture_width_limit(analytic_model, wavebot_device):
    # Haskind-consistent excitation in deep water: P = |F|^2/(8B) = J/k = rho g^3 a^2/(4 w^3)
    wave = TUTORIAL
    w = wave.omega
    limit = wavebot_device.rho * 9.81**3 * (0.5 * wave.height) ** 2 / (4 * w**3)
    opt = optimal_force(analytic_model, wave)
    assert opt.power == pytest.approx(limit, rel=1e-6)
    assert opt.power_unlimited == pytest.approx(limit, rel=1e-6)
    assert _time_average_power(opt) == pytest.approx(opt.power, rel=1e-9)
    # through the constrained solver: a limit that never binds changes nothing
    loose = optimal_force(analytic_model, wave, f_max=10 * opt.peak_force, z_max=10 * opt.peak_stroke)
    assert loose.power == pytest.approx(limit, rel=1e-6)


def test_unlimited_optimum_bem_wavebot(bem_model, wavebot_hydro):
    _, b, x, _ = wavebot_hydro.heave()
    i = int(np.argmin(np.abs(wavebot_hydro.omega - TUTORIAL.omega)))
    assert wavebot_hydro.omega[i] == pytest.approx(TUTORIAL.omega, rel=1e-12)  # a BEM frequency
    reference = abs(x[i] * 0.5 * TUTORIAL.height) ** 2 / (8 * b[i])
    opt = optimal_force(bem_model, TUTORIAL)
    assert opt.power == pytest.approx(reference, rel=1e-6)
    print(f"\nunlimited optimum, WaveBot BEM, 0.0625 m at 0.3 Hz: {opt.power:.2f} W")


def test_force_limit_regular_wave(bem_model):
    """WecOptTool's tutorial 1 (0.0625 m at 0.3 Hz, 750 N), for orientation: WecOptTool's
    48.2 W for it uses 10 harmonics; the BEM band here holds 5."""
    opt = optimal_force(bem_model, TUTORIAL, f_max=F_LIMIT)
    assert np.max(np.abs(opt.force(opt.t))) <= F_LIMIT * (1 + 1e-6)
    assert opt.power < 0.5 * opt.power_unlimited
    assert _time_average_power(opt) == pytest.approx(opt.power, rel=1e-9)
    td = cummins_power(bem_model, TUTORIAL, opt, memory=10.0)
    assert td == pytest.approx(opt.power, rel=0.01)
    # one harmonic only: F_pto = Y, V = (F + Y)/Zi, P = -0.5 Re(Y conj V) is best on |Y| = f_max
    one = optimal_force(bem_model, TUTORIAL, f_max=F_LIMIT, n_harmonics=1, oversample=40)
    w = TUTORIAL.omega
    f = complex(bem_model.coeffs.excitation(w)) * 0.5 * TUTORIAL.height
    zi = complex(bem_model.impedance(w))
    y = F_LIMIT * np.exp(1j * np.linspace(0, 2 * np.pi, 200001))
    scan = np.max(-0.5 * np.real(y * np.conj((f + y) / zi)))
    gap = 1 / math.cos(math.pi / len(one.t))  # the amplitude may exceed f_max between points
    assert scan * (1 - 1e-6) <= one.power <= scan * gap**2
    print(f"750 N limit: unstructured {opt.power:.2f} W ({len(opt.omega)} harmonics, {opt.seconds:.3f} s), "
          f"Cummins {td:.2f} W; one harmonic {one.power:.2f} W")


def test_best_saturated_pi_gains_regular_wave(bem_model):
    with pytest.warns(UserWarning, match="unstable"):
        pi = optimal_pi(bem_model, TUTORIAL, f_max=F_LIMIT)
    # net stiffness K_hs - k < 0: the characteristic polynomial is negative at s = 0 and
    # positive at infinity, so the loop without the limit has a real unstable pole
    assert pi.k_pto > bem_model.stiffness
    assert pi.stable is False
    assert pi.peak_force <= F_LIMIT * (1 + 1e-9)
    assert pi.power < pi.power_unlimited
    td = cummins_power(bem_model, TUTORIAL, pi, memory=10.0)
    assert td == pytest.approx(pi.power, rel=0.01)
    # the best gains beat the unlimited complex-conjugate gains clipped at 750 N
    k0, b0, _ = bem_model.optimal_gains(TUTORIAL.height, TUTORIAL.period)
    clipped = saturated_pi(bem_model, TUTORIAL, k0, b0, F_LIMIT)
    assert clipped.stable and clipped.power < pi.power
    assert cummins_power(bem_model, TUTORIAL, clipped, memory=10.0) == pytest.approx(clipped.power, rel=0.01)
    # the best gains whose loop is stable without the limit absorb less, and are confirmed too
    safe = optimal_pi(bem_model, TUTORIAL, f_max=F_LIMIT, stable_only=True)
    assert safe.stable and clipped.power < safe.power <= pi.power
    td_safe = cummins_power(bem_model, TUTORIAL, safe, memory=10.0)
    assert td_safe == pytest.approx(safe.power, rel=0.01)
    print(f"750 N stable-only PI: k = {safe.k_pto:.4g} N/m, b = {safe.b_pto:.4g} N s/m, {safe.power:.2f} W "
          f"(Cummins {td_safe:.2f} W)")
    print(f"750 N saturated PI: k = {pi.k_pto:.4g} N/m, b = {pi.b_pto:.4g} N s/m, {pi.power:.2f} W "
          f"(Cummins {td:.2f} W), saturated {100 * pi.saturated_fraction:.0f} % of the time, unlimited loop "
          f"stable: {pi.stable}; {pi.seconds:.2f} s; clipped conjugate gains {clipped.power:.2f} W")


def test_stroke_limit_single_harmonic(analytic_model):
    """With the fundamental only, P(V) = 0.5 Re(F conj V) - 0.5 B |V|^2 under |V| <= w z_max:
    at fixed |V| the best phase is F's, and P(r) = 0.5 |F| r - 0.5 B r^2 grows up to r = |F|/(2B),
    so a stroke below the free optimum's gives V = w z_max F/|F|, the conjugate-control
    velocity scaled down to the stroke limit."""
    wave = TUTORIAL
    w = wave.omega
    f = abs(complex(analytic_model.coeffs.excitation(w))) * 0.5 * wave.height
    b = float(analytic_model.impedance(w).real)
    z_free = f / (2 * b) / w
    z_max = 0.4 * z_free

    def p_of(r):
        return 0.5 * f * r - 0.5 * b * r * r

    one = optimal_force(analytic_model, wave, z_max=z_max, n_harmonics=1, oversample=40)
    gap = 1 / math.cos(math.pi / len(one.t))
    assert np.max(np.abs(one.position(one.t))) <= z_max * (1 + 1e-6)
    assert p_of(w * z_max) * (1 - 1e-6) <= one.power <= p_of(w * z_max * gap)
    assert one.power < 0.75 * one.power_unlimited
    # a linear PI law moves at one frequency, and its two gains reach any complex V there
    pi = optimal_pi(analytic_model, wave, z_max=z_max)
    assert pi.stable
    assert p_of(w * z_max) * (1 - 1e-5) <= pi.power <= p_of(w * z_max / math.cos(math.pi / len(pi.t)))
    # more harmonics shape a flatter stroke and absorb more within the same limit
    many = optimal_force(analytic_model, wave, z_max=z_max, n_harmonics=9)
    assert np.max(np.abs(many.position(many.t))) <= z_max * (1 + 1e-6)
    assert many.power > one.power
    print(f"\nstroke {z_max:.4f} m: analytic {p_of(w * z_max):.3f} W, one harmonic {one.power:.3f} W, "
          f"PI {pi.power:.3f} W, 9 harmonics {many.power:.3f} W, unlimited {one.power_unlimited:.3f} W")


def test_force_limit_irregular_sea(bem_model):
    opt = optimal_force(bem_model, SEA, f_max=300.0)
    assert np.max(np.abs(opt.force(opt.t))) <= 300.0 * (1 + 1e-6)
    assert opt.power < opt.power_unlimited
    td = cummins_power(bem_model, SEA, opt, memory=10.0)
    assert td == pytest.approx(opt.power, rel=0.01)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pi = optimal_pi(bem_model, SEA, f_max=300.0)
    assert any("unstable" in str(c.message) for c in caught) == (not pi.stable)  # warned iff unstable
    td_pi = cummins_power(bem_model, SEA, pi, memory=10.0)
    assert td_pi == pytest.approx(pi.power, rel=0.01)
    assert pi.power < pi.power_unlimited
    print(f"\nsea Hs 0.2 m Tp 3 s, 300 N: unlimited {opt.power_unlimited:.2f} W, unstructured {opt.power:.2f} W "
          f"({len(opt.omega)} harmonics, {opt.seconds:.2f} s, Cummins {td:.2f} W), PI {pi.power:.2f} W "
          f"(k = {pi.k_pto:.4g}, b = {pi.b_pto:.4g}, Cummins {td_pi:.2f} W, {pi.seconds:.2f} s, "
          f"stable without the limit: {pi.stable})")


def test_incompatible_limits_name_the_relaxation(bem_model):
    with pytest.raises(SceneError, match=r"would have to be ([0-9.]+) % larger") as err:
        optimal_force(bem_model, TUTORIAL, f_max=200.0, z_max=0.02)
    grow = 1 + float(err.value.problem.split("would have to be ")[1].split(" %")[0]) / 100
    ok = optimal_force(bem_model, TUTORIAL, f_max=200.0 * grow * 1.002, z_max=0.02 * grow * 1.002)
    assert np.max(np.abs(ok.force(ok.t))) <= 200.0 * grow * 1.002 * (1 + 1e-6)
    with pytest.raises(SceneError):
        optimal_force(bem_model, TUTORIAL, f_max=200.0 * grow * 0.99, z_max=0.02 * grow * 0.99)


def test_quadratic_drag_is_refused(wavebot_device, wavebot_hydro):
    model = FrequencyModel(wavebot_device, wavebot_hydro, correction=Correction(cd=1.0))
    with pytest.raises(SceneError, match="quadratic drag"):
        optimal_force(model, TUTORIAL, f_max=F_LIMIT)
