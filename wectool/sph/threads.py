"""How many numba threads an SPH run uses, and why.

The run's **slots** are fixed at its start: the number of CPUs this process may run on
(``os.sched_getaffinity``: a ``taskset``, cgroup or job scheduler that grants fewer cores
than the machine has is respected), overridden by the scene's ``[sph] threads`` or, without
it, by the environment variable ``WECTOOL_THREADS``; never above
``numba.config.NUMBA_NUM_THREADS`` (the pool numba starts). Below ``SERIAL_BELOW`` particles
a run without an explicit count has one slot (a parallel launch costs more than it saves
there). The pair loops split their targets into that many runs of about equal list length
(:func:`pairlist.target_slots`) and sum the runs' accumulators in slot order, so a run's
numbers depend on its slots, never on how many threads execute them.

That frees the **live** thread count: a :class:`Governor` runs each step on a divisor of
the slots and picks the divisor by measured wall time per step. It measures windows of
about ``WINDOW`` s (two steps at least), tries a neighbouring count for a quarter window (one
step at least) every so often (after
the first window, then at an interval that doubles while the trials lose, up to
``LAST_PROBE`` windows) and keeps the faster, if the new count's first whole window
confirms it (a thread that has slept runs ahead of a busy process for a while after it
wakes, so a short trial of more threads can win on a loaded core and the steady state
lose). On
quiet cores it keeps them all; when another process takes a core, a thread that waits for
the one sharing a core makes every parallel region slower than one thread, and the
governor falls back to fewer threads. An explicit count (option or environment) fixes the
live count as well.

Importing ``wectool`` sets ``OMP_WAIT_POLICY=ACTIVE`` with ``GOMP_SPINCOUNT=50000`` for this
process unless the user set either (before any parallel kernel loads numba's OpenMP
layer): an idle worker spins a fraction of a millisecond for the next parallel region, so
that the Python between a step's kernels does not cost a wake-up per region (a small r-z
case's step is 1.4x faster on two threads than with 1000 spins), and then sleeps, giving
its core back; a core taken by another process makes the spinning threads slow, and the
governor then runs on fewer.
"""

from __future__ import annotations

import os
import time

import numba

from wectool.domain.errors import SceneError
from wectool.sph.settings import SERIAL_BELOW

ENV = "WECTOOL_THREADS"


def parse(value, field: str) -> int:
    """A thread count from ``field``: an integer >= 1, else a SceneError that names the
    field and the value."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise SceneError(field, f"{value!r}; expected an integer >= 1")
    return value


def choose(option: int | None = None, particles: int | None = None, *, environ=None,
           affinity=None) -> tuple[int, str, bool]:
    """(slots, why, explicit) for a run: ``option`` (the scene's [sph] threads / Settings.threads),
    else $WECTOOL_THREADS, else 1 below SERIAL_BELOW ``particles``, else the CPUs of
    ``affinity`` (default: ``os.sched_getaffinity(0)``); capped at NUMBA_NUM_THREADS.
    ``environ`` defaults to ``os.environ``; ``explicit``: the count came from the option or
    the environment."""
    environ = os.environ if environ is None else environ
    explicit = True
    if option is not None:
        n, why = parse(option, "sph.threads"), "[sph] threads"
    elif environ.get(ENV, "").strip():
        text = environ[ENV].strip()
        n, why = parse(int(text) if text.isdigit() else text, ENV), f"${ENV}"
    elif particles is not None and particles < SERIAL_BELOW:
        explicit = False
        n, why = 1, f"{particles} particles < {SERIAL_BELOW}: serial"
    else:
        explicit = False
        cpus = os.sched_getaffinity(0) if affinity is None else affinity
        n, why = len(cpus), f"{len(cpus)} CPUs this process may use"
    cap = numba.config.NUMBA_NUM_THREADS
    if n > cap:
        n, why = cap, f"{why} ({n}), capped at NUMBA_NUM_THREADS = {cap}"
    return n, why, explicit


class Governor:
    """The live thread count of a run: a divisor of ``slots``, chosen by measured wall time
    per step when ``adaptive`` (see the module); ``clock`` [s] is time.perf_counter."""

    WINDOW = 0.1  # wall time of a measurement window [s] (a trial's: a quarter of it)
    MIN_STEPS = 2  # steps of a window, at least (of a trial: 1, whose step may take seconds)
    FIRST_PROBE, LAST_PROBE = 4, 128  # windows between trials of another count (the first: 1)
    MARGIN = 0.05  # a trial count must be this much faster (fraction of the step time)

    def __init__(self, slots: int, adaptive: bool = True, clock=time.perf_counter):
        self.slots = slots
        self.candidates = [d for d in range(slots, 0, -1) if slots % d == 0]
        self.adaptive = adaptive and len(self.candidates) > 1
        self.settled = self.threads = slots  # the kept count, and the count of this window
        self.interval, self.wait = self.FIRST_PROBE, 1
        self.pace = {}  # count -> wall time per step of its last window [s]
        self.steps = dict.fromkeys(self.candidates, 0)  # steps run at each count
        self.switches = 0
        self._upward = False  # the direction of the next trial
        self._confirm = None  # (count left, interval then) until the new count's first window ends
        self._clock, self._t0, self._n = clock, None, 0

    def started(self) -> None:
        """A step begins (at self.threads threads)."""
        if self._t0 is None:
            self._t0 = self._clock()

    def finished(self) -> None:
        """The step begun at :meth:`started` has ended."""
        self.steps[self.threads] += 1
        self._n += 1
        elapsed = self._clock() - self._t0
        trial = self.threads != self.settled
        if not self.adaptive or self._n < (1 if trial else self.MIN_STEPS) \
                or elapsed < (0.25 if trial else 1.0) * self.WINDOW:
            return
        self.pace[self.threads] = elapsed / self._n
        self._t0, self._n = None, 0
        if trial:  # a trial window ended: keep the faster
            if self.pace[self.threads] < (1.0 - self.MARGIN) * self.pace[self.settled]:
                self._confirm = (self.settled, self.interval)
                self.settled, self.interval = self.threads, self.FIRST_PROBE
                self.switches += 1
            else:
                self.interval = min(2 * self.interval, self.LAST_PROBE)
            self.threads, self.wait = self.settled, self.interval
            return
        if self._confirm is not None:  # the new count's first whole window confirms the trial or not
            left, interval = self._confirm
            self._confirm = None
            if self.pace[self.settled] > (1.0 + self.MARGIN) * self.pace[left]:
                self.settled = self.threads = left
                self.interval = self.wait = min(2 * interval, self.LAST_PROBE)
                self.switches += 1
                return
        self.wait -= 1
        if self.wait <= 0:
            self.threads = self._neighbour()

    def _neighbour(self) -> int:
        """The count to try next: one divisor up or down from the kept one, alternating."""
        k = self.candidates.index(self.settled)  # (descending)
        up, down = self.candidates[k - 1] if k > 0 else None, \
            self.candidates[k + 1] if k + 1 < len(self.candidates) else None
        self._upward = not self._upward
        if (self._upward and up is not None) or down is None:
            return up
        return down

    def summary(self) -> str:
        """The steps run at each count, for the run log."""
        total = max(1, sum(self.steps.values()))
        shares = ", ".join(f"{n} thread{'s' if n > 1 else ''} {100 * k / total:.0f} %"
                           for n, k in self.steps.items() if k)
        return f"{shares} of {total} steps" + (f" ({self.switches} switches)" if self.adaptive else "")
