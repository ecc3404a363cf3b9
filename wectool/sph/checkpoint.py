"""Checkpoints of an SPH run: the full state in one HDF5 file, written atomically.

A checkpoint holds everything the next time step reads, so that a run restored from it
continues exactly as the uninterrupted run would (bit for bit with a fixed thread count;
see :func:`restore`):

    /particles   every field of :class:`particles.Particles` that is set (new optional
                 per-particle arrays are picked up without changes here), current order
    /arrays      the Simulation's numpy arrays (accelerations, density rates, mDBC
                 activity flags, ...)
    /view        the value arrays of the neighbour view (positions, velocities,
                 densities, pressures of real and halo entries after the last evaluation)
    /scalars     t, dt, dt_first, steps, evaluations, ... (the time-step history)
    /integrator  Verlet: v^{n-1}, rho^{n-1}, step count; symplectic: nothing
    /hooks/<k>   the state of every hook with a ``state()`` method (rigid bodies, piston
                 wavemaker with its absorption filters); damping zones are stateless
    /extra       the caller's state (e.g. the time-series recorder's next output time)

Nested dicts map to groups, arrays to datasets, numbers and strings to attributes, None
to nothing. The file is written under a temporary name, fsync'ed and renamed
(:func:`wectool.domain.atomicio.atomic_h5`): a run killed while writing keeps the previous one.

:class:`Checkpointer` writes at an interval of simulated and/or wall time and, when the
run receives SIGINT or SIGTERM, after the current step, then stops the run with
:class:`wectool.domain.errors.Interrupted`. A resumable record goes through a run callback whose
state travels in /extra (:class:`wectool.tanks.run.Recorder`); the ``output`` and
``snapshots`` writers of ``Simulation.run`` start afresh with each call. The SPH model has
no random state (irregular waves are drawn from the scene's seed when the tank is built).
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import numpy as np

from wectool.domain.atomicio import atomic_h5
from wectool.domain.errors import Interrupted, SceneError

FORMAT = "wectool-sph-checkpoint"
VERSION = 1


def _write(group, state: dict) -> None:
    for key, value in state.items():
        if value is None:
            continue
        if isinstance(value, dict):
            _write(group.create_group(key), value)
        elif isinstance(value, np.ndarray):
            group.create_dataset(key, data=value)
        elif isinstance(value, (bool, int, float, str, np.generic)):
            group.attrs[key] = value
        else:
            raise TypeError(f"checkpoint: cannot store {key!r} ({type(value).__name__})")


def _read_attrs(group) -> dict:
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in group.attrs.items()}


def _read(group) -> dict:
    import h5py

    out = _read_attrs(group)
    for k, v in group.items():
        out[k] = _read(v) if isinstance(v, h5py.Group) else v[()]
    return out


def hook_states(sim) -> dict:
    """{index: state} of the hooks that have one (``state()``), with their type names."""
    return {str(k): {"type": type(h).__name__, **h.state()} for k, h in enumerate(sim.hooks)
            if hasattr(h, "state")}


def save(sim, path, extra: dict | None = None) -> Path:
    """Write the full state of ``sim`` (and ``extra``) to ``path`` atomically."""
    state = sim.state()
    state["hooks"] = hook_states(sim)
    state["extra"] = extra or {}
    with atomic_h5(path) as f:
        f.attrs.update({"format": FORMAT, "version": VERSION, "t": float(sim.t),
                        "steps": int(sim.steps), "particles": int(sim.particles.n)})
        _write(f, state)
    return Path(path)


def load(path, full: bool = True) -> dict:
    """A checkpoint file as a nested dict (attributes: ``format``, ``t``, ...); with
    ``full=False`` only the attributes and /extra (cheap, for checks before a restore)."""
    import h5py

    path = Path(path)
    if not path.is_file():
        raise SceneError("--resume", f"no checkpoint {path} (nothing to resume: run without --resume)")
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise SceneError("--resume", f"{path} is not a wectool SPH checkpoint")
            if full:
                return _read(f)
            return {**_read_attrs(f), "extra": _read(f["extra"]) if "extra" in f else {}}
    except OSError as exc:
        raise SceneError("--resume", f"{path} cannot be read ({exc})") from None


def restore(sim, path) -> dict:
    """Put the state of checkpoint ``path`` into ``sim`` (a Simulation freshly built from
    the same case and settings) and return the checkpoint's ``extra`` dict.

    With the same slots (see :mod:`threads`) the restored run is bit-identical to the
    uninterrupted one (tests: the radiation tank with 1 slot, a 2D flume with 1 and 2):
    the state is in the order of the last pair-list build, whose positions it holds
    (``built_pos``): the stable cell sort of those leaves it in place, and the neighbour
    view and pair lists are rebuilt there with the same halos, then refilled with the
    saved values. However many threads run the slots, the sums are the same. With other
    slots the pair sums are added in another order (the per-slot partial sums), so the
    run differs from the uninterrupted one in the last bits from the first step on, as
    any two runs with different slots do.
    """
    state = load(path)
    saved_n = state["particles"]["rho"].shape[0]
    splits = sim.settings.axisymmetric and sim.settings.ring_split > 0.0  # the count grows
    if saved_n < sim.particles.n or (saved_n > sim.particles.n and not splits):
        raise SceneError("--resume", f"{path} holds {saved_n} particles; "
                         f"this run has {sim.particles.n}: the scene changed since the checkpoint")
    saved = state.get("hooks", {})
    for k, hook in enumerate(sim.hooks):
        if hasattr(hook, "state"):
            s = saved.get(str(k))
            if s is None or s["type"] != type(hook).__name__:
                raise SceneError("--resume", f"{path}: hook {k} ({type(hook).__name__}) has no saved "
                                 "state: the scene changed since the checkpoint")
    sim.restore(state)
    for k, hook in enumerate(sim.hooks):
        if hasattr(hook, "restore"):
            hook.restore(saved[str(k)])
    return state.get("extra", {})


class Checkpointer:
    """Writes checkpoints of a running Simulation to ``path``: every ``every`` seconds of
    simulated time and/or every ``wall_every`` seconds of wall time (None: not on that
    clock), and after the step during which SIGINT or SIGTERM arrived, after which the
    run stops with :class:`Interrupted` (a second signal interrupts at once).
    ``extra()`` returns the caller's state to store alongside (e.g. a recorder's)."""

    def __init__(self, path, every: float | None = None, wall_every: float | None = None, extra=None):
        self.path = Path(path)
        self.every, self.wall_every, self.extra = every, wall_every, extra
        self.requested = None
        self.written = None  # time [s] of the last checkpoint written
        self._handlers = {}

    def start(self, sim) -> None:
        """Start the clocks at the current time and catch SIGINT/SIGTERM (main thread only)."""
        self.next_t = sim.t + self.every if self.every else None
        self.next_wall = time.monotonic() + self.wall_every if self.wall_every else None
        self.requested = None
        import threading

        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._handlers[sig] = signal.signal(sig, self._on_signal)

    def stop(self) -> None:
        """Give the signals back to their previous handlers."""
        for sig, handler in self._handlers.items():
            signal.signal(sig, handler)
        self._handlers = {}

    def _on_signal(self, signum, frame) -> None:
        if self.requested is not None:  # second signal: stop now
            self.stop()
            raise KeyboardInterrupt
        self.requested = signum

    def due(self, sim) -> bool:
        return ((self.next_t is not None and sim.t >= self.next_t - 1e-12)
                or (self.next_wall is not None and time.monotonic() >= self.next_wall))

    def write(self, sim) -> Path:
        save(sim, self.path, self.extra() if self.extra is not None else None)
        self.written = sim.t
        if self.next_t is not None:
            while self.next_t <= sim.t + 1e-12:
                self.next_t += self.every
        if self.next_wall is not None:
            self.next_wall = time.monotonic() + self.wall_every
        return self.path

    def after_step(self, sim) -> None:
        """Called by Simulation.run after each step (and its callback)."""
        if self.requested is not None or self.due(sim):
            self.write(sim)
        if self.requested is not None:
            raise Interrupted(self.requested, sim.t, self.path)


def attrs_state(obj, names) -> dict:
    """{name: value} of the attributes ``names`` of ``obj`` (arrays copied), for hooks'
    ``state()`` (missing or None: left out)."""
    return {n: (v.copy() if isinstance(v, np.ndarray) else v) for n in names
            if (v := getattr(obj, n, None)) is not None}


def attrs_restore(obj, state: dict, names) -> None:
    """Set the attributes ``names`` of ``obj`` from ``state`` (absent: None)."""
    for n in names:
        v = state.get(n)
        setattr(obj, n, np.array(v) if isinstance(v, np.ndarray) else v)
