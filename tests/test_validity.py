"""Validity map: where the linear and the corrected linear models leave the nonlinear reference."""

import numpy as np
import pytest

from wectool.model import Correction
from wectool.validity import validity_map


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


def test_sph_is_unreliable_below_dp(vmap, tmp_path):
    assert np.all(vmap.sph_unreliable[0]) and not np.any(vmap.sph_unreliable[1])
    from wectool import plots

    png = plots.validity_map(vmap, tmp_path / "v.png", "test")
    assert png.stat().st_size > 10_000
    import h5py

    with h5py.File(vmap.save(tmp_path / "v.h5"), "r") as f:
        assert f.attrs["dp"] == 0.02 and f["err_linear"].shape == (2, 3)


def test_linear_range_is_the_vertical_wall():
    """The WaveBot's waterplane area is constant from the deck awash (0.2 m freeboard) to
    the top of the cone (the wall reaches 0.16 m below the waterline)."""
    from wectool.device import wavebot
    from wectool.validity import linear_heave_range, linear_validity_warning

    dev = wavebot()
    lo, hi = linear_heave_range(dev)
    assert lo == pytest.approx(-0.20, abs=0.004) and hi == pytest.approx(0.16, abs=0.004)
    assert linear_validity_warning(dev, [-0.1, 0.1]) is None
    assert "past its validity" in linear_validity_warning(dev, 0.18)
