"""How many numba threads an SPH run uses, and why.

The count is the number of CPUs this process may run on (``os.sched_getaffinity``: a
``taskset``, cgroup or job scheduler that grants fewer cores than the machine has is
respected), overridden by the scene's ``[sph] threads`` or, without it, by the environment
variable ``WECTOOL_THREADS``; never above ``numba.config.NUMBA_NUM_THREADS`` (the pool numba
starts). Below ``SERIAL_BELOW`` particles a run without an explicit count goes serial (a
parallel launch costs more than it saves there).

Importing ``wectool`` sets ``OMP_WAIT_POLICY=PASSIVE`` for this process unless the user set it
(before any parallel kernel loads numba's OpenMP layer): idle workers sleep instead of spinning,
so a thread that finishes its share of a parallel loop (numba's static partition) gives its core
back to the thread still working when another process holds one of the cores. The schedule stays
static, so a run at a given thread count sums its per-thread accumulators in the same order
every time (bit-identical checkpoint resumes).
"""

from __future__ import annotations

import os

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
           affinity=None) -> tuple[int, str]:
    """(threads, why) for a run: ``option`` (the scene's [sph] threads / Settings.threads),
    else $WECTOOL_THREADS, else 1 below SERIAL_BELOW ``particles``, else the CPUs of
    ``affinity`` (default: ``os.sched_getaffinity(0)``); capped at NUMBA_NUM_THREADS.
    ``environ`` defaults to ``os.environ``."""
    environ = os.environ if environ is None else environ
    if option is not None:
        n, why = parse(option, "sph.threads"), "[sph] threads"
    elif environ.get(ENV, "").strip():
        text = environ[ENV].strip()
        n, why = parse(int(text) if text.isdigit() else text, ENV), f"${ENV}"
    elif particles is not None and particles < SERIAL_BELOW:
        n, why = 1, f"{particles} particles < {SERIAL_BELOW}: serial"
    else:
        cpus = os.sched_getaffinity(0) if affinity is None else affinity
        n, why = len(cpus), f"{len(cpus)} CPUs this process may use"
    cap = numba.config.NUMBA_NUM_THREADS
    if n > cap:
        n, why = cap, f"{why} ({n}), capped at NUMBA_NUM_THREADS = {cap}"
    return n, why
