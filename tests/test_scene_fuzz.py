"""Fuzzing the scene loader: any input gives a Scene or a SceneError, never a crash."""

import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wectool.errors import SceneError
from wectool.scene import SECTIONS, load_scene, scene_from_dict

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


def _check(raw, tmp_path):
    try:
        scene_from_dict(raw, base=tmp_path)
    except SceneError:
        pass


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(scene_dicts())
def test_scene_dicts_never_crash(tmp_path, raw):
    _check(raw, tmp_path)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=300))
def test_scene_bytes_never_crash(tmp_path, data):
    path = tmp_path / "s.toml"
    path.write_bytes(data)
    try:
        load_scene(path)
    except SceneError:
        pass


@pytest.mark.slow
def test_fuzz_scene_loader_two_minutes(tmp_path):
    """The issue's 2-minute fuzz: repeated hypothesis runs until 120 s have passed."""
    start, rounds = time.monotonic(), 0

    @settings(max_examples=500, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(scene_dicts())
    def run(raw):
        _check(raw, tmp_path)

    while time.monotonic() - start < 120.0:
        run()
        rounds += 1
    assert rounds >= 1
