"""Executors give identical results; the result store resumes after an interruption."""

import numpy as np
import pytest

from wectool.domain.executors import run_points
from wectool.domain.resultstore import ResultStore


def damped_oscillator_peak(p):
    """A deterministic numeric task: peak response of m x'' + c x' + k x = cos(w t)."""
    m, c, k = p
    w = np.linspace(0.1, 5.0, 2001)
    h = 1.0 / np.abs(k - m * w**2 + 1j * c * w)
    return {"peak": h.max(), "w_peak": w[np.argmax(h)], "curve": h[::200]}


POINTS = [(1.0 + 0.1 * i, 0.2 + 0.05 * (i % 3), 2.0 + 0.3 * i) for i in range(8)]


def test_executors_identical():
    serial = run_points(damped_oscillator_peak, POINTS, executor="serial", progress=False)
    pool = run_points(damped_oscillator_peak, POINTS, executor="process", workers=2, progress=False)
    dask = run_points(damped_oscillator_peak, POINTS, executor="dask", scheduler="inprocess", workers=2, progress=False)
    for a, b, c in zip(serial, pool, dask):
        for key in a:
            assert np.array_equal(a[key], b[key]) and np.array_equal(a[key], c[key])
    # analytic check: peak near sqrt(k/m - c^2/(2 m^2))
    m, c, k = POINTS[0]
    assert serial[0]["w_peak"] == pytest.approx(np.sqrt(k / m - c**2 / (2 * m**2)), abs=3e-3)


def test_store_resumes_and_matches_uninterrupted(tmp_path):
    params = {"m": np.array([p[0] for p in POINTS]), "c": np.array([p[1] for p in POINTS]),
              "k": np.array([p[2] for p in POINTS])}
    full = ResultStore(tmp_path / "full.h5", params, meta={"case": 1})
    for i, p in enumerate(POINTS):
        full.put(i, damped_oscillator_peak(p))
    full.flush()

    part = ResultStore(tmp_path / "part.h5", params, meta={"case": 1}, flush_seconds=0.0)
    for i in range(3):
        part.put(i, damped_oscillator_peak(POINTS[i]))
    resumed = ResultStore(tmp_path / "part.h5", params, meta={"case": 1})
    assert list(resumed.missing) == list(range(3, 8))
    for i in resumed.missing:
        resumed.put(int(i), damped_oscillator_peak(POINTS[i]))
    resumed.flush()
    import h5py

    with h5py.File(tmp_path / "full.h5") as a, h5py.File(tmp_path / "part.h5") as b:
        for key in ("peak", "w_peak", "curve"):
            assert np.array_equal(a["results"][key][()], b["results"][key][()])
        assert b["done"][()].all()

    from wectool.domain.errors import SceneError

    with pytest.raises(SceneError, match="holds a different sweep"):
        ResultStore(tmp_path / "part.h5", params, meta={"case": 2})
