"""Validity map: where the linear and the corrected linear models leave the nonlinear reference."""

import numpy as np
import pytest
from conftest import A_INF, analytic_k

from wectool.fast.coefficients import Correction
from wectool.hybrid.validity import validity_map


@pytest.fixture(scope="module")
def vmap(wavebot_device, analytic_wavebot_hydro):
    drag = Correction(b_f=0.0, cd=1.5)  # pure quadratic drag: it vanishes at small motion
    return validity_map(wavebot_device, analytic_wavebot_hydro, drag, [1.0, 3000.0], [0.45, 0.62, 0.8], dp=0.02)


def test_tiny_motion_is_linear(vmap):
    """Drag ~ v^2 and the hydrostatic nonlinearity ~ z^2 vanish against the linear forces at
    1 N: both fast models agree with the nonlinear reference within 1 %."""
    assert np.all(vmap.err_linear[0] < 0.01) and np.all(vmap.err_corrected[0] < 0.01)


def test_large_motion_with_drag_departs_and_the_correction_helps(vmap):
    """At 3000 N near resonance (0.62 Hz) the drag is a large share of the damping: the
    linear model departs by more than 10 %, the describing-function correction is closer."""
    j = 1
    assert vmap.err_linear[1, j] > vmap.threshold
    assert vmap.err_corrected[1, j] < 0.5 * vmap.err_linear[1, j]


def test_sph_is_unreliable_below_dp(vmap):
    assert np.all(vmap.sph_unreliable[0]) and not np.any(vmap.sph_unreliable[1])


def test_saved_map_and_figure(vmap, tmp_path, wavebot_device):
    """The file holds the map: at 1 N the reference heave is linear theory's |F/(i w Zi)| with
    the exact coefficients and the linear model's departure is ~0; at 3000 N near resonance the
    drag makes the response sublinear. The figure is a PNG with something drawn on it."""
    import h5py
    import matplotlib.image

    from wectool.domain import plots

    with h5py.File(vmap.save(tmp_path / "v.h5"), "r") as f:
        assert f.attrs["dp"] == 0.02 and f.attrs["threshold"] == vmap.threshold
        amplitude, frequency = f["amplitude"][()], f["frequency"][()]
        z_ref, err_linear = f["z_ref"][()], f["err_linear"][()]
    assert np.array_equal(amplitude, [1.0, 3000.0]) and np.array_equal(frequency, [0.45, 0.62, 0.8])
    w = 2 * np.pi * frequency
    k = analytic_k(w)
    zi = k.real + 1j * (w * (wavebot_device.mass + A_INF + k.imag / w) - wavebot_device.hydrostatics().stiffness / w)
    np.testing.assert_allclose(z_ref[0], np.abs(1.0 / (1j * w * zi)), rtol=0.01)
    assert np.all(err_linear[0] < 0.01)
    assert z_ref[1, 1] < 0.5 * 3000.0 * z_ref[0, 1]  # near resonance, where drag is a large share of the damping
    png = plots.validity_map(vmap, tmp_path / "v.png", "test")
    image = matplotlib.image.imread(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and image.ndim == 3 and np.std(image[..., :3]) > 0.05


def test_linear_range_is_the_vertical_wall():
    """The WaveBot's waterplane area is constant from the deck awash (0.2 m freeboard) to
    the top of the cone (the wall reaches 0.16 m below the waterline)."""
    from wectool.domain.device import wavebot
    from wectool.hybrid.validity import linear_heave_range, linear_validity_warning

    dev = wavebot()
    lo, hi = linear_heave_range(dev)
    assert lo == pytest.approx(-0.20, abs=0.004) and hi == pytest.approx(0.16, abs=0.004)
    assert linear_validity_warning(dev, [-0.1, 0.1]) is None
    assert "past its validity" in linear_validity_warning(dev, 0.18)
