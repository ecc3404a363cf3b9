"""Malformed scene files and meshes: each gives its own one-line error, exit code 2."""

import math
import re
import subprocess
import sys

import numpy as np
import pytest

from wectool import wavebot
from wectool.cli import main
from wectool.domain.meshfiles import write_gdf, write_mesh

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
    tmp_path.mkdir(parents=True, exist_ok=True)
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
    cases["overlapping.obj"] = (np.concatenate([v, v + [0.3, 0.0, 0.0]]), np.concatenate([f, f + len(v)]),
                                "is self-intersecting")
    dented = v.copy()
    tip = np.argmax(dented[:, 0])
    dented[tip, 0] = -1.5 * dented[:, 0].max()  # one vertex pushed out through the far side
    cases["pushed_through.obj"] = (dented, f, "is self-intersecting")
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
    for name, msg in cases.items():
        scene = tmp_path / f"scene_{name}.toml"
        scene.write_text(GOOD.replace('preset = "wavebot"', f'mesh = "{name}"\nmass = 800.0'))
        code, err = _run(capsys, ["info", str(scene)])
        assert code == 2, name
        assert len(err) == 1 and msg in err[0], (name, err)
        assert name in err[0]


def test_good_mesh_scene_prints_table(tmp_path, capsys):
    """A 128-sided WaveBot mesh: every cross-section is the inscribed polygon, so volume and
    waterplane area are the exact ones times sin(2 pi/n)/(2 pi/n); K = rho g A_wp and the
    equilibrium is rho g V - M g."""
    n = 128
    write_mesh(tmp_path / "wb.stl", wavebot().hull.to_triangles(n_theta=n, max_edge=0.02))
    scene = tmp_path / "s.toml"
    scene.write_text(GOOD.replace('preset = "wavebot"', 'mesh = "wb.stl"\nmass = 858.0'))
    assert main(["info", str(scene)]) == 0
    out = capsys.readouterr().out

    def value(label):
        return float(re.search(rf"^{label}\s+(-?[0-9.]+)", out, re.MULTILINE).group(1))

    polygon = math.sin(2 * math.pi / n) / (2 * math.pi / n)
    volume = math.pi * 0.88**2 * 0.16 + math.pi * 0.37 / 3 * (0.88**2 + 0.88 * 0.35 + 0.35**2)
    assert value("displaced volume") == pytest.approx(volume * polygon, rel=1e-5)
    assert value("waterplane area") == pytest.approx(math.pi * 0.88**2 * polygon, rel=1e-5)
    assert value("heave stiffness") == pytest.approx(1000 * 9.81 * math.pi * 0.88**2 * polygon, rel=1e-5)
    assert value("equilibrium         buoyancy - weight =") == pytest.approx(9.81 * (1000 * volume * polygon - 858.0), abs=0.1)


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


# --- command-line arguments and run-time input checks ------------------------------------

WAVES = GOOD.replace("forced_radiation", "moving_body_waves").split("[force]")[0] + \
    '[pto]\nk_pto = 3527.0\nb_pto = -1754.0\n[waves]\ntype = "regular"\nheight = 0.09\nperiod = 1.54\n[tank]\ndepth = 2.0\n'
SPH = GOOD.replace('method = "frequency"', 'method = "sph"')


def _fake_checkpoint(path, fingerprint="0" * 16):
    import h5py

    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as f:
        f.attrs.update({"format": "wectool-sph-checkpoint", "t": 0.1})
        f.create_group("extra").attrs["scene"] = fingerprint


def _bad_args(tmp_path):
    """(name, argv, expected fragment of the last line on stderr); files made here."""
    from conftest import analytic_hydro

    def scene(name, text):
        path = tmp_path / f"{name}.toml"
        path.write_text(text)
        return str(path)

    good, waves, sph = scene("good", GOOD), scene("waves", WAVES), scene("tiny", SPH)
    hydro = tmp_path / "hydro.h5"
    analytic_hydro(wavebot()).save(hydro)  # band 0.05-4 Hz
    (tmp_path / "garbage.h5").write_text("not hdf5\n")
    (tmp_path / "afile").write_text("x")
    (tmp_path / "o_done").mkdir()
    (tmp_path / "o_done" / "good_frequency.h5").write_text("an earlier run")
    (tmp_path / "o_done" / "waves_gains.png").write_text("an earlier gain study")
    (tmp_path / "o_done" / "good_hydro.h5").write_text("earlier coefficients")
    (tmp_path / "o_corrupt").mkdir()
    (tmp_path / "o_corrupt" / "tiny_sph.checkpoint.h5").write_text("half written")
    _fake_checkpoint(tmp_path / "o_foreign" / "tiny_sph.checkpoint.h5")
    _fake_checkpoint(tmp_path / "o_left" / "tiny_sph.checkpoint.h5")
    (tmp_path / "o_early").mkdir()
    (tmp_path / "o_early" / "tiny_sph.partial.h5").write_text("rows before the first checkpoint")
    h, o = ["--hydro", str(hydro)], ["--out", str(tmp_path / "o")]
    return [
        ("no_command", [], "the following arguments are required: COMMAND"),
        ("unknown_command", ["frobnicate"], "invalid choice: 'frobnicate'"),
        ("unknown_flag", ["run", good, "--frobnicate"], "unrecognized arguments: --frobnicate"),
        ("bad_method_flag", ["run", good, "--method", "cfd"], "argument --method: invalid choice: 'cfd'"),
        ("missing_scene_file", ["run", str(tmp_path / "none.toml")], "none.toml: scene file not found"),
        ("scene_is_folder", ["info", str(tmp_path)], "scene file not found"),
        ("nk_not_integer", ["gains", waves, "--nk", "many"], "argument --nk: invalid int value: 'many'"),
        ("range_one_value", ["gains", waves, "--k-range", "5"], "argument --k-range: expected 2 arguments"),
        ("gains_one_point", ["gains", waves, "--nk", "1", *h, *o], "--nk: 1; a gain grid needs at least 2 points"),
        ("gains_negative_points", ["gains", waves, "--nb", "-3", *h, *o], "--nb: -3; a gain grid needs at least 2"),
        ("gains_range_reversed", ["gains", waves, "--k-range", "5", "1", *h, *o], "--k-range: 5 1; expected finite MIN < MAX"),
        ("gains_range_nan", ["gains", waves, "--b-range", "0", "nan", *h, *o], "--b-range: 0 nan; expected finite MIN < MAX"),
        ("hydro_missing", ["run", good, "--hydro", str(tmp_path / "none.h5"), *o], "none.h5: hydro file not found"),
        ("hydro_not_hdf5", ["run", good, "--hydro", str(tmp_path / "garbage.h5"), *o], "garbage.h5: cannot be read as HDF5"),
        ("out_is_a_file", ["run", good, "--out", str(tmp_path / "afile")], "--out: "),
        ("existing_output", ["run", good, *h, "--out", str(tmp_path / "o_done")],
         "good_frequency.h5: already exists; pass --overwrite to replace it"),
        ("existing_gain_study", ["gains", waves, *h, "--out", str(tmp_path / "o_done")],
         "waves_gains.png: already exists; pass --overwrite to replace it"),
        ("existing_bem_output", ["bem", good, "--out", str(tmp_path / "o_done")],
         "good_hydro.h5: already exists; pass --overwrite to replace it"),
        ("resume_non_sph", ["run", good, "--resume", *h, *o], "--resume: only SPH runs keep checkpoints"),
        ("resume_without_checkpoint", ["run", sph, "--resume", *h, *o], "no checkpoint"),
        ("resume_corrupt_checkpoint", ["run", sph, "--resume", *h, "--out", str(tmp_path / "o_corrupt")], "cannot be read"),
        ("resume_foreign_checkpoint", ["run", sph, "--resume", *h, "--out", str(tmp_path / "o_foreign")],
         "was written for another version of the scene"),
        ("leftover_checkpoint", ["run", sph, *h, "--out", str(tmp_path / "o_left")],
         "an interrupted run left this file; continue it with --resume, or start over with --overwrite"),
        ("partial_without_checkpoint", ["run", sph, *h, "--out", str(tmp_path / "o_early")],
         "a run stopped before its first checkpoint left this file; start over with --overwrite"),
        ("resume_before_first_checkpoint", ["run", sph, "--resume", *h, "--out", str(tmp_path / "o_early")],
         "the run was stopped before its first one; start over with --overwrite"),
        ("force_outside_band", ["run", scene("f6", GOOD.replace("frequency = 0.6", "frequency = 6.0")), *h, *o],
         "leave the hydro data range"),
        ("cummins_dt_too_coarse", ["run", scene("dt", GOOD + "[run]\nduration = 20.0\ndt = 0.5\n"), "--method", "cummins", *h, *o],
         "run.dt: 0.5 s gives 3.3 steps per period of the 0.6 Hz forcing"),
        ("sph_dp_float", ["run", scene("dpf", SPH + "[sph]\ndp = 0.45\n"), *h, *o], "sph.dp: 0.45 m does not resolve the float"),
        ("sph_dp_wavelength", ["run", scene("dpl", WAVES.replace('"frequency"', '"sph"').replace("period = 1.54", "period = 0.8")
                                           + "[sph]\ndp = 0.2\n"), *h, *o], "particles per wavelength"),
        ("sph_allow_large_word", ["run", scene("al", SPH + '[sph]\nallow_large = "yes"\n'), *h, *o], "expected true or false"),
        ("sph_checkpoint_every", ["run", scene("ce", SPH + "[sph]\ncheckpoint_every = -1.0\n"), *h, *o],
         "sph.checkpoint_every: -1 is out of range"),
    ]


def test_bad_arguments_give_one_clear_error_and_no_output(tmp_path, capsys):
    cases = _bad_args(tmp_path)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    for name, argv, expected in cases:
        code, err = _run(capsys, argv)
        assert code == 2, (name, err)
        assert err and not any("Traceback" in line for line in err), (name, err)
        assert expected in err[-1], (name, err)
        assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before, name  # nothing written


def test_overwrite_replaces_and_atomic_outputs(tmp_path, capsys, analytic_wavebot_hydro):
    scene = tmp_path / "good.toml"
    scene.write_text(GOOD)
    hydro = tmp_path / "hydro.h5"
    analytic_wavebot_hydro.save(hydro)
    argv = ["run", str(scene), "--hydro", str(hydro), "--out", str(tmp_path / "o")]
    assert main(argv) == 0
    first = (tmp_path / "o" / "good_frequency.h5").stat().st_mtime_ns
    assert main(argv) == 2 and "already exists" in capsys.readouterr().err
    assert main(argv + ["--overwrite"]) == 0
    assert (tmp_path / "o" / "good_frequency.h5").stat().st_mtime_ns != first
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["good_frequency.h5", "good_frequency.png"]


def test_mesh_scene_bem_from_the_command_line(tmp_path):
    """A mesh hull's BEM runs from the scene (its panels are its triangles; [bem] panel_size
    is for axisymmetric hulls and is refused on a mesh): the 48-sided WaveBot mesh's heave
    added mass and damping within 5 % of the axisymmetric hull's at 0.6 Hz."""
    from wectool.bem import solve
    from wectool.domain.hydro import HydroData

    write_mesh(tmp_path / "wb.stl", wavebot().hull.to_triangles(n_theta=48, max_edge=0.12))
    scene = tmp_path / "s.toml"
    text = GOOD.replace('preset = "wavebot"', 'mesh = "wb.stl"\nmass = 858.0') + "\n[bem]\nf_min = 0.6\nf_max = 0.6\nn_freq = 1\n"
    scene.write_text(text)
    assert main(["bem", str(scene), "--out", str(tmp_path / "hydro.h5"), "--quiet"]) == 0
    mesh = HydroData.load(tmp_path / "hydro.h5")
    axi = solve(wavebot(), mesh.omega, depth=1.5, panel_size=0.05)
    for name in ("added_mass", "radiation_damping"):
        assert getattr(mesh, name)[0, 0, 0] == pytest.approx(getattr(axi, name)[0, 0, 0], rel=0.05), name
    scene.write_text(text.replace("n_freq = 1\n", "n_freq = 1\npanel_size = 0.1\n"))
    assert main(["info", str(scene)]) == 2


def test_run_method_choices_are_the_runners():
    """`wectool run --method` offers exactly the methods wectool.runners.METHODS can run (the
    parser names them without importing the models)."""
    from wectool.cli import build_parser
    from wectool.runners import METHODS

    run = next(a for a in build_parser()._subparsers._group_actions[0].choices["run"]._actions
               if "--method" in a.option_strings)
    assert sorted(run.choices) == sorted(METHODS)
