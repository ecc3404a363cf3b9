"""The design study: its options are validated; the full run (slow) writes a real report."""

from pathlib import Path

import pytest

from wectool.errors import SceneError
from wectool.scene import scene_from_dict
from wectool.study import run_study, study_options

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


@pytest.mark.slow
def test_full_study_report(tmp_path):
    """The README's main job: report and figures exist; the SPH correction raises Re(Zi),
    the sign the study reports (potential flow too low in Re Zi)."""
    report = run_study(EXAMPLES / "wavebot.toml", out=tmp_path)
    text = report.read_text()
    for png in ("impedance.png", "gains_BEM.png", "gains_corrected.png", "sweep.png", "speed_accuracy.png"):
        assert (tmp_path / png).stat().st_size > 10_000, png
        assert png in text
    from wectool.correction import ViscousCorrection

    assert ViscousCorrection.load(tmp_path / "correction.h5").b_f(1.0) > 0
