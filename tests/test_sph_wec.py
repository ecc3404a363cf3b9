"""Scene -> SPH tank: [sph] validation, presets, the run's files; the Case130 run (slow)."""

from __future__ import annotations

import math
from pathlib import Path

import numba
import numpy as np
import pytest

import wectool
from wectool.runners.sph import run_scene
from wectool.scene import scene_from_dict
from wectool.tanks.options import AXISYMMETRIC_PRESETS, PRESETS, options
from wectool.tanks.run import read_series
from wectool.validation import references

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _scene(sph=None, **run):
    raw = {"scene": {"name": "t", "test": "forced_radiation", "method": "sph"},
           "device": {"preset": "wavebot"},
           "force": {"signal": "monochromatic", "amplitude": 800.0, "frequency": 0.6},
           "tank": {"depth": 1.5}, "run": {"duration": 26.0, "dt": 0.005, **run}}
    if sph is not None:
        raw["sph"] = sph
    return scene_from_dict(raw)


def test_presets_fill_the_table():
    quick = options(_scene({"preset": "quick", "mode": "3d"}))
    assert quick.dp == PRESETS["quick"]["dp"] and quick.duration == PRESETS["quick"]["max_duration"]
    paper = options(_scene({"preset": "paper", "mode": "3d"}))
    assert paper.dp == 0.02 and paper.duration == 26.0
    axi = options(_scene({"preset": "quick"}))  # a heaving float of revolution: r-z by default
    assert axi.axisymmetric and axi.dp == AXISYMMETRIC_PRESETS["quick"]["dp"] and axi.duration == 26.0
    mine = options(_scene({"preset": "quick", "dp": 0.08, "duration": 4.0, "coefsound": 5}))
    assert (mine.dp, mine.duration, mine.coefsound) == (0.08, 4.0, 5.0)
    assert mine.settings(1.5).sound_speed(1.5) == pytest.approx(5 * math.sqrt(9.81 * 1.5))


@pytest.mark.parametrize("table, field", [({"preset": "fast"}, "sph.preset"), ({"dpp": 0.1}, "sph.dpp"),
                                          ({"dp": -0.1}, "sph.dp"), ({"dp": 2.0}, "sph.dp"),
                                          ({"duration": 0}, "sph.duration"), ({"coefsound": 0.5}, "sph.coefsound"),
                                          ({"threads": 0}, "sph.threads"), ({"cfl": 2.0}, "sph.cfl")])
def test_bad_sph_keys_name_the_field(table, field):
    with pytest.raises(wectool.SceneError) as exc:
        options(_scene(table))
    assert exc.value.field == field


def test_deep_water_wave_tank_is_refused_clearly(tmp_path):
    raw = {"scene": {"name": "t", "test": "fixed_body_waves", "method": "sph"},
           "waves": {"type": "regular", "height": 0.09, "period": 1.54}, "tank": {"depth": "inf"}}
    with pytest.raises(wectool.SceneError, match="finite depth"):
        run_scene(scene_from_dict(raw), tmp_path, progress=False)


def test_example_scenes_validate():
    """Both radiation scenes validate on the quick preset; the 100 s multisine (longer than
    the preset's long_run) gets its coarser dp (0.05 m, rounded to 0.88/18 m so the
    WaveBot's waterline radius is a cell face), the 26 s Case130 keeps 0.04 m (0.88/22).
    Both run with particle shifting (A = 2, DualSPHysics' coefficient); the 3D tank without."""
    dps = {}
    for name in ("case130_radiation.toml", "case063_multisine.toml"):
        opts = options(wectool.load_scene(EXAMPLES / name))
        assert opts.preset == "quick" and opts.axisymmetric and opts.trim
        assert opts.settings(1.5).shifting == 2.0
        dps[name] = opts.dp
    three_d = options(wectool.load_scene(EXAMPLES / "case004_fixed.toml"))
    assert not three_d.axisymmetric and three_d.settings(2.0).shifting == 0.0
    assert dps == {"case130_radiation.toml": 0.04, "case063_multisine.toml": pytest.approx(0.88 / 18)}


@pytest.mark.parametrize("mode, dp", [("3d", 0.2), ("axisymmetric", 0.1)])
def test_run_scene_writes_series_and_plot(tmp_path, analytic_wavebot_hydro, mode, dp):
    """The run's series, recorded every step, against the physics of the float: the PTO
    column is the scene's forcing 800 N cos(2 pi 0.6 t); the heave is the trapezoidal
    integral of the heave velocity (the integrator's own rule, to round-off); the velocity
    is the integral of (fluid force + PTO + trim - M g)/M, within 10 % of what the PTO
    force alone would give over the run (the integrator takes the mid-step fluid force,
    the file the end-of-step one: 3-4 % off at these dp); at t = 0 the float rests at its
    design draft, the fluid carries rho0*g*V_submerged (10 %: this coarse hull misses it by
    up to 5 %) and with the ballast it holds the weight M g (1 %). The plot is a drawn
    image."""
    from matplotlib.image import imread

    numba.set_num_threads(1)
    try:
        scene = _scene({"preset": "quick", "mode": mode, "dp": dp, "duration": 0.06, "every": 1e-5,
                        "settle": 0.05})
        h5, png = run_scene(scene, tmp_path, hydro=analytic_wavebot_hydro, progress=False)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    s = read_series(h5)
    t, z, v, fz = s["time"], s["heave"], s["heave_velocity"], s["fluid_force"][:, 2]
    mass, g, f0, w = 858.0, 9.81, 800.0, 2 * math.pi * 0.6
    trim = s["attrs"]["trim_body"]
    assert t[0] == 0.0 and t[-1] >= 0.06 - 1e-9 and len(t) > 10
    np.testing.assert_allclose(s["signal_force"], f0 * np.cos(w * t), rtol=1e-12, atol=1e-9)
    assert np.all(s["pto_force"] == 0.0)  # no PTO law: the 800 N is a prescribed signal
    np.testing.assert_allclose(z, np.r_[0.0, np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))],
                               rtol=0, atol=1e-12 * np.abs(z).max())
    np.testing.assert_allclose(s["position"][:, 2], z, rtol=0, atol=1e-12)
    accel = (fz + s["signal_force"] + trim - mass * g) / mass
    momentum = np.r_[0.0, np.cumsum(0.5 * (accel[1:] + accel[:-1]) * np.diff(t))]
    assert np.abs(v - momentum).max() < 0.1 * f0 / mass * t[-1], np.abs(v - momentum).max()
    assert v[-1] > 0.0  # 800 N up from rest
    rho_g_v = 1000.0 * g * wectool.wavebot().hydrostatics().volume
    assert fz[0] == pytest.approx(rho_g_v, rel=0.1)
    assert fz[0] + trim == pytest.approx(mass * g, rel=0.01)
    image = imread(png)
    assert image.ndim == 3 and min(image.shape[:2]) > 100 and image[..., :3].std() > 0.01
    assert {"d1_z", "d1_v", "dp", "particles", "wall_s"} <= set(s["attrs"])


@pytest.mark.slow
def test_case130_quick_against_linear_model(tmp_path):
    """Case130 (800 N, 0.60 Hz forced heave) at the quick preset, its whole 26 s, against the
    Cummins model with BEM coefficients: d1 of z and v > 0.92 (the study: d1 = 0.96 for z
    and v against experiment at dp = 3 cm; this preset gives 0.95)."""
    scene = wectool.load_scene(EXAMPLES / "case130_radiation.toml")
    h5, _ = run_scene(scene, tmp_path, progress=False)
    s = read_series(h5)
    attrs = s["attrs"]
    paper = references.wavebot_study()["radiation_monochromatic_case130_mask3"]["runs"][0]
    print(f"quick: d1_z = {attrs['d1_z']:.3f}, d1_v = {attrs['d1_v']:.3f}, wall {attrs['wall_s']:.0f} s, "
          f"{attrs['particle_steps_per_s']:.3g} particle-steps/s; paper dp = 3 cm: "
          f"{paper['particles'] * paper['steps'] / (paper['runtime_h'] * 3600):.3g} particle-steps/s")
    assert s["time"][-1] >= 26.0 - 1e-9
    assert attrs["d1_z"] > 0.92 and attrs["d1_v"] > 0.92


@pytest.mark.slow
def test_case004_quick_force_against_bem_excitation(tmp_path):
    """Case004 (float held fixed in regular waves H = 0.09 m, T = 1.54 s) in the 3D wave
    tank at the quick preset: the vertical wave force's first harmonic within 15 % of the
    BEM excitation force (the study: d1 = 0.89 against experiment at dp = 3 cm). The tank's
    1.2 m transverse damping strip keeps the float's scattered waves from coming back off the
    side mirror plane: over 7.66-12 s the force is 294 N against the BEM's 291 N (+1.2 %),
    where a 0.4 m strip gives +23 %."""
    scene = wectool.load_scene(EXAMPLES / "case004_fixed.toml")
    h5, _ = run_scene(scene, tmp_path, progress=False)
    attrs = read_series(h5)["attrs"]
    paper = references.wavebot_study()["static_case004_mask1"]["runs"][0]
    print(f"quick: force amplitude SPH {attrs['amplitude_force_sph']:.0f} N, BEM {attrs['amplitude_force_fast']:.0f} N, "
          f"d1 = {attrs['d1_force']:.3f}, wall {attrs['wall_s']:.0f} s, {attrs['particles']} particles, "
          f"{attrs['steps']} steps; paper dp = 3 cm: {paper['particles']:.3g} particles, {paper['steps']:.3g} steps, "
          f"{paper['runtime_h']} h (GPU)")
    assert attrs["amplitude_force_sph"] == pytest.approx(attrs["amplitude_force_fast"], rel=0.15)


def test_wave_tank_layout_follows_the_study():
    """Float one wavelength from the paddle, phase referenced at the float, half domain with
    mirror planes at y = 0 and y = width/2, transverse strip and beach damping."""
    from wectool.sph import Settings
    from wectool.sph.damping import DampingZone
    from wectool.sph.wavemaker import Piston
    from wectool.tanks.general import general_tank
    from wectool.tanks.presets import wave_spec

    scene = wectool.load_scene(EXAMPLES / "case149_closed_loop.toml")
    wave = scene.waves
    s = Settings(dim=3, dp=0.2, coefsound=3.0, h_water=2.0)
    tk = general_tank(wave_spec(scene.device, wave, s, pto=scene.pto), s)
    body = tk.bodies[0]
    assert body.center_of_gravity[0] == pytest.approx(wave.length, abs=0.1)
    assert body.dofs == ("heave",) and body.forces == (scene.pto,) and body.fraction == 0.5
    piston = next(h for h in tk.hooks if isinstance(h, Piston))
    k = 2 * math.pi / wave.length
    assert piston.amplitude[0] * np.exp(-1j * k * body.center_of_gravity[0]) == pytest.approx(wave.amplitude)
    assert [(p.axis, p.position) for p in tk.symmetry] == [(1, 0.0), (1, pytest.approx(2.6))]
    zones = [h for h in tk.hooks if isinstance(h, DampingZone)]
    assert sorted(z.factor for z in zones) == [(0.0, 1.0, 0.0), (1.0, 0.0, 1.0)]
    pts = tk.case.groups["body"][0]
    assert np.all(pts[:, 1] >= 0) and abs(pts[:, 0].mean() - body.center_of_gravity[0]) < 0.2
    assert np.all(tk.case.fluid[0][0][:, 0] > 0)  # no water behind the paddle
