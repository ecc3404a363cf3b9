"""Fitting the viscous correction: recovers known b_f and Cd from describing-function data."""


import numpy as np
import pytest

from wectool.hybrid.correction import ViscousCorrection, describing_factor, fit_correction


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


@pytest.mark.parametrize("bf_coeffs", [[80.0], [25.0, 10.0]], ids=["constant b_f", "b_f linear in omega"])
def test_runs_at_several_amplitudes_recover_the_cummins_drag(tmp_path, wavebot_device, analytic_wavebot_hydro,
                                                             bf_coeffs):
    """Independent reference: Cummins runs with a known true quadratic force -0.5 rho Cd A |v| v
    and friction b_f (time domain, no describing function inside; a frequency-dependent b_f
    taken at each run's frequency) at 3 amplitudes x 3 frequencies; the describing-function
    fit over amplitudes returns the Cd and b_f(omega) put in."""
    from wectool.domain.signals import MonochromaticForce
    from wectool.fast.coefficients import Correction
    from wectool.fast.cummins import Cummins
    from wectool.fast.frequency import FrequencyModel
    from wectool.hybrid.correction import correction_from_runs

    cd = 1.2
    area = wavebot_device.hydrostatics().waterplane_area
    runs = []
    for f in (0.5, 0.6, 0.75):
        bf = float(np.polyval(bf_coeffs, 2 * np.pi * f))
        solver = Cummins(wavebot_device, analytic_wavebot_hydro, correction=Correction(bf, cd, area))
        for amp in (150.0, 500.0, 1500.0):
            sig = MonochromaticForce(amp, f, ramp_time=4.0)
            ts = solver.run(40.0, 0.01, [sig])
            runs.append({"time": ts.t, "force": ts.f_ext, "velocity": ts.v, "signal": sig,
                         "label": f"cummins {amp:g} N {f:g} Hz", "dp": None})
    bem = FrequencyModel(wavebot_device, analytic_wavebot_hydro)
    corr = correction_from_runs(runs, bem.impedance, area, rho=wavebot_device.rho, degree=len(bf_coeffs) - 1,
                                provenance={"source": "test"})
    assert corr.cd == pytest.approx(cd, rel=0.03)
    for w in 2 * np.pi * np.array([0.5, 0.75]):
        assert corr.b_f(w) == pytest.approx(np.polyval(bf_coeffs, w), rel=0.05)
    assert corr.notes == "" and len(corr.provenance["runs"]) == 9
    # the residuals are small against the drag part of the damping
    drag_part = corr.observations["v_factor"] * 0.5 * wavebot_device.rho * cd * area
    assert np.max(np.abs(corr.observations["residual"])) < 0.05 * np.max(drag_part)
    again = ViscousCorrection.load(corr.save(tmp_path / "c.h5"))
    np.testing.assert_array_equal(again.observations["residual"], corr.observations["residual"])
    assert again.provenance["runs"][0]["label"] == "cummins 150 N 0.5 Hz"


def test_multisine_runs_recover_the_drag_by_stochastic_linearisation(wavebot_device, analytic_wavebot_hydro):
    """Cummins runs with a true quadratic force under a pink multisine (Case063's kind, 50 s
    period) at three rms levels. The fit uses c_v = sqrt(8/pi) sigma_v per component, exact
    for Gaussian velocity only: a periodic multisine is nearly Gaussian, so Cd comes back
    within 10 % and b_f within 20 %."""
    from wectool.domain.signals import MultisineForce
    from wectool.fast.coefficients import Correction
    from wectool.fast.cummins import Cummins
    from wectool.fast.frequency import FrequencyModel
    from wectool.hybrid.correction import correction_from_runs

    area = wavebot_device.hydrostatics().waterplane_area
    solver = Cummins(wavebot_device, analytic_wavebot_hydro, correction=Correction(60.0, 1.2, area))
    runs = []
    for rms in (50.0, 200.0, 600.0):
        sig = MultisineForce(0.3, 1.0, 50.0, rms, seed=63)
        ts = solver.run(150.0, 0.01, [sig])
        runs.append({"time": ts.t, "force": ts.f_ext, "velocity": ts.v, "signal": sig})
    corr = correction_from_runs(runs, FrequencyModel(wavebot_device, analytic_wavebot_hydro).impedance, area,
                                rho=wavebot_device.rho)
    assert len(corr.observations["omega"]) == 3 * 36  # one observation per component and run
    assert corr.cd == pytest.approx(1.2, rel=0.1)
    assert corr.b_f(3.0) == pytest.approx(60.0, rel=0.2)


def test_a_record_shorter_than_one_period_is_refused():
    from wectool.domain.errors import SceneError
    from wectool.domain.signals import MonochromaticForce
    from wectool.hybrid.correction import run_observations

    t = np.linspace(0, 1.0, 101)
    with pytest.raises(SceneError, match="shorter than one period"):
        run_observations(t, np.cos(t), np.sin(t), MonochromaticForce(100.0, 0.5))
