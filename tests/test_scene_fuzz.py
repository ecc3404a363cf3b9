"""Fuzzing the scene loader: any input gives a Scene within its documented limits or a
SceneError naming the field, never a crash."""

import dataclasses
import math
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wectool.domain.errors import SceneError
from wectool.scene import METHODS, SECTIONS, TESTS, load_scene, scene_from_dict

KEYS = {
    "scene": ["name", "test", "method", "description"],
    "device": ["preset", "freeboard", "profile", "mesh", "mass", "dofs", "center_of_gravity", "inertia", "name"],
    "pto": ["law", "k_pto", "b_pto", "max_force"],
    "force": ["signal", "amplitude", "frequency", "phase", "f_min", "f_max", "period", "rms", "seed", "slope",
              "file", "ramp_time", "max_force"],
    "waves": ["type", "height", "period", "phase", "hs", "tp", "gamma", "seed", "spectrum"],
    "tank": ["depth"],
    "bem": ["f_min", "f_max", "n_freq", "panel_size", "lid"],
    "run": ["duration", "dt", "ramp_time", "initial_heave", "output"],
}
WORDS = ["wavebot", "pi", "monochromatic", "multisine", "file", "regular", "irregular", "jonswap", "pm", "inf",
         "forced_radiation", "free_decay", "fixed_body_waves", "moving_body_waves", "bem", "frequency",
         "cummins", "sph", "heave", "surge", "", "x.stl"]

scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-2.0, max_value=5.0),
    st.integers(min_value=-10**12, max_value=10**12),
    st.booleans(),
    st.sampled_from(WORDS),
    st.text(max_size=8),
)
values = st.one_of(scalars, st.lists(scalars, max_size=4),
                   st.lists(st.lists(st.floats(-1, 1), min_size=2, max_size=2), max_size=6))


@st.composite
def scene_dicts(draw):
    out = {}
    for section in draw(st.lists(st.sampled_from(list(SECTIONS) + ["bogus"]), unique=True, max_size=9)):
        keys = KEYS.get(section, ["x"]) + ["bogus_key"]
        table = {k: draw(values) for k in draw(st.lists(st.sampled_from(keys), unique=True, max_size=6))}
        out[section] = draw(st.one_of(st.just(table), st.just(table), st.just(table), values))
    return out


EDGES = [math.nan, math.inf, -math.inf, 0.0, -1.0, 1e-3, 1e30, 10**30]
BASE = {"scene": {"name": "f", "test": "forced_radiation", "method": "frequency"}, "device": {"preset": "wavebot"},
        "force": {"signal": "monochromatic", "amplitude": 800.0, "frequency": 0.6}, "tank": {"depth": 2.0},
        "bem": {"f_min": 0.2, "f_max": 1.2, "n_freq": 11}, "run": {"duration": 10.0, "dt": 0.01}}

BASE_FIELDS = [(section, key) for section, table in BASE.items() for key in table]
ALL_FIELDS = [(section, key) for section, keys in KEYS.items() for key in keys]


@st.composite
def mutated_scenes(draw):
    """A valid scene with one to three of its fields replaced by fuzz values."""
    out = {section: dict(table) for section, table in BASE.items()}
    for _ in range(draw(st.integers(1, 3))):
        section, key = draw(st.one_of(st.sampled_from(BASE_FIELDS), st.sampled_from(ALL_FIELDS)))
        out.setdefault(section, {})[key] = draw(st.one_of(st.sampled_from(EDGES), values))
    return out


def _accepted(scene):
    """An accepted scene holds no non-finite or out-of-range number."""
    assert scene.test in TESTS and scene.method in METHODS
    for part in (scene.run, scene.bem, scene.pto, scene.force, scene.waves):
        if dataclasses.is_dataclass(part):
            for f in dataclasses.fields(part):
                v = getattr(part, f.name)
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    assert math.isfinite(v), (type(part).__name__, f.name, v)
    assert 0 < scene.run.dt <= scene.run.duration and scene.depth > 0
    assert 0 < scene.bem.f_min <= scene.bem.f_max and scene.bem.n_freq >= 1 and scene.bem.panel_size > 0
    assert math.isfinite(scene.device.mass) and scene.device.mass > 0


def _check(raw, tmp_path):
    try:
        scene = scene_from_dict(raw, base=tmp_path)
    except SceneError as e:
        assert e.field, e
        return
    _accepted(scene)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(scene_dicts())
def test_scene_dicts_never_crash(tmp_path, raw):
    _check(raw, tmp_path)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutated_scenes())
def test_mutated_scenes_never_crash(tmp_path, raw):
    _check(raw, tmp_path)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=300))
def test_scene_bytes_never_crash(tmp_path, data):
    path = tmp_path / "s.toml"
    path.write_bytes(data)
    try:
        scene = load_scene(path)
    except SceneError as e:
        assert e.field, e
        return
    _accepted(scene)


@pytest.mark.slow
def test_fuzz_scene_loader_two_minutes(tmp_path):
    """Repeated hypothesis runs of the scene-dict fuzz until 120 s have passed."""
    start = time.monotonic()

    @settings(max_examples=500, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(st.one_of(scene_dicts(), mutated_scenes()))
    def run(raw):
        _check(raw, tmp_path)

    while time.monotonic() - start < 120.0:
        run()
