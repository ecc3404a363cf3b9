"""Malformed scene files and meshes: each gives its own one-line error, exit code 2."""

import subprocess
import sys

import numpy as np
import pytest

from wectool import wavebot
from wectool.cli import main
from wectool.meshfiles import write_gdf, write_mesh

GOOD = """
[scene]
test = "forced_radiation"
method = "frequency"
[device]
preset = "wavebot"
[force]
signal = "monochromatic"
amplitude = 800.0
frequency = 0.6
[tank]
depth = 1.5
"""

# (name, scene text, expected fragment of the one-line error)
BAD_SCENES = [
    ("not_toml", "[scene\ntest = 1", "is not valid TOML"),
    ("unknown_section", GOOD + "[wavemaker]\nx = 1\n", "[wavemaker]: unknown section"),
    ("unknown_key", GOOD.replace("amplitude = 800.0", "amplitude = 800.0\namplitud = 1"), "force.amplitud: unknown key"),
    ("bad_test", GOOD.replace('"forced_radiation"', '"radiation"'), "scene.test: 'radiation' is not allowed"),
    ("bad_method", GOOD.replace('"frequency"', '"cfd"'), "scene.method: 'cfd' is not allowed"),
    ("missing_test", GOOD.replace('test = "forced_radiation"\n', ""), "scene.test: is required"),
    ("negative_depth", GOOD.replace("depth = 1.5", "depth = -1.0"), "tank.depth: -1 is out of range"),
    ("depth_word", GOOD.replace("depth = 1.5", 'depth = "shallow"'), "tank.depth: 'shallow' is not allowed"),
    ("depth_below_draft", GOOD.replace("depth = 1.5", "depth = 0.4"), "tank.depth: 0.4 m must exceed the hull draft"),
    ("string_amplitude", GOOD.replace("amplitude = 800.0", 'amplitude = "800"'), "force.amplitude: expected a number"),
    ("zero_frequency", GOOD.replace("frequency = 0.6", "frequency = 0.0"), "force.frequency: 0 is out of range"),
    ("missing_force", GOOD.split("[force]")[0] + "[tank]\ndepth = 1.5\n", "force: a forced_radiation test needs"),
    ("bad_signal", GOOD.replace('"monochromatic"', '"chirp"'), "force.signal: 'chirp' is not allowed"),
    ("multisine_band", GOOD.replace('signal = "monochromatic"\namplitude = 800.0\nfrequency = 0.6',
                                    'signal = "multisine"\nf_min = 1.0\nf_max = 0.5\nperiod = 100.0\nrms = 100.0'), "force.f_max: 0.5 Hz must exceed"),
    ("negative_mass", GOOD.replace('preset = "wavebot"', 'preset = "wavebot"\nmass = -5.0'), "device.mass: -5 is out of range"),
    ("bad_preset", GOOD.replace('"wavebot"', '"rm3"'), "device.preset: 'rm3' is not allowed"),
    ("two_hulls", GOOD.replace('preset = "wavebot"', 'preset = "wavebot"\nmesh = "x.stl"'), "device: give exactly one of preset"),
    ("bad_dof", GOOD.replace('preset = "wavebot"', 'preset = "wavebot"\ndofs = ["bob"]'), "device.dofs: ['bob'] is not allowed"),
    ("profile_not_closed", GOOD.replace('preset = "wavebot"', 'profile = [[0.5, 0.1], [0.5, -0.3], [0.0, -0.3]]\nmass = 100.0'), "must start and end on the axis"),
    ("profile_inverted", GOOD.replace('preset = "wavebot"', 'profile = [[0.0, -0.3], [0.5, -0.3], [0.5, 0.1], [0.0, 0.1]]\nmass = 100.0'), "encloses no volume"),
    ("profile_no_mass", GOOD.replace('preset = "wavebot"', 'profile = [[0.0, 0.1], [0.5, 0.1], [0.5, -0.3], [0.0, -0.3]]'), "device.mass: is required"),
    ("breaking_wave", GOOD.replace("forced_radiation", "fixed_body_waves").split("[force]")[0]
     + '[waves]\ntype = "regular"\nheight = 0.8\nperiod = 1.2\n[tank]\ndepth = 2.0\n', "waves.height: H/L"),
    ("waves_in_radiation", GOOD + '[waves]\ntype = "regular"\nheight = 0.1\nperiod = 1.5\n', "waves: a forced_radiation test is run in calm water"),
    ("fixed_with_pto", GOOD.replace("forced_radiation", "fixed_body_waves").split("[force]")[0]
     + '[waves]\ntype = "regular"\nheight = 0.09\nperiod = 1.54\n[pto]\nk_pto = 1.0\nb_pto = 1.0\n[tank]\ndepth = 2.0\n', "pto: a fixed body has no PTO"),
    ("pto_missing_gain", GOOD + "[pto]\nk_pto = 3527.0\n", "pto.b_pto: is required"),
    ("bem_freq_order", GOOD + "[bem]\nf_min = 1.0\nf_max = 0.5\n", "bem.f_max: 0.5 Hz must exceed"),
    ("bem_n_freq_float", GOOD + "[bem]\nn_freq = 10.5\n", "bem.n_freq: expected an integer"),
    ("run_dt_too_long", GOOD + "[run]\nduration = 1.0\ndt = 2.0\n", "run.dt: 2 is out of range"),
    ("free_decay_no_offset", GOOD.replace("forced_radiation", "free_decay").split("[force]")[0], "run.initial_heave: a free_decay test needs"),
    ("lid_not_bool", GOOD + "[bem]\nlid = 1\n", "bem.lid: expected true or false"),
    ("missing_mesh_file", GOOD.replace('preset = "wavebot"', 'mesh = "nothere.stl"\nmass = 10.0'), "nothere.stl: mesh file not found"),
    ("missing_force_file", GOOD.replace('signal = "monochromatic"\namplitude = 800.0\nfrequency = 0.6', 'signal = "file"\nfile = "none.csv"'), "force.file: "),
]


def _run(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    return code, err


@pytest.mark.parametrize("name,text,expected", BAD_SCENES, ids=[b[0] for b in BAD_SCENES])
def test_bad_scene_gives_one_line_error(tmp_path, capsys, name, text, expected):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    code, err = _run(capsys, ["info", str(path)])
    assert code == 2
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert expected in err[0], err[0]
    assert str(path) in err[0]


def _mesh_cases(tmp_path):
    good = wavebot().hull.to_triangles(n_theta=32, max_edge=0.1)
    v, f = good.vertices, good.faces
    cases = {}
    cases["inverted.obj"] = (v, f[:, ::-1], "inward-pointing normals")
    cases["holed.obj"] = (v, f[5:], "is not watertight")
    cases["nonmanifold.obj"] = (v, np.concatenate([f, f[:1]]), "non-manifold")
    above = v.copy()
    above[:, 2] += 5.0
    cases["dry.obj"] = (above, f, "no submerged part")
    flipped_one = f.copy()
    flipped_one[0] = flipped_one[0, ::-1]
    cases["mixed_winding.obj"] = (v, flipped_one, "inconsistent face orientation")
    written = {}
    for name, (vv, ff, msg) in cases.items():
        path = tmp_path / name
        with open(path, "w") as fh:
            fh.writelines(f"v {a} {b} {c}\n" for a, b, c in vv)
            fh.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in ff)
        written[name] = msg
    (tmp_path / "short.gdf").write_text("hdr\n1 9.81\n0 0\n")
    written["short.gdf"] = "shorter than its 4 header lines"
    write_gdf(tmp_path / "truncated.gdf", v, f)
    lines = (tmp_path / "truncated.gdf").read_text().splitlines()
    (tmp_path / "truncated.gdf").write_text("\n".join(lines[:40]))
    written["truncated.gdf"] = "GDF declares"
    (tmp_path / "garbage.stl").write_text("this is not an stl file\n")
    written["garbage.stl"] = "garbage.stl"
    return written


def test_bad_meshes_give_one_line_errors(tmp_path, capsys):
    cases = _mesh_cases(tmp_path)
    assert len(cases) >= 8
    for name, msg in cases.items():
        scene = tmp_path / f"scene_{name}.toml"
        scene.write_text(GOOD.replace('preset = "wavebot"', f'mesh = "{name}"\nmass = 800.0'))
        code, err = _run(capsys, ["info", str(scene)])
        assert code == 2, name
        assert len(err) == 1 and msg in err[0], (name, err)
        assert name in err[0]


def test_good_mesh_scene_prints_table(tmp_path, capsys):
    write_mesh(tmp_path / "wb.stl", wavebot().hull.to_triangles(n_theta=128, max_edge=0.02))
    scene = tmp_path / "s.toml"
    scene.write_text(GOOD.replace('preset = "wavebot"', 'mesh = "wb.stl"\nmass = 858.0'))
    assert main(["info", str(scene)]) == 0
    out = capsys.readouterr().out
    assert "displaced volume    0.855" in out and "heave stiffness" in out


def test_console_script_exit_code_and_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_SCENES[6][1])
    proc = subprocess.run([sys.executable, "-m", "wectool.cli", "info", str(path)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
    proc = subprocess.run([sys.executable, "-m", "wectool.cli", "frobnicate"], capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "wectool.cli", "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and "wectool 0.1.0" in proc.stdout


@pytest.mark.parametrize("example", ["case130_radiation", "case063_multisine", "case004_fixed", "case149_closed_loop", "free_decay"])
def test_examples_load(example, capsys):
    from pathlib import Path

    path = Path(__file__).parents[1] / "examples" / f"{example}.toml"
    assert main(["info", str(path)]) == 0
