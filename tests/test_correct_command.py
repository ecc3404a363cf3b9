"""`wectool correct SCENE`: SPH cases from the [correction] table, cached runs reused, the fit written."""

from __future__ import annotations

import json

import pytest

import wectool
from wectool import cli
from wectool.hybrid.correction import ViscousCorrection
from wectool.scene import scene_from_dict


def _raw(**correction):
    # tiny SPH setting: dp 0.22 m (0.88/4, the waterline on a cell face: an r-z run keeps it),
    # one period of a 2 Hz force (the pipeline, not the physics)
    return {"scene": {"name": "tiny", "test": "forced_radiation", "method": "sph"},
            "device": {"preset": "wavebot"},
            "force": {"signal": "monochromatic", "amplitude": 800.0, "frequency": 2.0},
            "tank": {"depth": 1.5},
            "bem": {"f_min": 0.2, "f_max": 2.0, "n_freq": 10, "panel_size": 0.15},
            "run": {"duration": 26.0, "dt": 0.005},
            "sph": {"dp": 0.22, "duration": 0.5, "every": 0.01, "threads": 1},
            "correction": {"amplitudes": [400.0, 800.0], **correction}}


def _write(tmp_path, raw):
    lines = []
    for table, values in raw.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in values.items()]
    path = tmp_path / "scene.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_correct_runs_the_cases_then_reuses_the_cache(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("WECTOOL_CACHE", str(tmp_path / "cache"))
    scene = _write(tmp_path, _raw())
    out = tmp_path / "out"
    assert cli.main(["correct", str(scene), "--out", str(out), "--quiet"]) == 0
    first = capsys.readouterr().out
    assert first.count("ran and cached") == 2 and "[2/2] tiny_800N_2Hz" in first
    corr = ViscousCorrection.load(out / "correction.h5")
    assert [r["dp"] for r in corr.provenance["runs"]] == [0.22, 0.22]
    assert len(corr.observations["residual"]) == 2
    # the correction's SPH runs become points of the validity map
    assert cli.main(["validity", str(scene), "--correction", str(out / "correction.h5"), "--out", str(out),
                     "--amplitudes", "100", "800", "2", "--frequencies", "1.5", "2.0", "2"]) == 0
    assert "2 SPH points" in capsys.readouterr().out
    import h5py

    with h5py.File(out / "tiny_validity.h5", "r") as f:
        assert sorted(f["sph"][:, 0]) == [400.0, 800.0] and f.attrs["dp"] == 0.22

    import wectool.tanks.run as tank_run

    def no_sph(*args, **kwargs):
        raise AssertionError("an identical scene must come from the cache")

    monkeypatch.setattr(tank_run, "run_tank", no_sph)
    assert cli.main(["correct", str(scene), "--out", str(out), "--quiet"]) == 0
    second = capsys.readouterr().out
    assert second.count("reused cached run") == 2
    again = ViscousCorrection.load(out / "correction.h5")
    assert again.cd == corr.cd and list(again.b_f_coeffs) == list(corr.b_f_coeffs)


def test_the_cache_key_follows_what_changes_the_run():
    from wectool.cache import sph_key
    from wectool.runners.correct import correction_scenes

    a, b = correction_scenes(scene_from_dict(_raw()))
    assert sph_key(a) != sph_key(b)  # other amplitude
    moved = _raw()
    moved["run"]["output"] = "elsewhere"
    moved["correction"]["degree"] = 1
    assert sph_key(correction_scenes(scene_from_dict(moved))[0]) == sph_key(a)  # output and fit options: same run
    finer = _raw()
    finer["sph"]["dp"] = 0.2
    assert sph_key(correction_scenes(scene_from_dict(finer))[0]) != sph_key(a)


@pytest.mark.parametrize("change, field", [({"amplitudes": []}, "correction.amplitudes"),
                                           ({"frequencies": [3.0]}, "correction.frequencies"),
                                           ({"rms": [100.0]}, "correction.rms"),
                                           ({"colour": 1}, "correction.colour")])
def test_bad_correction_tables_name_the_field(change, field):
    from wectool.runners.correct import correction_scenes

    with pytest.raises(wectool.SceneError) as exc:
        correction_scenes(scene_from_dict(_raw(**change)))
    assert exc.value.field == field


def test_a_multisine_scene_runs_each_rms():
    from pathlib import Path

    from wectool.runners.correct import correction_scenes

    path = Path(__file__).resolve().parents[1] / "examples" / "case063_multisine.toml"
    import tomllib

    raw = tomllib.loads(path.read_text())
    raw["correction"] = {"rms": [150.0, 300.0]}
    scenes = correction_scenes(scene_from_dict(raw, base=path.parent, path=path))
    assert [s.force.rms for s in scenes] == [150.0, 300.0] and scenes[0].name == "Case063_150Nrms"
