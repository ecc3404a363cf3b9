"""Design sweeps: physics of the hull family, identical executors, resumption after SIGKILL."""

import math
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from wectool.domain.waves import group_velocity, jonswap, wavenumber
from wectool.hybrid.design import SweepSettings, design_sweep, evaluate_design, grid_points
from wectool.validation import references

SETTINGS = dict(n_freq=12, panel_size=0.15, nk=12, nb=12)


def test_grid_points_and_wavebot_point(tmp_path):
    pts = grid_points(radius=[0.7, 0.88], mass=[858.0])
    assert len(pts["radius"]) == 2 and np.all(pts["wall_draft"] == 0.16)
    settings = SweepSettings(cache=str(tmp_path), **SETTINGS)
    res = evaluate_design((0.88, 0.16, 0.37, 0.35, 858.0), settings)
    published = references.wavebot_study()["radiation_multisine_case063_mask2b"]["resonance_hz_all_methods"]
    assert res["resonance_hz"] == pytest.approx(published, abs=0.03)
    assert res["stiffness"] == pytest.approx(1000 * 9.81 * math.pi * 0.88**2)
    cone = math.pi * 0.37 / 3 * (0.88**2 + 0.88 * 0.35 + 0.35**2)
    assert res["volume"] == pytest.approx(math.pi * 0.88**2 * 0.16 + cone, rel=1e-3)
    # in a sea state no heaving body of revolution absorbs more than the sum of J/k over
    # the spectral components (deep water)
    om = np.linspace(0.01, 20.0, 20000)
    sea = settings.waves
    bound = np.sum(1000 * 9.81 * group_velocity(om) * jonswap(om, sea["hs"], sea["tp"], sea["gamma"])
                   / wavenumber(om)) * (om[1] - om[0])
    assert 0 < res["best_power"] < bound and res["best_b_pto"] < 0  # absorbing gains are damping (b < 0)


def test_executors_give_identical_files(tmp_path):
    pts = grid_points(radius=[0.75, 0.9], cone_depth=[0.3])
    files = {}
    for ex, kw in (("serial", {}), ("process", {"workers": 2}), ("dask", {"scheduler": "inprocess", "workers": 2})):
        s = SweepSettings(cache=str(tmp_path / f"cache_{ex}"), **SETTINGS)
        files[ex] = design_sweep(pts, s, tmp_path / f"{ex}.h5", executor=ex, progress=False, **kw)
    for key, ref in files["serial"].items():
        for ex in ("process", "dask"):
            assert np.array_equal(ref, files[ex][key], equal_nan=True), (ex, key)


SCRIPT = """
import sys
from wectool.hybrid.design import SweepSettings, design_sweep, grid_points
pts = grid_points(radius=[0.7, 0.8, 0.9, 1.0], wall_draft=[0.1, 0.2])
s = SweepSettings(cache=sys.argv[2], n_freq=12, panel_size=0.15, nk=12, nb=12)
design_sweep(pts, s, sys.argv[1], executor="serial", progress=False, flush_seconds=0.0)
"""


def _done(path):
    try:
        with h5py.File(path, "r") as f:
            return int(f["done"][()].sum())
    except (OSError, KeyError):
        return 0


def test_sweep_killed_and_resumed_matches_uninterrupted(tmp_path):
    out = tmp_path / "killed.h5"
    cache = tmp_path / "cache"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out), str(cache)])
    deadline = time.monotonic() + 240
    while _done(out) < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done_at_kill = _done(out)
    assert 1 <= done_at_kill < 8, done_at_kill

    pts = grid_points(radius=[0.7, 0.8, 0.9, 1.0], wall_draft=[0.1, 0.2])
    s = SweepSettings(cache=str(cache), n_freq=12, panel_size=0.15, nk=12, nb=12)
    calls = []
    import wectool.hybrid.design as design

    original = design.evaluate_design

    def counting(point, settings):
        calls.append(point)
        return original(point, settings)

    design.evaluate_design = counting
    try:
        resumed = design_sweep(pts, s, out, executor="serial", progress=False)
    finally:
        design.evaluate_design = original
    assert len(calls) == 8 - done_at_kill  # only the missing points ran
    full = design_sweep(pts, s, tmp_path / "full.h5", executor="serial", progress=False)
    for key in full:
        assert np.array_equal(full[key], resumed[key], equal_nan=True), key


def test_best_regular_wave_power_reaches_the_heave_absorption_limit(tmp_path):
    """Falnes: an axisymmetric heaving body absorbs at most J/k in a regular wave (capture
    width lambda/2pi), whatever its shape; the best PI gains reach that limit."""
    H, T, depth = 0.11, 1.58, 2.0
    w = 2 * math.pi / T
    limit = 1000 * 9.81 * H**2 / 8 * float(group_velocity(w, depth)) / float(wavenumber(w, depth))
    settings = SweepSettings(n_freq=21, panel_size=0.12, depth=depth, cache=str(tmp_path), nk=161, nb=161,
                             waves={"type": "regular", "height": H, "period": T}, k_range=(-15000, 15000),
                             b_range=(-4000, -100))
    for point in ((0.88, 0.16, 0.37, 0.35, 858.0), (1.1, 0.1, 0.3, 0.3, math.nan)):
        best = evaluate_design(point, settings)["best_power"]
        assert best <= limit * 1.005
        assert best == pytest.approx(limit, rel=0.02), point


def test_changed_correction_is_a_different_sweep(tmp_path):
    """Resuming must not mix points computed with an older correction of the same file."""
    from wectool.domain.errors import SceneError
    from wectool.hybrid.correction import ViscousCorrection

    path = tmp_path / "corr.h5"
    ViscousCorrection([100.0], 0.0, 2.4).save(path)
    pts = grid_points(radius=[0.88])
    s = SweepSettings(cache=str(tmp_path / "cache"), correction=str(path), **SETTINGS)
    design_sweep(pts, s, tmp_path / "sweep.h5", executor="serial", progress=False)
    ViscousCorrection([250.0], 0.0, 2.4).save(path)
    with pytest.raises(SceneError, match="holds a different sweep"):
        design_sweep(pts, s, tmp_path / "sweep.h5", executor="serial", progress=False)
