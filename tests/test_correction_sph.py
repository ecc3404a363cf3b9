"""The hybrid loop on real SPH runs: a correction fitted to SPH forced-radiation runs moves
the fast model toward SPH on a run it was not fitted to (slow: three axisymmetric runs)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wectool.cache import cached_sph
from wectool.correction import correction_from_runs
from wectool.metrics import index_of_agreement
from wectool.model import FrequencyModel, scene_hydro
from wectool.scene import scene_from_dict
from wectool.sph.wec import read_series
from wectool.timedomain import Cummins

DP, DURATION = 0.05, 10.0


def _scene(amplitude):
    return scene_from_dict({
        "scene": {"name": f"c130_{amplitude:g}N", "test": "forced_radiation", "method": "sph"},
        "device": {"preset": "wavebot"}, "tank": {"depth": 1.5},
        "force": {"signal": "monochromatic", "amplitude": amplitude, "frequency": 0.6},
        "run": {"duration": DURATION, "dt": 0.01}, "sph": {"dp": DP, "every": 0.01}})


@pytest.mark.slow
def test_correction_moves_the_fast_model_toward_sph(tmp_path, monkeypatch):
    monkeypatch.setenv("WECTOOL_CACHE", str(tmp_path / "cache"))
    fit = [_scene(a) for a in (400.0, 1000.0)]  # 1600 N heaves past the vertical wall (deck awash)
    check = _scene(800.0)
    hydro = scene_hydro(check)
    series = {s.name: read_series(cached_sph(s, hydro, progress=False)[0]) for s in fit + [check]}
    runs = [{"time": series[s.name]["time"], "force": series[s.name]["pto_force"],
             "velocity": series[s.name]["heave_velocity"], "signal": s.force, "dp": DP} for s in fit]
    dev = check.device
    corr = correction_from_runs(runs, FrequencyModel(dev, hydro).impedance, dev.hydrostatics().waterplane_area)
    w = 2 * math.pi * 0.6
    # the sign the study reports: potential flow is too low in Re(Zi)
    for row in corr.provenance["runs"]:
        assert row["zi_re"][0] > row["zi_bem_re"][0], row

    sph = series[check.name]
    t = np.arange(0.0, DURATION, 0.01)
    z_sph = np.interp(t, sph["time"], sph["heave"])
    d1 = {}
    for name, c in (("linear", None), ("corrected", corr)):
        ts = Cummins(dev, hydro, correction=c, omega_ref=w).run(DURATION - 0.01, 0.01, [check.force])
        d1[name] = index_of_agreement(z_sph, np.interp(t, ts.t, ts.z))
    print(f"Case130 800 N vs SPH (dp {DP} m): d1_z linear {d1['linear']:.3f}, corrected {d1['corrected']:.3f}; "
          f"correction b_f = {corr.b_f(np.array([w]))[0]:.0f} N s/m, Cd = {corr.cd:.3g}")
    assert d1["corrected"] > d1["linear"]

