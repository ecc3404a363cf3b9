"""The SPH run: a time step as a short sequence of named kernels.

    step:  neighbour cells (displacement check; past the skin: sort by cell, halos, cell
           starts, pair lists, see pairlist)
           evaluate  = refresh view -> boundary update (mDBC) -> interactions -> forces
           integrate (symplectic: predict, hooks, neighbour cells, evaluate, correct;
           Verlet: one update)
           hooks (moving boundaries, bodies, damping zones) -> particle shifting (if on, see
           shifting) -> ring splitting, neighbour cells, ring-mass exchange (axisymmetric)
           -> stability checks -> evaluate

Hooks are callables ``hook(sim, t, dt)`` run after every position update (also after the
symplectic predictor, at t + dt/2); they may read ``sim.forces`` (fluid force [N] on
each boundary group from the last evaluation) and move boundary particles. This is where
prescribed motion, wavemakers, floating bodies and damping zones plug in.
"""

from __future__ import annotations

import time
from contextlib import contextmanager

import numba
import numpy as np

from wectool.domain.errors import SceneError
from wectool.sph.axisymmetric import ring_masses
from wectool.sph.boundaries import mdbc_density
from wectool.sph.generator import Case
from wectool.sph.gpu.resident import Resident
from wectool.sph.integrators import Symplectic, Verlet, cfl_dt, cfl_limit
from wectool.sph.neighbours import CellGrid, Symmetry, build, sort_particles
from wectool.sph.output import KINDS, SeriesWriter, sample, write_snapshot_h5, write_vtu
from wectool.sph.pairlist import drift, pair_lists, slot_rows, target_slots
from wectool.sph.particles import append_copies, take_columns
from wectool.sph.physics import RMIN, UNWEIGHTED, constants, group_sums, interact, pressure, refresh_density
from wectool.sph.ringexchange import exchange_ring_mass
from wectool.sph.ringsplit import split_heavy_rings
from wectool.sph.settings import Settings
from wectool.sph.shifting import shift_particles
from wectool.sph.stability import check_fixed_dt, check_step
from wectool.sph.threads import Governor, choose


class Simulation:
    """A WCSPH simulation of a :class:`Case` with :class:`Settings`.

    ``domain``: (lo, hi) box [m] the particles must stay in (default: the particles'
    bounding box, widened by 4h and, upwards, by the fluid height). ``periodic`` and
    ``symmetry`` take :class:`neighbours.Periodic` / :class:`neighbours.Symmetry` planes
    (fluid particles that cross a symmetry plane are reflected back). An axisymmetric run
    (``settings.axisymmetric``, see :mod:`axisymmetric`) has x = r > 0 and its axis x = 0
    as a mirror plane (added if not given).

    With the CUDA backend the particle state lives on the device between steps
    (``device``, :mod:`gpu.launch`): the :class:`gpu.resident.Resident` attributes below
    copy it back when they are read.
    """

    particles, ace, drho, viscmax, nfluid = Resident(), Resident(), Resident(), Resident(), Resident()
    integrator, neighbours = Resident(), Resident()

    def __init__(self, case: Case, settings: Settings, *, domain=None, periodic=(), symmetry=(),
                 hooks=(), probes=()):
        if case.dim != settings.dim or abs(case.dp - settings.dp) > 1e-12 * settings.dp:
            raise SceneError("sph.dp", f"the case was built with dim={case.dim}, dp={case.dp:g}; "
                             f"the settings say dim={settings.dim}, dp={settings.dp:g}")
        self.settings, self.case = settings, case
        s = settings
        self.c0 = s.sound_speed(case.fluid_height())
        self.cst = constants(s, self.c0)
        self.particles = case.particles(s.rho0, self.c0, s.gravity)
        self.group_ids = case.group_ids
        self.periodic, self.symmetry = list(periodic), list(symmetry)
        self.r_min = float(self.cst[RMIN]) if s.axisymmetric else 0.0  # see axisymmetric
        if s.axisymmetric:
            self.particles.r0 = self.particles.pos[0].copy()
            if not any(sp.axis == 0 and sp.position == 0.0 for sp in self.symmetry):
                self.symmetry.append(Symmetry(0, 0.0, 1))
        self._check_planes()
        self.hooks, self.probes = list(hooks), list(probes)
        self.grid = CellGrid.around(*self._domain(domain), s.h, s.cell_reach, s.dim)
        self.skin = s.neighbour_skin * 2.0 * s.h  # pair-list skin [m] (see pairlist)
        self.built_pos, self.built_ghosts = np.empty((3, 0)), np.empty((3, 0))  # at the build
        self.integrator = Symplectic(self.particles.n) if s.integrator == "symplectic" \
            else Verlet(self.particles.n, s.verlet_every)
        n = self.particles.n
        self.ace, self.drho = np.zeros((3, n)), np.zeros(n)
        self.viscmax, self.nfluid = np.zeros(n), np.ones(n, np.int64)
        self.shift_grad, self.shift_divr = np.zeros((3, 0)), np.zeros(0)  # see shifting
        self._slot_sums, self._slot_gradients = np.empty((0, 0, 8)), np.empty((0, 0, 4))  # see physics.interact
        m = n if s.axisymmetric else 0
        self.ring_rate, self.ring_momentum = np.zeros(m), np.zeros((3, m))  # see ringexchange
        self.gravity = np.array([0.0, 0.0, -s.gravity])
        self.t, self.dt, self.dt_first = 0.0, 0.0, 0.0
        self.steps = self.evaluations = self.outside = 0
        self.forces = {}
        self.settled_forces = {}  # mean load at rest after settle()
        self.wall_time = 0.0
        slots, self.threads_reason, explicit = choose(s.threads, n)  # the run's slots, and why
        self.governor = Governor(slots, adaptive=not explicit)  # the live count (see threads)
        self.device = None  # the CUDA backend's arrays (gpu.launch.DeviceRun), made at its first evaluation
        with self.live_threads():
            self._neighbour_cells()
            self._evaluate()

    # -- the step, as named kernels -------------------------------------------------------

    def step(self) -> float:
        """Advance one time step; returns dt [s]."""
        with self.live_threads():
            self.governor.started()
            dt = self._step()
            self.governor.finished()
            return dt

    def _step(self) -> float:
        if self.device is not None:  # the CUDA backend: the same step on the device-resident state
            return self.device.step(self)
        t0 = time.perf_counter()
        self.dt = self._time_step()
        dt, p, rho0 = self.dt, self.particles, self.settings.rho0
        if isinstance(self.integrator, Symplectic):
            self.integrator.predict(p, self.ace, self.drho, dt, rho0)
            self._run_hooks(self.t + 0.5 * dt, 0.5 * dt)
            self._neighbour_cells()
            self._evaluate(corrector=True)
            self.integrator.correct(p, self.ace, self.drho, dt, rho0)
        else:
            self.integrator.step(p, self.ace, self.drho, dt, rho0)
        self.t += dt
        self.steps += 1
        self._run_hooks(self.t, dt)
        if self.settings.shifting > 0.0:
            shift_particles(self, dt)
        self._wrap_periodic()
        self._reflect_symmetry()
        if self.settings.axisymmetric and self.settings.ring_split > 0.0:
            split_heavy_rings(self)
        self._neighbour_cells()
        if self.settings.axisymmetric and self.settings.ring_diffusion > 0.0:
            exchange_ring_mass(self)
        check_step(self)
        self._evaluate()
        self.wall_time += time.perf_counter() - t0
        return dt

    @property
    def threads(self) -> int:
        """The run's slots: the most threads it runs on (see :mod:`threads`)."""
        return self.governor.slots

    @contextmanager
    def live_threads(self):
        """Run the enclosed kernels on the governor's live count of numba threads, as the step
        runs its own. Kernels launched between steps (probes, output) use it too: when another
        process takes a core and the step runs on fewer threads, a region on more wakes a
        thread onto the busy core and waits for it, for longer than the step itself takes."""
        before = numba.get_num_threads()
        numba.set_num_threads(self.governor.threads)
        try:
            yield
        finally:
            numba.set_num_threads(before)

    GROWN = ("ace", "drho", "viscmax", "nfluid", "ring_rate", "ring_momentum")  # per particle

    def grow(self, parents) -> None:
        """Particles were appended to the state as copies of ``parents`` (ring splitting):
        the run's per-particle arrays and the integrator's grow with them."""
        for name in self.GROWN:
            setattr(self, name, append_copies(getattr(self, name), parents))
        self.integrator.grow(parents)

    def _neighbour_cells(self) -> None:
        """Keep the neighbour view and its pair lists while they hold every pair within 2h
        (d + max(d, g) <= skin, d and g the largest displacement of a particle and of a
        ghost node since their build, see :mod:`pairlist`; the particle count is the same),
        else rebuild them; count the particles outside the grid."""
        if self.device is not None:  # the CUDA backend: the check on the device
            moved, ghosts, self.outside = self.device.drift(self)
            if moved + max(moved, ghosts) <= self.skin:
                return
            self.device.rebuilds += 1
        elif self.built_pos.shape == self.particles.pos.shape:
            p = self.particles
            moved, ghosts, self.outside = drift(p.pos, self.built_pos, p.ghost, self.built_ghosts,
                                                p.nb, *self.grid.args()[:-1])
            if moved + max(moved, ghosts) <= self.skin:
                return
        self._rebuild()

    def _rebuild(self, at=None) -> None:
        """Sort the state by cell, build the neighbour view and its pair lists. ``at``: the
        (positions, ghost nodes) of the last build of a restored state, whose order is that
        build's sorted order: the view and lists are rebuilt there, as they were."""
        p, s = self.particles, self.settings
        now = None
        if at is not None:
            now = p.pos.copy()
            p.pos[...] = at[0]
        self.outside, perm, start = sort_particles(p, self.grid)
        self.nfluid = self.nfluid[perm]  # the mDBC activity flags carry over
        self.integrator.permute(perm)
        self._group_index = {}
        self.neighbours = nl = build(p, self.grid, s.h, start, self.periodic, self.symmetry,
                                     self.r_min, self.skin)
        self.built_pos = p.pos.copy()
        self.built_ghosts = p.pos[:, :p.nb] + p.ghost[:, :p.nb] if at is None \
            else take_columns(at[1], perm[:p.nb])
        if s.backend == "cpu":  # (the CUDA backend sorts the view into cells on the device)
            nl.pairs, nl.ghost_pairs = pair_lists(nl, p.n, p.nb, 2.0 * s.h + self.skin,
                                                  self.built_ghosts if s.boundary == "mdbc" else None)
            nl.slots = target_slots(nl.pairs[0], self.governor.slots)
            nl.slot_rows = slot_rows(*nl.pairs, nl.slots, nl.src, p.nb, p.n)
        if now is not None:
            p.pos[...] = take_columns(now, perm)
            nl.refresh(p)

    def cell_slack(self) -> float:
        """How far [m] a particle may now lie from the cell it is sorted in (its displacement
        since the last sort): a cell search widens its strips by this much."""
        p, n = self.particles, self.built_pos.shape[1]
        pos = p.pos if n == p.n else np.ascontiguousarray(p.pos[:, :n])
        return drift(pos, self.built_pos, p.ghost, self.built_ghosts, 0, *self.grid.args()[:-1])[0]

    def _evaluate(self, corrector: bool = False) -> None:
        """Forces at the current state: the evaluation of the settings' backend (view
        refresh, boundary update, interactions, group forces, gravity). The symplectic
        corrector's evaluation (``corrector``) keeps the predictor's mDBC boundary densities
        (advanced by their continuity rate) unless ``settings.mdbc_corrector``. With
        shifting, the evaluation whose view the step's shift reads (the corrector's, or
        the Verlet step's), and any while none is held for the current particles, also
        gives the concentration gradient (shift_grad, shift_divr)."""
        s = self.settings
        gradient = s.shifting > 0.0 and (corrector or not isinstance(self.integrator, Symplectic)
                                         or self.shift_divr.shape[0] != self.particles.n - self.particles.nb)
        self.PAIR_LOOPS[s.backend](self, s.boundary == "mdbc" and (s.mdbc_corrector or not corrector), gradient)
        self.evaluations += 1

    def _pair_loops_cpu(self, mdbc: bool, gradient: bool) -> None:
        """The CPU backend's launches (numba, prange over the slots): the neighbour view's
        kinematics, densities and pressures, the mDBC boundary densities (if ``mdbc``), the
        interactions into ace, drho, viscmax and nfluid (and, if ``gradient``, the
        concentration gradient into shift_grad, shift_divr); then the group forces and
        gravity."""
        p, nl, cst = self.particles, self.neighbours, self.cst
        if gradient and self.shift_divr.shape[0] != p.n - p.nb:
            self.shift_grad, self.shift_divr = np.zeros((3, p.n - p.nb)), np.zeros(p.n - p.nb)
        slots = nl.slots.shape[0] - 1
        if self._slot_sums.shape[:2] != (slots, p.n):  # the interactions' per-slot scratch
            self._slot_sums = np.empty((slots, p.n, 8))
        rows = p.n - p.nb if gradient else 0
        if self._slot_gradients.shape[0] != slots or (gradient and self._slot_gradients.shape[1] != rows):
            self._slot_gradients = np.empty((slots, rows, 4))
        nl.refresh(p)
        refresh_density(nl, p.rho, cst)
        if mdbc:
            mdbc_density(p.pos, p.ghost, self.nfluid > 0, p.nb, nl.pos, nl.rho, nl.w,
                         *nl.ghost_pairs, cst, self.settings.dim, p.rho)
            refresh_density(nl, p.rho, cst, boundary_only=True)
        interact(p.pos, p.vel, p.rho, p.nb, nl.pos, nl.vel, nl.rho, nl.p, nl.w, nl.src, nl.flip,
                 nl.shift, nl.fluid_halos, *nl.pairs, cst, nl.slots, nl.slot_rows, self._slot_sums,
                 self._slot_gradients, self.ace, self.drho, self.viscmax, self.nfluid, gradient, self.shift_grad,
                 self.shift_divr)
        self.forces = self._group_forces()
        self.ace[:, p.nb:] += self.gravity[:, None]

    def _pair_loops_cuda(self, mdbc: bool, gradient: bool) -> None:
        """The CUDA backend's launches (:mod:`gpu.launch`): the same loops on the device, one
        thread per target gathering over a cell sort of the neighbour view made there, and
        the group sums; the state stays on the device."""
        if self.device is None:
            from wectool.sph.gpu.launch import DeviceRun

            self.device = DeviceRun(self)
        self.device.evaluate(self, mdbc)

    def _refresh_view(self) -> None:
        """The host's neighbour view from the host state (the CUDA backend's copy back)."""
        p, nl = vars(self)["particles"], vars(self)["neighbours"]
        nl.refresh(p)
        refresh_density(nl, p.rho, self.cst)

    PAIR_LOOPS = {"cpu": _pair_loops_cpu, "cuda": _pair_loops_cuda}  # Settings.backend -> its evaluation

    def _time_step(self) -> float:
        s = self.settings
        if self.device is not None:  # the CUDA backend: the maxima reduced on the device
            dt_cfl = cfl_limit(*self.device.cfl(), s.h, self.c0, s.cfl)
        else:
            nb = self.particles.nb
            dt_cfl = cfl_dt(self.ace[:, nb:], self.viscmax[nb:], s.h, self.c0, s.cfl)
        if s.dt is not None:
            if s.strict_cfl:
                check_fixed_dt(s.dt, dt_cfl, self.t, self.steps)
            dt_cfl = s.dt
        if self.steps == 0:
            self.dt_first = dt_cfl
        return dt_cfl

    def _group_forces(self) -> dict:
        """Fluid force [N] on each boundary group: sum of mass*dv/dt over its particles (ring
        masses in an axisymmetric run, whose radial components cancel: x is set to 0)."""
        p = self.particles
        ng = len(self.group_ids) + 1
        if self.settings.axisymmetric:
            m = ring_masses(p, p.nb)  # boundary particles only: every evaluation
            f = group_sums(p.group, self.ace, p.nb, ng, m)
            f[0] = 0.0
            return {name: f[:, k] for name, k in self.group_ids.items()}
        f = group_sums(p.group, self.ace, p.nb, ng, UNWEIGHTED)
        return {name: p.mass * f[:, k] for name, k in self.group_ids.items()}

    def _run_hooks(self, t: float, dt: float) -> None:
        for hook in self.hooks:
            hook(self, t, dt)

    def _wrap_periodic(self) -> None:
        p = self.particles
        for pl in self.periodic:
            x = p.pos[pl.axis, p.nb:]
            x[:] = pl.lo + np.mod(x - pl.lo, pl.hi - pl.lo)

    def _reflect_symmetry(self) -> None:
        """A fluid particle that crossed a symmetry plane comes back as its mirror image."""
        p = self.particles
        for sp in self.symmetry:
            x = p.pos[sp.axis, p.nb:]
            crossed = np.flatnonzero(sp.side * (x - sp.position) < 0.0)
            if crossed.size:
                idx = crossed + p.nb
                p.pos[sp.axis, idx] = 2.0 * sp.position - p.pos[sp.axis, idx]
                p.vel[sp.axis, idx] = -p.vel[sp.axis, idx]

    def _check_planes(self) -> None:
        pos = self.particles.pos
        for pl in self.periodic:
            x = pos[pl.axis]
            if x.min() < pl.lo or x.max() >= pl.hi:
                raise SceneError("periodic", f"axis {pl.axis}: particles span [{x.min():.4g}, "
                                 f"{x.max():.4g}] m, outside the period [{pl.lo:g}, {pl.hi:g}) m")
        for sp in self.symmetry:
            d = sp.side * (pos[sp.axis] - sp.position)
            if d.min() <= 0:
                raise SceneError("symmetry", f"axis {sp.axis}: particles on both sides of the "
                                 f"plane at {sp.position:g} m; keep only the side {sp.side:+d}")

    def _domain(self, domain):
        if domain is not None:
            return domain
        s, pos = self.settings, self.particles.pos
        lo, hi = pos.min(axis=1) - 4 * s.h, pos.max(axis=1) + 4 * s.h
        hi[2] += self.case.fluid_height()
        return lo, hi

    def settle(self, duration: float, rate: float = 10.0) -> None:
        """Relax the initial state at rest: advance ``duration`` [s] with every boundary held
        in place (no hooks: bodies, wavemakers and damping zones are off) and the fluid
        velocity damped at ``rate`` [1/s] each step, then zero the fluid velocity and reset
        the clock to t = 0 (the work counters keep counting). This removes the start-up
        transient of a lattice that does not fit a sloped or curved wall: without it the
        fluid at a float's waterline moves at 0.12 m/s 0.1 s after the start (dp = 0.05 m),
        and the waves it sends out take seconds to die.

        ``settled_forces``: the mean fluid force [N] on each boundary group over the last
        quarter of the settling (the water's acoustic ringing averaged out), the load that
        a body held at its design position carries at rest (:meth:`RigidBody.trim_to`)."""
        hooks, self.hooks = self.hooks, []
        sums, weight = {}, 0.0
        try:
            while self.t < duration - 1e-12:
                dt = self.step()
                if self.device is not None:  # (the CUDA backend: on the device)
                    self.device.scale_fluid_velocity(self, max(0.0, 1.0 - rate * dt))
                else:
                    self.particles.vel[:, self.particles.nb:] *= max(0.0, 1.0 - rate * dt)
                if self.t > 0.75 * duration:
                    for name, f in self.forces.items():
                        sums[name] = sums.get(name, 0.0) + dt * f
                    weight += dt
        finally:
            self.hooks = hooks
        self.settled_forces = {name: f / weight for name, f in sums.items()}
        self.particles.vel[:, self.particles.nb:] = 0.0
        self.t = 0.0
        with self.live_threads():
            self._evaluate()

    # -- queries --------------------------------------------------------------------------

    def group_index(self, group) -> np.ndarray:
        """Indices (current order) of a boundary group, by id or name."""
        gid = self.group_ids[group] if isinstance(group, str) else group
        if gid not in self._group_index:
            self._group_index[gid] = self.particles.in_group(gid)
        return self._group_index[gid]

    def pressure(self) -> np.ndarray:
        return pressure(self.particles.rho, self.settings, self.c0)

    def sample(self) -> dict:
        """Probe values and group forces now."""
        values = sample(self, self.probes)
        values.update({f"force/{k}": v for k, v in self.forces.items()})
        return values

    @property
    def particle_evaluations(self) -> int:
        return self.evaluations * self.n

    @property
    def n(self) -> int:
        """The particle count (read without copying a device-resident state back)."""
        return vars(self)["particles"].n

    # -- the run --------------------------------------------------------------------------

    def run(self, t_end: float, *, output=None, every: float | None = None,
            snapshots=None, snapshot_every: float | None = None, progress: bool = True,
            callback=None, checkpoint=None) -> "Simulation":
        """Advance to ``t_end`` [s]. Writes probe/force time series to ``output`` (HDF5)
        every ``every`` seconds, particle snapshots to ``snapshots`` (a path stem: .h5
        and numbered .vtu files) every ``snapshot_every`` seconds; ``callback(sim)`` is
        called after each step. ``checkpoint``: a :class:`checkpoint.Checkpointer`, which
        saves the state after the callback at its interval and, on SIGINT/SIGTERM, saves
        it and stops the run with :class:`checkpoint.Interrupted`."""
        writer = None
        if output is not None:
            widths = {pr.name: KINDS[pr.kind] for pr in self.probes}
            widths.update({f"force/{k}": 3 for k in self.group_ids})
            writer = SeriesWriter(output, widths, {"dp": self.settings.dp, "c0": self.c0})
        bar = _progress(self, t_end) if progress else None
        next_out, next_snap, n_snap = self.t, self.t, 0
        ev0, wall0 = self.particle_evaluations, self.wall_time
        try:
            if checkpoint is not None:
                checkpoint.start(self)
            while self.t < t_end - 1e-12:
                if writer is not None and self.t >= next_out - 1e-12:
                    writer.append(self.t, self.sample())
                    next_out += every or 0.0
                if snapshots is not None and self.t >= next_snap - 1e-12:
                    write_snapshot_h5(f"{snapshots}.h5", self)
                    write_vtu(f"{snapshots}_{n_snap:04d}.vtu", self)
                    n_snap += 1
                    next_snap += snapshot_every or t_end
                dt = self.step()
                if callback is not None:
                    callback(self)
                if checkpoint is not None:
                    checkpoint.after_step(self)
                if bar is not None:
                    rate = (self.particle_evaluations - ev0) / max(self.wall_time - wall0, 1e-9)
                    bar.set_postfix_str(f"t={self.t:.4f}s dt={dt:.2e}s n={self.n} "
                                        f"{rate / self.settings.evaluations_per_step:.3g} "
                                        "particle-steps/s", refresh=False)
                    bar.update(dt)
            if writer is not None:
                writer.append(self.t, self.sample())
        finally:
            if checkpoint is not None:
                checkpoint.stop()
            if writer is not None:
                writer.close()
            if bar is not None:
                bar.close()
        return self

    # -- checkpoints (wectool.sph.checkpoint) --------------------------------------------

    SCRATCH = ("_slot_sums", "_slot_gradients")  # evaluation scratch: not checkpointed
    VIEW_STRUCTURE = ("src", "flip", "shift", "start", "slots", "slot_rows")  # rebuilt identically from the state

    def state(self) -> dict:
        """The dynamic state after a step: every set field of the particles, the run's
        numpy arrays, the neighbour view's values, the time-step counters and the
        integrator's state (the hooks' states are added by :mod:`checkpoint`)."""
        from dataclasses import fields

        p, nl = self.particles, self.neighbours
        return {"particles": {f.name: getattr(p, f.name) for f in fields(p)},
                "arrays": {k: v for k, v in vars(self).items() if isinstance(v, np.ndarray) and k not in self.SCRATCH},
                "view": {f.name: getattr(nl, f.name) for f in fields(nl) if f.name not in
                         self.VIEW_STRUCTURE and isinstance(getattr(nl, f.name), np.ndarray)},
                "scalars": {k: getattr(self, k) for k in ("t", "dt", "dt_first", "steps",
                                                          "evaluations", "wall_time")},
                "integrator": self.integrator.state()}

    def restore(self, state: dict) -> None:
        """Set the state of :meth:`state` (a run built from the same case and settings):
        the neighbour view and pair lists are rebuilt as they were built last (at the saved
        ``built_pos``), then the view is refilled with the saved values."""
        n_built = self.particles.n
        for name, value in state["particles"].items():
            setattr(self.particles, name, np.array(value) if isinstance(value, np.ndarray) else value)
        for name, value in state["arrays"].items():
            setattr(self, name, np.array(value))
        for name, value in state["scalars"].items():
            setattr(self, name, value)
        if self.particles.n > n_built:  # rings were split (ringsplit): scratch for the count
            self.integrator.grow(np.zeros(self.particles.n - n_built, np.int64))
        self.integrator.restore(state["integrator"])
        # the view and pair lists as built at the last build (older checkpoints: at this state)
        at = (self.built_pos, self.built_ghosts) if "built_pos" in state["arrays"] else None
        with self.live_threads():
            self._rebuild(at)
        entries = self.neighbours.src.shape[0]
        for name, value in state["view"].items():
            if value.shape[-1] not in (1, entries):  # (the 3D runs' unused weights have 1)
                raise SceneError("--resume", f"the saved neighbour view has {value.shape[-1]} entries, this "
                                 f"build makes {entries} from the same state: the checkpoint was written "
                                 "by another version of wectool")
            view = getattr(self.neighbours, name)
            if view.shape == value.shape:
                view[...] = value  # in place: an aliased view shares the particle arrays
            else:
                setattr(self.neighbours, name, np.array(value))
        self.forces = self._group_forces()


def _progress(sim, t_end):
    from tqdm import tqdm

    return tqdm(total=t_end - sim.t, unit="s sim", bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} "
                "[{elapsed}<{remaining}, {postfix}]", mininterval=1.0)
