"""PTO laws and force signals."""

import numpy as np
import pytest

from wectool.domain.control import PIController
from wectool.domain.errors import SceneError
from wectool.domain.signals import MonochromaticForce, MultisineForce, TabulatedForce


def test_pi_law_and_saturation():
    pto = PIController(3527.0, -1754.0, max_force=100.0)
    assert pto.force(0.0, 0.01, 0.0) == pytest.approx(35.27)
    assert pto.force(0.0, 0.0, 1.0) == -100.0
    # F = -Z_pto v for a harmonic motion v = i w z
    w = 4.0
    z = 0.02 + 0.01j
    f = PIController(3527.0, -1754.0).force(0.0, z, 1j * w * z)
    assert f == pytest.approx(-PIController(3527.0, -1754.0).impedance(w) * 1j * w * z)


def test_multisine_band_period_and_pink_slope():
    sig = MultisineForce(0.25, 1.00, period=100.0, rms=300.0, seed=7)
    w, a = sig.spectrum()
    f = w / (2 * np.pi)
    assert f.min() == pytest.approx(0.25) and f.max() == pytest.approx(1.00)
    assert np.allclose(np.diff(f), 0.01)
    slope = np.polyfit(np.log(f), np.log(np.abs(a)), 1)[0]
    assert slope == pytest.approx(-0.5, abs=1e-9)  # pink: power ~ 1/f
    t = np.arange(0, 100.0, 0.01)
    x = sig.force(t)
    assert np.sqrt(np.mean(x**2)) == pytest.approx(300.0, rel=1e-9)
    assert np.allclose(sig.force(t[:500] + 100.0), x[:500], atol=1e-9)  # periodic
    # spectrum by FFT over the period matches the declared amplitudes
    spec = np.fft.rfft(x) * 2 / len(x)
    idx = np.round(f * 100.0).astype(int)
    assert np.allclose(spec[idx], a, atol=1e-8 * 300)


def test_monochromatic_ramp_and_tabulated(tmp_path):
    sig = MonochromaticForce(800.0, 0.6, ramp_time=2.0)
    assert sig.force(0.0) == 0.0
    assert sig.force(1 / 0.6 * 3) == pytest.approx(800.0)
    csv = tmp_path / "f.csv"
    csv.write_text("t,F\n0,0\n1,10\n2,0\n")
    tab = TabulatedForce.from_csv(csv)
    assert tab.force(0.5) == pytest.approx(5.0)
    assert tab.force(3.0) == 0.0
    csv.write_text("t,F\n0,0\n1,x\n")
    with pytest.raises(SceneError, match="two numbers"):
        TabulatedForce.from_csv(csv)
