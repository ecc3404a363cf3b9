"""The thread count of an SPH run: its slots from the CPUs of the affinity mask, [sph] threads,
$WECTOOL_THREADS, the numba cap, bad values refused; sums that do not depend on how many
threads run the slots; the governor that picks the live count by measured step time; and
OpenMP's idle workers spinning briefly (the speed all this buys, quiet and with a core taken:
benchmarks/sph_threads.py)."""

from __future__ import annotations

import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from wectool import sph
from wectool.domain.errors import SceneError
from wectool.sph import pairlist, threads
from wectool.sph.settings import SERIAL_BELOW


@pytest.fixture
def pool(monkeypatch):
    """numba's pool as if started with 8 threads, WECTOOL_THREADS unset."""
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 8)
    monkeypatch.delenv(threads.ENV, raising=False)
    return monkeypatch


def test_default_is_the_cpus_this_process_may_use(pool):
    pool.setattr(threads.os, "sched_getaffinity", lambda pid: {2, 5, 7})
    n, why, explicit = threads.choose(None, 50_000)
    assert n == 3 and "3 CPUs" in why and not explicit


def test_environment_overrides_the_affinity_and_the_scene_overrides_both(pool):
    pool.setenv(threads.ENV, " 5 ")
    assert threads.choose(None, 50_000, affinity={0, 1})[0] == 5
    assert threads.choose(None, 10, affinity={0, 1}) == (5, f"${threads.ENV}", True)  # even when small
    assert threads.choose(2, 50_000, affinity={0, 1}) == (2, "[sph] threads", True)
    pool.setenv(threads.ENV, "")  # empty counts as unset
    assert threads.choose(None, 50_000, affinity={0, 1, 2, 3})[0] == 4


def test_small_runs_go_serial_without_an_explicit_count(pool):
    assert threads.choose(None, SERIAL_BELOW - 1, affinity={0, 1, 2, 3})[0] == 1
    assert threads.choose(None, SERIAL_BELOW, affinity={0, 1, 2, 3})[0] == 4


@pytest.mark.parametrize("source", ["affinity", "env", "option"])
def test_never_above_numbas_pool(pool, source):
    pool.setattr(numba.config, "NUMBA_NUM_THREADS", 2)
    if source == "env":
        pool.setenv(threads.ENV, "16")
    n, why, _ = threads.choose(16 if source == "option" else None, 50_000, affinity=set(range(16)))
    assert n == 2 and "NUMBA_NUM_THREADS = 2" in why


@pytest.mark.parametrize("value", ["0", "-1", "1.5", "two", "2 threads"])
def test_bad_environment_value_is_refused(pool, value):
    pool.setenv(threads.ENV, value)
    with pytest.raises(SceneError) as exc:
        threads.choose(None, 50_000, affinity={0})
    assert exc.value.field == threads.ENV and value in str(exc.value)


@pytest.mark.parametrize("value", [0, -2, 1.5, True, "2"])
def test_bad_scene_value_is_refused(pool, value):
    with pytest.raises(SceneError) as exc:
        threads.choose(value, 50_000, affinity={0})
    assert exc.value.field == "sph.threads"


def _column(threads_option):
    s = sph.Settings(dim=2, dp=0.05, threads=threads_option)
    case = sph.Case(2, 0.05)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (0.5, 0, 0.5)), 0.05, 2), surface=0.5)
    case.add_boundary("tank", *sph.tank_walls((0, 0, 0), (0.5, 0, 0.7), 0.05, 2, sph.layers_for(s.h, 0.05)))
    return sph.Simulation(case, s)


def test_the_run_uses_its_count_and_gives_numba_back_its_own(monkeypatch):
    monkeypatch.delenv(threads.ENV, raising=False)
    before = numba.get_num_threads()
    sim = _column(None)  # a few hundred particles: serial
    assert sim.particles.n < SERIAL_BELOW and (sim.threads, numba.get_num_threads()) == (1, before)
    seen = []
    sim.hooks.append(lambda s, t, dt: seen.append(numba.get_num_threads()))
    sim.step()
    assert set(seen) == {1}
    assert _column(numba.config.NUMBA_NUM_THREADS).threads == numba.config.NUMBA_NUM_THREADS


@pytest.mark.parametrize("user, expected", [({}, ("ACTIVE", "50000")), ({"OMP_WAIT_POLICY": "PASSIVE"}, ("PASSIVE", "")),
                                            ({"GOMP_SPINCOUNT": "5"}, ("", "5"))])
def test_openmp_workers_spin_briefly_unless_the_user_says_otherwise(user, expected):
    """A small case's parallel regions are tens of microseconds apart: workers that sleep
    at once pay a wake-up per region, workers that spin for long hold a core another
    process needs; the user's own policy is kept."""
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    env.update(user)
    out = subprocess.run([sys.executable, "-c", "import os, wectool; print(os.environ.get('OMP_WAIT_POLICY', ''), "
                          "os.environ.get('GOMP_SPINCOUNT', ''), sep=',')"], env=env, capture_output=True, text=True,
                         check=True)
    assert tuple(out.stdout.strip().split(",")) == expected


class FakeClock:
    """A clock whose step time [s] depends on the governor's live thread count."""

    def __init__(self, pace):
        self.pace, self.now, self.governor = pace, 0.0, None

    def __call__(self):
        return self.now

    def seconds(self) -> float:
        """The next step's wall time [s]."""
        return self.pace[self.governor.threads]

    def step(self):
        self.governor.started()
        self.now += self.seconds()
        self.governor.finished()


def _governed(pace, slots, steps):
    clock = FakeClock(pace)
    clock.governor = g = threads.Governor(slots, clock=clock)
    for _ in range(steps):
        clock.step()
    return g


def test_governor_keeps_every_thread_on_quiet_cores():
    pace = {1: 0.010, 2: 0.0055}  # two threads 1.8x faster
    g = _governed(pace, 2, 2000)
    wall = sum(k * pace[n] for n, k in g.steps.items())
    assert g.settled == 2 and wall < 1.03 * 2000 * pace[2] and g.interval > 4 * g.FIRST_PROBE  # trials back off


def test_governor_falls_back_when_a_core_is_taken():
    """Two threads sharing a core with another process: slower than one (0.7x)."""
    pace = {1: 0.010, 2: 0.014}
    g = _governed(pace, 2, 2000)
    wall = sum(k * pace[n] for n, k in g.steps.items())
    assert g.settled == 1 and wall < 1.03 * 2000 * pace[1]  # the trials cost under 3 % of the run


def test_governor_trials_of_long_steps_take_one_step():
    """A 3D case whose step (0.16 s on one thread) is longer than a window, two threads
    sharing a core with another process (0.34 s): over 200 steps the trials of two
    threads cost under 4 % of the run (a trial of two such steps would cost 5.6 %)."""
    pace = {1: 0.16, 2: 0.34}
    g = _governed(pace, 2, 200)
    wall = sum(k * pace[n] for n, k in g.steps.items())
    assert g.settled == 1 and wall < 1.04 * 200 * pace[1], g.steps


class WakingClock(FakeClock):
    """Two threads sharing a core with a busy process: the thread that slept runs ahead
    of it for its first ``ahead`` steps after waking (0.006 s a step), then falls behind
    (0.014 s); one thread takes 0.010 s."""

    def __init__(self, ahead):
        super().__init__({1: 0.010, 2: 0.014})
        self.ahead, self.since = ahead, 0

    def seconds(self) -> float:
        self.since = self.since + 1 if self.governor.threads == 2 else 0
        return 0.006 if 0 < self.since <= self.ahead else super().seconds()


def test_governor_reverts_a_trial_that_its_next_window_refutes():
    """On a loaded core a short trial of two threads wins while the woken thread runs ahead
    (its first 6 steps), then two threads are 1.4x slower than one: the first whole window at two
    threads undoes the switch, and over 4000 steps the run stays within 6 % of one thread's
    time (keeping the trial's count until the next trial would cost 10-15 %)."""
    clock = WakingClock(ahead=6)
    clock.governor = g = threads.Governor(2, clock=clock)
    for _ in range(4000):
        clock.step()
    assert g.settled == 1 and clock.now < 1.06 * 4000 * 0.010, (clock.now / 40.0, g.steps, g.switches)


def test_governor_follows_the_load_and_steps_through_the_divisors():
    clock = FakeClock({1: 0.010, 2: 0.0056, 4: 0.0031, 8: 0.0020})
    clock.governor = g = threads.Governor(8, clock=clock)
    for _ in range(2000):
        clock.step()
    assert g.candidates == [8, 4, 2, 1] and g.settled == 8
    clock.pace[8] = 0.012  # another process takes cores: 4 threads are now the fastest
    for _ in range(4000):
        clock.step()
    assert g.settled == 4
    clock.pace[8] = 0.0020  # and frees them
    for _ in range(8000):
        clock.step()
    assert g.settled == 8


def test_an_explicit_count_is_not_governed(pool):
    pool.setenv(threads.ENV, "2")
    sim = _column(None)
    assert sim.threads == 2 and not sim.governor.adaptive and sim.governor.threads == 2


def test_target_slots_split_the_list_entries_evenly():
    rng = np.random.default_rng(3)
    counts = rng.integers(0, 90, 5000)
    off = np.concatenate(([0], np.cumsum(counts)))
    for slots in (1, 2, 3, 7):
        b = pairlist.target_slots(off, slots)
        assert b[0] == 0 and b[-1] == 5000 and np.all(np.diff(b) >= 0)
        share = np.diff(off[b])
        assert np.all(np.abs(share - off[-1] / slots) <= counts.max())


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs a pool of two numba threads")
def test_sums_do_not_depend_on_the_live_thread_count():
    """A run of two slots gives the same bits on one thread as on two: the pair sums
    (interactions, shifting) are added per slot in slot order, whoever runs the slot."""
    runs = []
    for live in (1, 2):
        sim = _dam_break(neighbour_skin=0.0)  # lists built every step
        sim.governor.threads = live
        seen = []
        sim.hooks.append(lambda s, t, dt: seen.append(numba.get_num_threads()))
        for _ in range(30):
            sim.step()
        assert set(seen) == {live}
        runs.append((sim.particles.pos.copy(), sim.particles.rho.copy(), sim.ace.copy()))
    for a, b in zip(*runs):
        assert np.array_equal(a, b)


def test_each_slot_clears_and_sums_only_the_rows_it_writes():
    """The interactions with each slot's rows (pairlist.slot_rows) equal, bit for bit, those
    with every row cleared and summed, on an r-z float (boundary and fluid halos across the
    axis, shifting's gradient) and a 2D dam break, with the scratch filled with NaN first:
    no slot writes a row it does not clear, and no untouched row is read."""
    from wectool.sph.physics import interact

    dam = _dam_break()
    for _ in range(20):
        dam.step()
    for sim in (_rz_float(), dam):
        p, nl = sim.particles, sim.neighbours
        assert nl.slots.shape[0] == 3
        full = np.tile([0, p.nb, p.nb, p.n], (2, 1)).astype(np.int64)
        outs = []
        for rows in (nl.slot_rows, full):
            acc, conc = np.full((2, p.n, 8), np.nan), np.full((2, p.n - p.nb, 4), np.nan)
            out = [np.zeros_like(sim.ace), np.zeros(p.n), np.zeros(p.n), np.zeros(p.n, np.int64),
                   np.zeros((3, p.n - p.nb)), np.zeros(p.n - p.nb)]
            interact(p.pos, p.vel, p.rho, p.nb, nl.pos, nl.vel, nl.rho, nl.p, nl.w, nl.src, nl.flip, nl.shift,
                     nl.fluid_halos, *nl.pairs, sim.cst, nl.slots, rows, acc, conc, *out[:4], True, *out[4:])
            outs.append(out)
        for a, b in zip(*outs):
            assert np.all(np.isfinite(a)) and np.array_equal(a, b)
        assert (nl.slot_rows[:, [1, 3]] - nl.slot_rows[:, [0, 2]]).sum() < 2 * p.n  # fewer rows than all


def _rz_float():
    """The r-z WaveBot held in a calm tank (dp 0.11 m, two slots), 20 steps on."""
    import dataclasses

    from wectool.domain.device import wavebot
    from wectool.sph.bodies import RigidBody, hull_shape
    from wectool.tanks.presets import calm_tank
    from wectool.validation import rz_stiffness

    s = dataclasses.replace(rz_stiffness.axisymmetric_wavebot_settings(0.11), threads=2)
    dev = wavebot()
    tank = calm_tank(s, 1.5, 3.6, body_shape=hull_shape(dev.hull), body=RigidBody.from_device(dev, "body", dofs=()))
    sim = tank.simulation()
    for _ in range(20):
        sim.step()
    return sim


def _dam_break(**settings):
    """A 2D dam break (dp 0.02 m, two slots, shifting; ``settings`` override), at its start."""
    s = sph.Settings(dim=2, dp=0.02, threads=2, shifting=0.01, **settings)
    case = sph.Case(2, 0.02)
    case.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (0.3, 0, 0.4)), 0.02, 2), surface=0.4)
    case.add_boundary("tank", *sph.tank_walls((0, 0, 0), (0.8, 0, 0.6), 0.02, 2, sph.layers_for(s.h, 0.02)))
    return sph.Simulation(case, s)
