"""The hybrid loop on real SPH runs: a correction fitted to SPH forced-radiation runs moves
the fast model toward SPH on runs it was not fitted to (slow: three axisymmetric Case130
runs and the 3D Case149 wave-tank run at the quick preset)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wectool.cache import cached_sph, scene_hydro
from wectool.domain.metrics import harmonic_fit, index_of_agreement
from wectool.fast.cummins import Cummins
from wectool.fast.frequency import FrequencyModel
from wectool.hybrid.correction import correction_from_runs
from wectool.scene import load_scene, scene_from_dict
from wectool.tanks.run import read_series
from wectool.validation import references

pytestmark = pytest.mark.slow

DP, DURATION = 0.05, 10.0
ROOT = Path(__file__).resolve().parents[1]


def _scene(amplitude):
    return scene_from_dict({
        "scene": {"name": f"c130_{amplitude:g}N", "test": "forced_radiation", "method": "sph"},
        "device": {"preset": "wavebot"}, "tank": {"depth": 1.5},
        "force": {"signal": "monochromatic", "amplitude": amplitude, "frequency": 0.6},
        "run": {"duration": DURATION, "dt": 0.01}, "sph": {"dp": DP, "every": 0.01}})


@pytest.fixture(scope="module")
def sph_cache(tmp_path_factory):
    """One SPH run cache for the module's tests."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("WECTOOL_CACHE", str(tmp_path_factory.mktemp("cache")))
        yield


@pytest.fixture(scope="module")
def correction(sph_cache):
    """(correction, hydro) fitted to the 400 N and 1000 N Case130 SPH runs (1600 N heaves
    past the vertical wall: deck awash)."""
    fit = [_scene(a) for a in (400.0, 1000.0)]
    hydro = scene_hydro(fit[0])
    runs = []
    for s in fit:
        rec = read_series(cached_sph(s, progress=False)[0])
        runs.append({"time": rec["time"], "force": rec["signal_force"], "velocity": rec["heave_velocity"],
                     "signal": s.force, "dp": DP})
    dev = fit[0].device
    return correction_from_runs(runs, FrequencyModel(dev, hydro).impedance, dev.hydrostatics().waterplane_area), hydro


def test_correction_moves_the_fast_model_toward_sph(correction):
    corr, hydro = correction
    check = _scene(800.0)
    dev = check.device
    w = 2 * math.pi * 0.6
    # the sign the study reports: potential flow is too low in Re(Zi)
    for row in corr.provenance["runs"]:
        assert row["zi_re"][0] > row["zi_bem_re"][0], row

    sph = read_series(cached_sph(check, progress=False)[0])
    t = np.arange(0.0, DURATION, 0.01)
    z_sph = np.interp(t, sph["time"], sph["heave"])
    d1 = {}
    for name, c in (("linear", None), ("corrected", corr)):
        ts = Cummins(dev, hydro, correction=c, omega_ref=w).run(DURATION - 0.01, 0.01, [check.force])
        d1[name] = index_of_agreement(z_sph, np.interp(t, ts.t, ts.z))
    print(f"Case130 800 N vs SPH (dp {DP} m): d1_z linear {d1['linear']:.3f}, corrected {d1['corrected']:.3f}; "
          f"correction b_f = {corr.b_f(np.array([w]))[0]:.0f} N s/m, Cd = {corr.cd:.3g}")
    assert d1["corrected"] > d1["linear"]


def test_case149_closed_loop_against_published_and_corrected(correction):
    """Case149 (H = 0.11 m, T = 1.58 s, PI PTO in closed loop) in the 3D wave tank at the
    quick preset: heave and actuator force amplitudes against the published SPH/experiment
    figures (0.02 m, 160 N), and the Case130 correction raising d1 of z and v between the
    fast model and SPH over the comparison window (after the wave front has arrived). The
    published figures are a sanity bound here (30 %): the quick preset's 0.11 m wave is 1.1 dp
    high, the study's run is at dp = 0.02 m. The float is ballasted to its design draft
    (sph.trim; its particle hull carries 2.4 % more than its weight at dp = 0.1 m). The SPH
    float heaves 0.0231 m (+15 %) and its actuator force is 181 N (+13 %); the correction
    fitted to the free-slip r-z Case130 runs raises d1 of z from 0.836 to 0.849 and of v
    from 0.832 to 0.846."""
    corr, _ = correction
    scene = load_scene(ROOT / "examples" / "case149_closed_loop.toml")
    hydro = scene_hydro(scene)
    sph = read_series(cached_sph(scene, progress=False)[0])
    f = 1.0 / scene.waves.period
    t0 = float(sph["attrs"]["comparison_start_s"])
    t = np.arange(t0, sph["time"][-1], 0.01)
    rec = {k: np.interp(t, sph["time"], sph[k]) for k in ("heave", "heave_velocity", "pto_force")}
    offset = rec["heave"].mean()  # the float is ballasted to its design draft (sph.trim)
    z_amp, f_amp = (abs(harmonic_fit(t, rec[k], f)) for k in ("heave", "pto_force"))
    paper = references.wavebot_study()["dynamic_case149_mask3"]
    d1 = {}
    for name, c in (("linear", None), ("corrected", corr)):
        ts = Cummins(scene.device, hydro, pto=scene.pto, correction=c, omega_ref=2 * math.pi * f).run(
            float(sph["time"][-1]), 0.01, [scene.waves])
        for key, col in (("z", "heave"), ("v", "heave_velocity")):
            d1[name, key] = index_of_agreement(rec[col], np.interp(t, ts.t, getattr(ts, key)))
    print(f"Case149 quick SPH over t >= {t0:.2f} s: heave {z_amp:.4f} m (mean {offset:+.4f} m), actuator force {f_amp:.0f} N "
          f"(published {paper['heave_amplitude_m']} m, {paper['actuator_force_amplitude_N']} N); d1 z/v linear "
          f"{d1['linear', 'z']:.3f}/{d1['linear', 'v']:.3f}, corrected {d1['corrected', 'z']:.3f}/{d1['corrected', 'v']:.3f}")
    assert z_amp == pytest.approx(paper["heave_amplitude_m"], rel=0.30)
    assert f_amp == pytest.approx(paper["actuator_force_amplitude_N"], rel=0.30)
    assert d1["corrected", "z"] > d1["linear", "z"] and d1["corrected", "v"] > d1["linear", "v"]
