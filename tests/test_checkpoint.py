"""SPH checkpoints: a restored run continues bit for bit (one thread), a killed `wectool run`
resumes to the same time series as an uninterrupted one, SIGTERM saves and stops cleanly, and a
test = "tank" scene (AWAS piston, floating box, gauges) resumed from a checkpoint writes the
uninterrupted series."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from conftest import analytic_hydro

from wectool import wavebot
from wectool.domain.errors import SceneError
from wectool.domain.waves import RegularWave
from wectool.sph import checkpoint
from wectool.sph.settings import Settings
from wectool.tanks.flume import flume

# A radiation tank at dp = 0.3 m (1448 particles, ~100 steps to 1 s): float on a PI PTO,
# driven by a monochromatic force; a checkpoint every 0.1 s of simulated time.
SCENE = """
[scene]
name = "tiny"
test = "forced_radiation"
method = "sph"
[device]
preset = "wavebot"
[pto]
k_pto = 3527.0
b_pto = -1754.0
[force]
signal = "monochromatic"
amplitude = {amplitude}
frequency = 0.6
[tank]
depth = 1.5
[run]
duration = 1.0
[sph]
dp = 0.3
every = 0.02
threads = 1
checkpoint_every = {every}
"""
COLUMNS = ("time", "body/body/heave", "body/body/velocity", "body/body/fluid_force",
           "body/body/pto_force", "body/body/signal_force", "force/tank")


def _flume_sim(threads=None):
    """2D flume (1824 particles): Verlet (re-synchronised every 7 steps), piston with
    active absorption and a recorded history, damping zone."""
    f = flume(RegularWave(0.03, 1.0, depth=0.3), 0.03, ramp=0.5,
              settings=Settings(dim=2, integrator="verlet", verlet_every=7, threads=threads))
    f.piston.record = True
    return f.simulation()


@pytest.mark.parametrize("threads", [1, 2])
def test_restored_run_is_bit_identical(tmp_path, threads):
    steps = 400  # saved at step 200: the piston's active absorption acts from step 181
    whole = _flume_sim(threads)
    for _ in range(steps):
        whole.step()
    first = _flume_sim(threads)
    for _ in range(steps // 2):
        first.step()
    path = checkpoint.save(first, tmp_path / "c.h5", {"note": "x"})
    second = _flume_sim(threads)
    assert checkpoint.restore(second, path) == {"note": "x"}
    assert (second.t, second.steps, second.integrator.count) == (first.t, steps // 2, steps // 2)
    for _ in range(steps // 2):
        second.step()
    for name in ("pos", "vel", "rho", "ids"):
        np.testing.assert_array_equal(getattr(second.particles, name), getattr(whole.particles, name))
    assert second.t == whole.t and second.dt_first == whole.dt_first
    a, b = whole.hooks[0], second.hooks[0]
    assert b.x_corr == a.x_corr and b.err_mean == a.err_mean
    assert first.hooks[0].x_corr != 0.0  # the absorption state is part of what is restored
    assert b.history == a.history


def test_view_of_another_build_is_refused():
    """A saved neighbour view whose length is not what this build makes from the same state
    (e.g. halos of another width) is refused with a clear error, not copied: the pair
    kernels would read and write past its end."""
    sim = _flume_sim(1)
    sim.step()
    state = sim.state()
    state["view"] = {k: v[..., :-3] for k, v in state["view"].items()}
    with pytest.raises(SceneError, match="another version"):
        _flume_sim(1).restore(state)


def test_every_particle_field_is_saved(tmp_path):
    """Fields added to Particles later (e.g. an axisymmetric r0) need no change here."""
    sim = _flume_sim()
    sim.step()
    sim.particles.r0 = np.arange(sim.particles.n, dtype=float)
    state = checkpoint.load(checkpoint.save(sim, tmp_path / "c.h5"))
    np.testing.assert_array_equal(state["particles"]["r0"], sim.particles.r0)
    assert state["particles"]["nb"] == sim.particles.nb and state["t"] == sim.t
    assert state["hooks"]["0"]["type"] == "Piston"


def test_checkpoints_at_simulated_and_wall_intervals(tmp_path):
    sim = _flume_sim()
    every = checkpoint.Checkpointer(tmp_path / "s.h5", every=0.01)
    sim.run(0.025, progress=False, checkpoint=every)
    assert 0.02 <= every.written < 0.02 + 2 * sim.dt  # at 0.01 and 0.02 s, not at the end
    assert checkpoint.load(tmp_path / "s.h5", full=False)["t"] == every.written
    wall = checkpoint.Checkpointer(tmp_path / "w.h5", wall_every=1e-9)  # after every step
    sim.run(sim.t + 3 * sim.dt, progress=False, checkpoint=wall)
    assert wall.written == sim.t and checkpoint.load(tmp_path / "w.h5", full=False)["steps"] == sim.steps


def test_checkpoint_of_another_run_is_refused(tmp_path):
    sim = _flume_sim()
    path = checkpoint.save(sim, tmp_path / "c.h5")
    other = flume(RegularWave(0.03, 1.0, depth=0.3), 0.05).simulation()
    with pytest.raises(SceneError, match="particles"):
        checkpoint.restore(other, path)
    with pytest.raises(SceneError, match="no checkpoint"):
        checkpoint.load(tmp_path / "none.h5")


def _case(tmp_path, amplitude=800.0, every=0.1):
    (tmp_path / "s.toml").write_text(SCENE.format(amplitude=amplitude, every=every))
    if not (tmp_path / "hydro.h5").exists():
        analytic_hydro(wavebot()).save(tmp_path / "hydro.h5")


def _wectool(tmp_path, out, *extra):
    return [sys.executable, "-m", "wectool.cli", "run", str(tmp_path / "s.toml"), "--out", str(tmp_path / out),
            "--hydro", str(tmp_path / "hydro.h5"), *extra]


def _start_and_signal(tmp_path, out, sig, after_t: float):
    """Start a run, send ``sig`` once a checkpoint past ``after_t`` exists, wait for it."""
    proc = subprocess.Popen(_wectool(tmp_path, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ckpt = tmp_path / out / "tiny_sph.checkpoint.h5"
    deadline = time.monotonic() + 600  # includes numba compilation in the child process
    ready = False
    while not ready and proc.poll() is None and time.monotonic() < deadline:
        try:
            ready = ckpt.is_file() and checkpoint.load(ckpt, full=False)["t"] >= after_t
        except SceneError:  # being replaced just now
            pass
        time.sleep(0.02)
    if not ready:
        proc.kill()
        _, err = proc.communicate()
        raise AssertionError(f"no checkpoint past t = {after_t} s before the run ended or the deadline "
                             f"(exit {proc.returncode}): {err[-500:]}")
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


def _series(path) -> dict:
    with h5py.File(path, "r") as f:
        return {k: f[k][()] for k in COLUMNS}


def test_sigkill_then_resume_gives_the_uninterrupted_series(tmp_path):
    _case(tmp_path)
    ref = subprocess.run(_wectool(tmp_path, "ref"), capture_output=True, text=True)
    assert ref.returncode == 0, ref.stderr
    code, _ = _start_and_signal(tmp_path, "run", signal.SIGKILL, 0.3)
    assert code == -signal.SIGKILL
    out = tmp_path / "run"
    assert not (out / "tiny_sph.h5").exists()  # nothing under the final name yet
    partial = _series(out / "tiny_sph.partial.h5")  # readable after SIGKILL
    t_ckpt = checkpoint.load(out / "tiny_sph.checkpoint.h5", full=False)["t"]
    assert partial["time"][-1] >= t_ckpt >= 0.3
    again = subprocess.run(_wectool(tmp_path, "run"), capture_output=True, text=True)
    assert again.returncode == 2 and "--resume" in again.stderr and "Traceback" not in again.stderr
    resumed = subprocess.run(_wectool(tmp_path, "run", "--resume"), capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert f"resumed from {out / 'tiny_sph.checkpoint.h5'} at t = " in resumed.stdout
    a, b = _series(tmp_path / "ref" / "tiny_sph.h5"), _series(out / "tiny_sph.h5")
    assert len(a["time"]) == 51
    for k in COLUMNS:
        np.testing.assert_array_equal(b[k], a[k], err_msg=k)
    assert sorted(p.name for p in out.iterdir()) == ["tiny_sph.h5", "tiny_sph.png"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_saves_the_state_and_stops_cleanly(tmp_path, sig):
    _case(tmp_path)
    code, err = _start_and_signal(tmp_path, "run", sig, 0.2)
    out = tmp_path / "run"
    assert code == 128 + sig, err
    assert "Traceback" not in err and f"stopped by {sig.name} at t = " in err and "--resume" in err
    state = checkpoint.load(out / "tiny_sph.checkpoint.h5")
    with h5py.File(out / "tiny_sph.partial.h5", "r") as f:  # saved where the run stopped
        assert f["time"][-1] <= state["t"] == f.attrs["t_end"] and f.attrs["steps"] == state["steps"]
    assert state["t"] > 0.2 and state["hooks"]["0"]["type"] == "RigidBody"
    assert state["scalars"]["steps"] == state["steps"] and "X" in state["hooks"]["0"]


def test_unstable_run_keeps_the_last_good_checkpoint(tmp_path):
    """A 1e5 N force throws the float out of the tank at t ~ 0.3 s."""
    _case(tmp_path, amplitude=1.0e5, every=0.02)
    proc = subprocess.run(_wectool(tmp_path, "run"), capture_output=True, text=True)
    assert proc.returncode == 3 and "wectool: unstable: " in proc.stderr and "Traceback" not in proc.stderr
    out = tmp_path / "run"
    assert "the last good state is kept in" in proc.stdout
    t_fail = h5py.File(out / "tiny_sph.h5", "r").attrs["t_end"]
    t_ckpt = checkpoint.load(out / "tiny_sph.checkpoint.h5", full=False)["t"]
    assert 0.0 < t_ckpt < t_fail


def _tank_scene(tmp_path):
    """A test = "tank" scene (2-D, dp = 0.02 m, 930 fluid + 618 boundary particles): a
    piston with active absorption (AWAS) in regular waves, a damping zone, a box floating
    in surge, heave and pitch on a spring-damper PTO, trimmed after 0.05 s of settling,
    and elevation, pressure and velocity gauges; 0.4 s with a checkpoint every 0.1 s."""
    from wectool.scene import scene_from_dict

    raw = {"scene": {"name": "resume", "test": "tank", "method": "sph"},
           "waves": {"type": "regular", "height": 0.04, "period": 0.8},
           "run": {"duration": 0.4},
           "sph": {"dp": 0.02, "every": 0.01, "threads": 1, "settle": 0.05, "checkpoint_every": 0.1,
                   "tank": {"dim": 2, "length": 1.6, "depth": 0.24, "wall_height": 0.1},
                   "wavemaker": {"type": "piston", "ramp": 0.8, "absorb": True},
                   "damping": [{"origin": [1.2, 0.0], "length": 0.4}],
                   "body": [{"name": "box", "shape": "box", "size": [0.2, 0.1], "position": [0.8, 0.0],
                             "density": 500.0, "dofs": ["surge", "heave", "pitch"],
                             "pto": {"k": 10.0, "c": 30.0}}],
                   "gauge": [{"name": "eta", "kind": "elevation", "position": [0.4, 0.0]},
                             {"name": "p", "kind": "pressure", "position": [0.4, -0.1]},
                             {"name": "u", "kind": "velocity", "position": [1.1, -0.1]}]}}
    return scene_from_dict(raw, base=tmp_path)


def _datasets(path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
        out["attrs"] = {k: v for k, v in f.attrs.items() if k not in ("wall_s", "particle_steps_per_s")}
    return out


def test_tank_scene_resumed_at_a_checkpoint_gives_the_uninterrupted_series(tmp_path, monkeypatch, capsys):
    """A tank scene stopped by SIGTERM just after its checkpoint at t = 0.2 s and resumed
    (run_tank(resume=True), the path of `wectool run --resume`) writes the series of the
    uninterrupted run bit for bit at one thread: every body column, the group forces
    and the gauge records."""
    from wectool.domain.errors import Interrupted
    from wectool.tanks.run import run_tank

    scene = _tank_scene(tmp_path)
    ref = run_tank(scene, tmp_path / "ref", progress=False)
    assert ref.failure is None
    write = checkpoint.Checkpointer.write

    def write_then_stop(self, sim):  # the signal arrives just after the checkpoint past 0.2 s
        path = write(self, sim)
        if sim.t >= 0.2 and self.requested is None:
            signal.raise_signal(signal.SIGTERM)
        return path

    monkeypatch.setattr(checkpoint.Checkpointer, "write", write_then_stop)
    with pytest.raises(Interrupted, match="stopped by SIGTERM"):
        run_tank(scene, tmp_path / "run", progress=False)
    monkeypatch.setattr(checkpoint.Checkpointer, "write", write)
    out = tmp_path / "run"
    t_ckpt = checkpoint.load(out / "resume_sph.checkpoint.h5", full=False)["t"]
    with h5py.File(out / "resume_sph.partial.h5", "r") as f:
        assert 0.2 <= f["time"][-1] <= t_ckpt < 0.25
    capsys.readouterr()
    resumed = run_tank(scene, out, progress=False, resume=True)
    assert f"resumed from {out / 'resume_sph.checkpoint.h5'} at t = " in capsys.readouterr().out
    assert resumed.failure is None and not (out / "resume_sph.checkpoint.h5").exists()
    a, b = _datasets(ref.series), _datasets(resumed.series)
    assert len(a["time"]) == 41 and sorted(a) == sorted(b)
    assert {"body/box/heave", "body/box/rotation", "body/box/pto_force", "force/piston", "probe/eta", "probe/p",
            "probe/u"} <= set(a)
    assert np.ptp(a["body/box/heave"]) > 1e-4 and np.ptp(a["probe/eta"]) > 1e-3  # the box and the waves move
    for k in a:
        if k == "attrs":
            assert b[k].keys() == a[k].keys() and all(np.array_equal(b[k][n], a[k][n]) for n in a[k]), k
        else:
            np.testing.assert_array_equal(b[k], a[k], err_msg=k)
