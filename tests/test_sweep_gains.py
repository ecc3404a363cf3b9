"""Vectorised gain studies: Routh verdict against eigenvalues, power against the model,
the grid optimum against the complex-conjugate one, files and the CLI."""

import json
import math

import h5py
import numpy as np
import pytest
from conftest import A_INF, analytic_k
from scipy.optimize import brentq

from wectool import wavebot
from wectool.cli import main
from wectool.domain.control import PIController
from wectool.domain.waves import group_velocity, wavenumber
from wectool.fast.frequency import FrequencyModel
from wectool.fast.gains import gain_power, gain_study_regular, gain_study_sea, routh_stable, stability_grid


@pytest.fixture(scope="module")
def model(wavebot_device, analytic_wavebot_hydro):
    return FrequencyModel(wavebot_device, analytic_wavebot_hydro)


def test_routh_matches_roots():
    rng = np.random.default_rng(0)
    for deg in (2, 3, 5, 8):
        roots = rng.normal(-0.3, 1.0, (400, deg)) + 0j
        pairs = deg // 2
        roots[:, :pairs] = rng.normal(-0.2, 0.5, (400, pairs)) + 1j * rng.normal(0, 2, (400, pairs))
        roots[:, pairs:2 * pairs] = np.conj(roots[:, :pairs])
        coeffs = np.array([np.real(np.poly(r)) for r in roots])
        assert np.array_equal(routh_stable(coeffs), np.all(roots.real < 0, axis=1))


def test_stability_grid_matches_poles(model):
    k = np.linspace(-20000, 40000, 25)
    b = np.linspace(-3000, 3000, 25)
    grid = stability_grid(model, k, b)
    for i in range(0, 25, 3):
        for j in range(0, 25, 3):
            poles = model.poles(PIController(k[i], b[j]))
            assert grid[i, j] == bool(np.all(poles.real < 0))
    assert not grid[k > model.stiffness].any()  # negative net stiffness
    assert grid[np.ix_(k < model.stiffness, b <= 0)].all()  # passive: stable


def test_power_grid_matches_model(model):
    k, b = np.array([0.0, 3527.0, 9000.0]), np.array([-2500.0, -1754.0, -100.0])
    study = gain_study_regular(model, 0.11, 1.58, k, b)
    for i, kk in enumerate(k):
        for j, bb in enumerate(b):
            ref = model.response_to_wave(0.11, 1.58, pto=PIController(kk, bb)).power
            assert study.power[i, j] == pytest.approx(ref, rel=1e-12)
    w, w2f = model.spectral_excitation(0.2, 1.6, n=50)
    p = gain_power(model, k, b, w, w2f)
    assert p[1, 1] == pytest.approx(model.sea_power(3527.0, -1754.0, 0.2, 1.6, n=50), rel=1e-12)


def test_grid_optimum_is_the_conjugate_optimum_and_unstable_is_nan(model):
    k_opt, b_opt, p_opt = model.optimal_gains(0.11, 1.58)
    k = np.linspace(-20000, 40000, 601)
    b = np.linspace(-3000, 2000, 501)
    study = gain_study_regular(model, 0.11, 1.58, k, b)
    kb, bb, pb = study.best
    assert abs(kb - k_opt) <= k[1] - k[0] and abs(bb - b_opt) <= b[1] - b[0]
    assert pb <= p_opt and pb == pytest.approx(p_opt, rel=1e-3)
    assert np.all(np.isnan(study.power[~study.stable])) and np.all(np.isfinite(study.power[study.stable]))
    sea = gain_study_sea(model, 0.2, 1.6, k[::10], b[::10])
    ks, bs, ps = sea.best
    assert ps <= model.optimal_gains_sea(0.2, 1.6, n=50)[2] * (1 + 1e-6)


def test_study_file_and_cli(tmp_path, model, analytic_wavebot_hydro):
    study = gain_study_regular(model, 0.11, 1.58, np.linspace(-1e4, 3e4, 41), np.linspace(-3e3, 1e3, 41))
    with h5py.File(study.save(tmp_path / "g.h5")) as f:
        assert np.array_equal(f["stable"][()], study.stable)
        assert np.allclose(f["power"][()], study.power, equal_nan=True)
    hydro = analytic_wavebot_hydro.save(tmp_path / "hydro.h5")
    scene = tmp_path / "s.toml"
    scene.write_text('[scene]\nname = "c149"\ntest = "moving_body_waves"\nmethod = "frequency"\n'
                     '[device]\npreset = "wavebot"\n[pto]\nlaw = "pi"\nk_pto = 3527.0\nb_pto = -1754.0\n'
                     '[waves]\ntype = "regular"\nheight = 0.11\nperiod = 1.58\n[tank]\ndepth = 2.0\n'
                     '[run]\nduration = 20.0\ndt = 0.01\n')
    out = tmp_path / "out"
    assert main(["gains", str(scene), "--hydro", str(hydro), "--out", str(out)]) == 0  # 201 x 201 grid
    assert main(["run", str(scene), "--hydro", str(hydro), "--out", str(out)]) == 0
    scene.write_text(scene.read_text().replace('"frequency"', '"cummins"'))
    assert main(["run", str(scene), "--hydro", str(hydro), "--out", str(out)]) == 0
    for name in ("c149_gains.png", "c149_frequency.png", "c149_cummins.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    # the exact coefficients of the test hydro at T = 1.58 s
    dev, w = wavebot(), 2 * np.pi / 1.58
    kr = analytic_k(w)
    a, b, kw = A_INF + kr.imag / w, kr.real, wavenumber(w)
    x = np.sqrt(4 * dev.rho * dev.g * group_velocity(w) * b / kw) * np.exp(-0.2j * kw)
    k_hs = dev.hydrostatics().stiffness
    # grid optimum: complex-conjugate control k = K - w^2 (M + A), b = -B, P = J/k (Haskind)
    with h5py.File(out / "c149_gains.h5") as f:
        k_grid, b_grid = f["k_pto"][()], f["b_pto"][()]
        kb, bb, pb = json.loads(f.attrs["best"])
    p_opt = dev.rho * dev.g * group_velocity(w) * 0.055**2 / (2 * kw)
    assert abs(kb - (k_hs - w**2 * (dev.mass + a))) <= k_grid[1] - k_grid[0]
    assert abs(bb + b) <= b_grid[1] - b_grid[0]
    assert 0.99 * p_opt < pb <= p_opt
    # Case149 response: the single-DOF equation of motion with the exact coefficients
    z_exact = 0.055 * x / (k_hs - 3527.0 - w**2 * (dev.mass + a) + 1j * w * (b + 1754.0))
    with h5py.File(out / "c149_frequency.h5") as f:
        assert abs(f["response/z"][0] - z_exact) < 1e-3 * abs(z_exact)
        f_r = f.attrs["resonance_hz"]
    reactance = lambda om: om * (dev.mass + A_INF + analytic_k(om).imag / om) - k_hs / om  # noqa: E731
    assert f_r == pytest.approx(brentq(reactance, 2 * np.pi * 0.3, 2 * np.pi * 1.0) / (2 * np.pi), rel=1e-6)
    # Cummins (radiation state-space fit) in the steady state: the frequency-domain amplitude
    with h5py.File(out / "c149_cummins.h5") as f:
        assert math.isclose(np.max(np.abs(f["z"][()][-300:])), abs(z_exact), rel_tol=0.02)
