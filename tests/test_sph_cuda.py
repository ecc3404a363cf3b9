"""The CUDA backend of the SPH pair loops (wectool.sph.gpu), run in numba's CUDA simulator.

The simulator needs NUMBA_ENABLE_CUDASIM=1 before numba is imported, so the runs go to one
subprocess (tests/sph_cuda_cases.py, ~45 s) and the other test modules of the pytest
process keep the real numba. References:

- the CPU backend (wectool.sph.physics.interact, boundaries.mdbc_density): the same pair
  functions summed in another order (pair-symmetric scatter there, gather here), so the
  two runs agree to the round-off of float64 sums (~1e-15 per evaluation, grown over the
  steps), far below any physical change (one step moves the density by ~1e-4 rho0);
- Newton's third law: the pair forces of a fluid-only cloud sum to zero, and so do their
  moments (central forces along r_ab), whatever the CPU code does;
- the device-residency contract of wectool.sph.gpu.launch: between outputs a step copies
  only the per-group sums and the scalar reductions (a count fixed by the groups, bodies
  and zones, independent of the particle count), and a host read sees the current state.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from wectool.domain.errors import SceneError
from wectool.sph import Settings
from wectool.sph.gpu import availability

ROUND_OFF = 1e-12  # relative: float64 sums of a few hundred terms over a few steps


@pytest.fixture(scope="module")
def runs():
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", NUMBA_NUM_THREADS="1")
    root = Path(__file__).resolve().parents[1]
    env["PYTHONPATH"] = os.pathsep.join([str(root), env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, str(root / "tests" / "sph_cuda_cases.py")], env=env, cwd=root,
                         capture_output=True, text=True, timeout=600, check=False)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


CASES = ["dambreak_2d_mdbc", "float_2d_symmetry_dbc_verlet", "tank_3d_periodic_mdbc",
         "float_2d_pitch_symplectic_rebuilds", "flume_2d_piston_awas"]


@pytest.mark.parametrize("case", CASES)
def test_cuda_matches_cpu_to_round_off(runs, case):
    """Density, velocity, position, time and every group's fluid force (fixed obstacle,
    tank, floats: their heave, pitch and moment too) after the same steps on both backends;
    2D with mDBC and a fixed obstacle; 2D with DBC, Verlet, a symmetry plane (halos) and a
    free float; 3D with mDBC, a cube and a periodic axis; 2D symplectic with mDBC, a float
    free in heave and pitch, a damping zone and neighbour rebuilds within the steps; a 2D
    flume with a piston paddle and its absorption gauge (the paddle's position and the
    surface it measured [m] too)."""
    r = runs[case]
    assert 150 <= r["particles"] <= 500
    compared = tuple(k for k in r if k.startswith(("force_", "heave_", "pitch_", "moment_", "paddle_", "gauge_"))
                     and not k.endswith(("_N", "_Nm", "_m")))
    for key in ("rho", "vel", "t") + compared:
        assert r[key] < ROUND_OFF, (key, r[key])
    assert r["pos"] < ROUND_OFF  # [m], in a tank of ~1 m
    assert min(v for k, v in r.items() if k.endswith("_N")) > 1.0  # the forces compared are not nothing [N]
    assert all(v > 1e-4 for k, v in r.items() if k.endswith("_m"))  # the paddles moved [m]


def test_cuda_run_with_rebuilds_a_body_and_the_symplectic_integrator(runs):
    """The long case covers what the brief of the device-resident state names: >= 5
    symplectic steps, at least one neighbour rebuild, a rotating floating body."""
    r = runs["float_2d_pitch_symplectic_rebuilds"]
    assert r["steps"] >= 5 and r["symplectic"] and r["rotating"] == 1
    assert sum(step[2] for step in r["traffic"]) >= 1
    assert r["moment_float_Nm"] > 0.0 and r["heave_float"] < ROUND_OFF


def per_step_bytes(r) -> tuple[int, int]:
    """(to host, to device) bytes of a step without a rebuild, from the list of what crosses
    in gpu.launch's module doc: per evaluation e the group sums (6 float64 per group) and
    the displacement check (a 4-slot reduction), per step the CFL inputs and the stability
    extremes (4 slots each); per hook call a body's placement (6 numbers translating, 21
    rotating) or a piston's (6), per full step a damping zone (9 numbers) and a paddle's surface
    gauge column (absorption, breaking watch: 3 coordinates of each point up, 5 kernel sums of each point down)."""
    e = 2 if r["symplectic"] else 1
    to_host = 8 * (e * (6 * r["groups"] + 4) + 4 + 4 + 5 * r["column_points"])
    to_device = 8 * (e * (6 * (r["bodies"] - r["rotating"] + r["pistons"]) + 21 * r["rotating"]) + 9 * r["zones"]
                     + 3 * r["column_points"])
    return to_host, to_device


@pytest.mark.parametrize("case", CASES)
def test_cuda_step_copies_group_sums_not_particles(runs, case):
    """Between outputs the particle arrays stay on the device: each step without a
    neighbour rebuild copies exactly the small sums of :func:`per_step_bytes` (a function of
    the groups, bodies, zones and gauge points, not of the particle count), the sums below
    5 % of one copy of the state (17 float64 per particle) for these few hundred particles
    and O(1/n) of it for more; a rebuild (a host re-sort) copies the state both ways."""
    r = runs[case]
    quiet = [step for step in r["traffic"] if step[2] == 0]
    assert quiet, "no step without a rebuild"
    expected = per_step_bytes(r)
    for to_host, to_device, _ in quiet[1:]:  # (the first step: a rotating body's ghosts, the gauge's still level)
        assert (to_host, to_device) == expected
    gauge = 8 * 8 * r["column_points"]  # (a paddle gauge's column: 8 numbers a point)
    assert max(sum(step[:2]) for step in quiet[1:]) - gauge < 0.05 * r["state_bytes"]
    for to_host, to_device, _ in (step for step in r["traffic"] if step[2]):
        assert to_host > 0.5 * r["state_bytes"] and to_device > 0.5 * r["state_bytes"]


def test_cuda_hook_reading_the_particles_sees_the_current_state(runs):
    """A hook that reads sim.particles (the generic path) gets the device's current
    positions (equal to the CPU run's at every call, where a stale copy would be off by the
    motion since the last call), and its writes (a 0.1 % velocity damping) reach the
    device: the velocities after the steps match the CPU run's."""
    r = runs["hooked"]
    assert r["calls"] >= 2
    assert r["read"] < ROUND_OFF and r["stale"] > 1e-6  # [m]
    assert r["vel"] < ROUND_OFF


@pytest.mark.parametrize("dim", [2, 3])
def test_cuda_pair_forces_obey_newtons_third_law(runs, dim):
    """sum_a m a_a = 0 and sum_a x_a x m a_a = 0 over a fluid-only cloud with random
    velocities (pressure, viscosity), relative to sum |m a_a|: each pair's force is
    computed twice on the device (once by each target) and must cancel."""
    r = runs[f"momentum_{dim}d"]
    assert r["particles"] >= 30
    assert r["drho_finite"]
    assert r["force"] < ROUND_OFF
    assert r["moment"] < ROUND_OFF


@pytest.mark.parametrize("direction", ["cuda_to_cpu", "cpu_to_cuda"])
def test_checkpoints_cross_between_the_backends(runs, direction):
    """A checkpoint of a CUDA run (Verlet: its v^{n-1}, rho^{n-1} too) restores into a CPU
    run and the other way round, and the resumed run matches the uninterrupted CPU run to
    round-off: the same checkpoint format on both backends."""
    r = runs["crossed"][direction]
    assert r["steps"] == 3
    assert r["rho"] < ROUND_OFF and r["vel"] < ROUND_OFF and r["pos"] < ROUND_OFF


def test_cuda_run_resumes_from_a_checkpoint_bit_for_bit(runs):
    """The checkpoint of a CUDA run (the CPU backend's format) restores the run exactly: the
    device sums are in a fixed order (each cell's entries by index)."""
    r = runs["resume"]
    assert r["steps"] == 3
    assert r["rho"] == 0.0 and r["vel"] == 0.0 and r["t"] == 0.0


@pytest.mark.skipif(availability()[0], reason="CUDA (a GPU or the simulator) is available in this process")
def test_cuda_refused_with_how_to_enable_it():
    with pytest.raises(SceneError, match=r"sph\.backend: 'cuda' is not available here: .*"
                                         r"pip install -e \"\.\[gpu\]\".*NUMBA_ENABLE_CUDASIM=1"):
        Settings(backend="cuda")


@pytest.mark.parametrize("option, value", [("axisymmetric", True), ("shifting", 2.0)])
def test_cuda_refuses_the_options_it_lacks(monkeypatch, option, value):
    monkeypatch.setattr("wectool.sph.gpu.availability", lambda: (True, "test"))
    with pytest.raises(SceneError, match=rf"sph\.{option}: .* is not on the CUDA backend"):
        Settings(backend="cuda", **{option: value})


def test_scene_backend_key():
    """[sph] backend reaches Settings; on "cuda" the auto mode picks the 3D tank (the r-z
    mode is not on the device), an explicit r-z mode and an unknown backend are refused."""
    from wectool.scene import load_scene
    from wectool.tanks.options import options

    scene = load_scene(Path(__file__).resolve().parents[1] / "examples" / "case130_radiation.toml")
    assert options(scene).axisymmetric and options(scene).backend == "cpu"
    scene.sph["backend"] = "cuda"
    opts = options(scene)
    assert opts.backend == "cuda" and not opts.axisymmetric
    scene.sph["mode"] = "axisymmetric"
    with pytest.raises(SceneError, match=r"sph\.mode: 'axisymmetric' is not on the CUDA backend"):
        options(scene)
    scene.sph.update({"mode": "auto", "backend": "gpu"})
    with pytest.raises(SceneError, match=r"sph\.backend: 'gpu' is not allowed; one of cpu, cuda"):
        options(scene)
