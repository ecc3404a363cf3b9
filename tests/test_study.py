"""The design study: its options are validated; its report agrees with direct computations
and the published figures (without SPH; the full run with SPH is slow)."""

import re
from pathlib import Path

import h5py
import numpy as np
import pytest

from wectool.domain.errors import SceneError
from wectool.domain.waves import group_velocity, jonswap, wavenumber
from wectool.runners.study import run_study, study_options
from wectool.scene import scene_from_dict
from wectool.validation import references

EXAMPLES = Path(__file__).parents[1] / "examples"


def _scene(study):
    import tomllib

    raw = tomllib.loads((EXAMPLES / "wavebot.toml").read_text())
    raw["study"] = study
    return scene_from_dict(raw, base=EXAMPLES, path=EXAMPLES / "wavebot.toml")


@pytest.mark.parametrize("study,message", [
    ({"sph_dp": 0.0001}, "study.sph_dp"),
    ({"gains": [1, 5]}, "study.gains"),
    ({"sweep": {}}, "study.sweep"),
    ({"colour": "red"}, "study.colour: unknown key"),
])
def test_bad_study_options(study, message):
    with pytest.raises(SceneError, match=message):
        study_options(_scene(study))


def test_default_options_resolve_the_radiation_scene():
    opts = study_options(_scene({}))
    assert opts.radiation == EXAMPLES / "case130_radiation.toml" and opts.radiation.is_file()


def _study_scene(folder):
    """The example study with a coarse BEM, a two-design sweep and a serial executor."""
    text = (EXAMPLES / "wavebot.toml").read_text().split("[study]")[0]
    text = text.replace("n_freq = 51", "n_freq = 21").replace("panel_size = 0.06", "panel_size = 0.1")
    text += (f'[study]\nradiation = "{EXAMPLES / "case130_radiation.toml"}"\ngains = [81, 81]\n'
             'sweep = { radius = [0.8, 0.88], wall_draft = [0.16] }\nsweep_n_freq = 8\nsweep_panel_size = 0.2\n'
             'executor = "serial"\nbem_panel_sizes = [0.2]\n')
    path = folder / "study.toml"
    path.write_text(text)
    return path


def _png(path) -> bool:
    import matplotlib.image

    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and np.std(matplotlib.image.imread(path)[..., :3]) > 0.02


def _check_report(report):
    """The report's figures against direct computations and published figures: the
    resonance at the study's reading, the best BEM gains' power at the regular-wave bound
    J/k of a heaving body of revolution (Haskind), the published gains' heave 20-50 % above
    the measured one (no viscous loss), the sweep's hulls (volume, stiffness) from their
    profile and their sea-state power under the sum of J/k over the JONSWAP components."""
    out, text = report.parent, report.read_text()
    paper = references.wavebot_study()
    f_res = float(re.search(r"resonance \(Im Zi = 0\) at ([0-9.]+) Hz", text).group(1))
    assert f_res == pytest.approx(paper["radiation_multisine_case063_mask2b"]["resonance_hz_all_methods"], abs=0.03)
    line = re.search(r"BEM: best k = (\S+) N/m, b = (\S+) N s/m, P = (\S+) W; published gains give "
                     r"\|z\| = (\S+) m", text)
    p_best, z_pub = float(line.group(3)), float(line.group(4))
    h, t, depth = 0.11, 1.58, 2.0
    w = 2 * np.pi / t
    rho_g = 1000.0 * 9.81
    j_over_k = rho_g * group_velocity(w, depth) * (h / 2) ** 2 / (2 * wavenumber(w, depth))
    assert 0.95 * j_over_k < p_best < 1.03 * j_over_k
    assert 1.2 < z_pub / paper["dynamic_case149_mask3"]["heave_amplitude_m"] < 1.5
    with h5py.File(out / "sweep.h5", "r") as f:
        p = {k: f["params"][k][()] for k in f["params"]}
        r = {k: f["results"][k][()] for k in ("volume", "stiffness", "best_power")}
    cone = np.pi * p["cone_depth"] / 3 * (p["radius"] ** 2 + p["radius"] * p["bottom_radius"] + p["bottom_radius"] ** 2)
    np.testing.assert_allclose(r["volume"], np.pi * p["radius"] ** 2 * p["wall_draft"] + cone, rtol=1e-3)
    np.testing.assert_allclose(r["stiffness"], rho_g * np.pi * p["radius"] ** 2, rtol=1e-9)
    om = np.linspace(0.01, 20.0, 20000)
    bound = np.sum(rho_g * group_velocity(om, depth) * jonswap(om, h, t) / wavenumber(om, depth)) * (om[1] - om[0])
    assert np.all((r["best_power"] > 0) & (r["best_power"] < bound))
    for name in re.findall(r"!\[[^]]*\]\(([^)]+)\)", text):
        assert _png(out / name), name


def test_study_report_without_sph(tmp_path, monkeypatch):
    monkeypatch.setenv("WECTOOL_CACHE", str(tmp_path / "cache"))
    report = run_study(_study_scene(tmp_path), out=tmp_path / "out", sph=False)
    _check_report(report)
    assert re.findall(r"!\[[^]]*\]\(([^)]+)\)", report.read_text()) == [
        "impedance.png", "gains_BEM.png", "sweep.png", "speed_accuracy.png"]


@pytest.mark.slow
def test_full_study_report(tmp_path):
    """The README's main job: the report's figures as without SPH, the figures of both
    models, and an SPH correction that raises Re(Zi) (potential flow is too low in Re Zi)."""
    report = run_study(EXAMPLES / "wavebot.toml", out=tmp_path)
    _check_report(report)
    text = report.read_text()
    for png in ("impedance.png", "gains_BEM.png", "gains_corrected.png", "sweep.png", "speed_accuracy.png"):
        assert png in text
    from wectool.hybrid.correction import ViscousCorrection

    assert ViscousCorrection.load(tmp_path / "correction.h5").b_f(1.0) > 0
