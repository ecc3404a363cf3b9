"""Run health: named diagnoses that stop the run with what happened, where, when and what
to change.

Checked after every step (one cheap reduction over the fluid; the offending particle is
located only when a check fails):

- :class:`NonFiniteState`: a fluid velocity or density is NaN or infinite;
- :class:`DensityOutOfBounds`: a fluid density left ``Settings.rho_bounds``*rho0 (default
  0.8-1.2 rho0; DualSPHysics' RhopOut is 700-1300 kg/m^3). The Tait equation
  p = B((rho/rho0)^7 - 1) makes 1.2 rho0 a pressure of 2.6 rho0 c0^2 / 7: a density
  that far out is a blow-up or a gap opening at a wall, not hydrostatics
  (rho/rho0 - 1 ~ g*depth/c0^2 = 1/coefsound^2 at the floor);
- :class:`SoundSpeedExceeded`: a fluid speed above c0 (weak compressibility needs |v| < c0/10);
- :class:`ParticleLeftDomain`: particles outside the simulation box;
- :class:`TimeStepCollapse`: dt below ``Settings.dt_collapse`` times the first step's;
- :class:`CFLExceeded`: a fixed time step above the CFL limit (``strict_cfl``).

:class:`BodyLeftTank` is raised by a floating body (:mod:`bodies`) whose particles leave
the simulation box. Each is an :class:`~wectool.domain.errors.InstabilityError` (``cause``
the short tag, ``advice`` the fix) carrying ``t`` [s], ``step`` and ``where`` (particle id
or body name and position [m]). A target wave beyond the breaking limit is refused by the
wavemaker itself (:func:`wectool.sph.wavetheory.check_breaking`).

During the run a wavemaker watches its own surface gauge (:class:`BreakingWatch`) and warns
once with :class:`PaddleWaveBreaking` (a RuntimeWarning: the run goes on) when a wave there
is higher than Miche's limit H = 0.142 tanh(kh) L of its own period (Miche 1944), or the
surface there overturns (water over air in the gauge's column): reflections from the far
end, the absorption correction, wave groups or the ramp can make a wave the target check
did not see.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from wectool.domain.errors import InstabilityError
from wectool.domain.waves import wavenumber
from wectool.sph.wavetheory import MICHE

ADVICE_DT = ("Use a smaller time step (leave dt unset for the CFL-controlled variable step) "
             "or a smaller cfl.")
ADVICE_DP = ("Refine dp (features must span several particles), lower the CFL number, or raise "
             "coefsound if the flow is faster than about c0/10.")


class Diagnosis(InstabilityError):
    """An :class:`InstabilityError` with when (``t`` [s], ``step``) and where (``where``: a
    particle id or body name with its position [m], or None)."""

    cause = "instability"

    def __init__(self, message: str, advice: str, *, t: float, step: int, where: str | None = None):
        self.message, self.t, self.step, self.where = message, float(t), int(step), where
        at = f" at t = {t:.4g} s (step {step})" + (f", {where}" if where else "")
        super().__init__(self.cause, message + at + ".", advice)

    def __reduce__(self):  # picklable (a run in a worker process reports it to its parent)
        return _rebuild, (type(self), self.message, self.advice, self.t, self.step, self.where)


def _rebuild(cls, message, advice, t, step, where):
    return cls(message, advice, t=t, step=step, where=where)


class NonFiniteState(Diagnosis):
    cause = "nan"


class DensityOutOfBounds(Diagnosis):
    cause = "density"


class SoundSpeedExceeded(Diagnosis):
    cause = "velocity"


class ParticleLeftDomain(Diagnosis):
    cause = "domain"


class TimeStepCollapse(Diagnosis):
    cause = "dt"


class CFLExceeded(Diagnosis):
    cause = "cfl"


class BodyLeftTank(Diagnosis):
    cause = "body"


@njit(cache=True, inline="always")
def particle_health(i, vel, rho):
    """(whether particle i's speed and density are finite, its speed^2 [m^2/s^2]); the CPU
    reduction (:func:`fluid_extremes`) and the CUDA kernel share it."""
    v2 = vel[0, i] ** 2 + vel[1, i] ** 2 + vel[2, i] ** 2
    return math.isfinite(v2) and math.isfinite(rho[i]), v2


@njit(cache=True, parallel=True)
def fluid_extremes(vel, rho, nb):
    """(number of non-finite values, max speed^2, min rho, max rho) over the fluid."""
    bad = 0
    v2max = 0.0
    rmin = math.inf
    rmax = -math.inf
    for i in prange(nb, rho.shape[0]):
        finite, v2 = particle_health(i, vel, rho)
        if not finite:
            bad += 1
        else:
            v2max = max(v2max, v2)
            rmin = min(rmin, rho[i])
            rmax = max(rmax, rho[i])
    return bad, v2max, rmin, rmax


def particle_at(p, i: int) -> str:
    """'fluid particle <id> at (x, y, z) m' for state column i."""
    return f"fluid particle {int(p.ids[i])} at {np.round(p.pos[:, i], 4).tolist()} m"


def check_step(sim, extremes=None) -> None:
    """Raise the :class:`Diagnosis` of the first check the state after a step fails;
    ``extremes``: :func:`fluid_extremes` of the state where the caller reduced it (the CUDA
    backend; the particles are read back only to name the culprit)."""
    s, t, n = sim.settings, sim.t, sim.steps
    if extremes is None:
        extremes = fluid_extremes(sim.particles.vel, sim.particles.rho, sim.particles.nb)
    bad, v2max, rmin, rmax = extremes
    lo, hi = s.rho_bounds
    p = sim.particles if bad or rmin < lo * s.rho0 or rmax > hi * s.rho0 or math.sqrt(v2max) > sim.c0 else None
    if bad:
        i = p.nb + int(np.flatnonzero(~(np.isfinite(p.rho[p.nb:]) & np.isfinite(p.vel[:, p.nb:]).all(axis=0)))[0])
        raise NonFiniteState(f"{bad} fluid particles have non-finite velocity or density", ADVICE_DT,
                             t=t, step=n, where=particle_at(p, i))
    if rmin < lo * s.rho0 or rmax > hi * s.rho0:
        fluid = p.rho[p.nb:]
        i = p.nb + int(np.argmin(fluid) if rmin < lo * s.rho0 else np.argmax(fluid))
        raise DensityOutOfBounds(
            f"fluid density {p.rho[i]:.1f} kg/m^3 outside rho_bounds [{lo * s.rho0:.0f}, {hi * s.rho0:.0f}] "
            f"(dt = {sim.dt:.3g} s, c0 = {sim.c0:.3g} m/s)",
            "A blow-up or a gap at a wall, not a physical density. " + ADVICE_DT + " Refine dp, lower the wave "
            f"height or the body's speed, or raise coefsound (now {s.coefsound:g}; DualSPHysics uses 20). "
            f"If the run is healthy and only the bound is tight, widen Settings.rho_bounds (now {tuple(s.rho_bounds)}; "
            "DualSPHysics' RhopOut is 0.7-1.3).", t=t, step=n, where=particle_at(p, i))
    if math.sqrt(v2max) > sim.c0:
        v = np.sum(p.vel[:, p.nb:] ** 2, axis=0)
        raise SoundSpeedExceeded(
            f"a fluid particle reached {math.sqrt(v2max):.3g} m/s, above the sound speed c0 = {sim.c0:.3g} m/s",
            ADVICE_DT + " " + ADVICE_DP, t=t, step=n, where=particle_at(p, p.nb + int(np.argmax(v))))
    if sim.outside:
        raise ParticleLeftDomain(
            f"{sim.outside} particles left the domain {sim.grid.lo.round(4).tolist()} - "
            f"{sim.grid.hi.round(4).tolist()} m",
            "Enlarge the domain (Simulation(domain=...)) if the flow really goes there; "
            "otherwise this is a blow-up: " + ADVICE_DT, t=t, step=n)
    if sim.dt < s.dt_collapse * sim.dt_first:
        raise TimeStepCollapse(
            f"the time step collapsed to {sim.dt:.3g} s ({sim.dt / sim.dt_first:.2g} of the first, "
            f"{sim.dt_first:.3g} s; Settings.dt_collapse = {s.dt_collapse:g})",
            "Something accelerates without bound (a jet, a particle squeezed against a wall, a body "
            "slamming): " + ADVICE_DP, t=t, step=n)


def check_fixed_dt(dt: float, dt_cfl: float, t: float, step: int = 0) -> None:
    """A fixed time step must not exceed the CFL limit."""
    if dt > dt_cfl:
        raise CFLExceeded(f"the fixed time step dt = {dt:.3g} s exceeds the CFL limit {dt_cfl:.3g} s",
                          f"Use dt <= {dt_cfl:.3g} s, or leave dt unset for the variable step.", t=t, step=step)


def check_body_inside(sim, name: str, lo, hi, center) -> None:
    """Raise :class:`BodyLeftTank` if a body's box [lo, hi] [m] (its particles' extent)
    leaves the simulation box; ``center``: its CoG [m], for the message."""
    glo, ghi = sim.grid.lo, sim.grid.hi
    axes = [0, 2] if sim.settings.dim == 2 else [0, 1, 2]
    if np.any(lo[axes] < glo[axes]) or np.any(hi[axes] > ghi[axes]):
        raise BodyLeftTank(
            f"body {name!r} (extent {np.round(lo, 4).tolist()} - {np.round(hi, 4).tolist()} m) left the domain "
            f"{glo.round(4).tolist()} - {ghi.round(4).tolist()} m",
            "Check its mass against its buoyancy (a body much lighter than the water it displaces jumps "
            "out, a heavier one sinks), its external and PTO forces, its DOF locks and its initial offset; "
            "enlarge the domain (Simulation(domain=...)) if it really goes there.",
            t=sim.t, step=sim.steps, where=f"CoG at {np.round(center, 4).tolist()} m")


class PaddleWaveBreaking(RuntimeWarning):
    """A wave breaking at a wavemaker during the run: ``t`` [s], ``where`` (the paddle and
    its gauge), ``height`` [m] (crest to trough; for an overturning surface the water's
    depth over the air), ``limit`` [m] (Miche's height at the wave's period; nan for an
    overturning surface) and ``advice``."""

    def __init__(self, message: str, advice: str, *, t: float, where: str, height: float, limit: float):
        self.message, self.advice, self.where = message, advice, where
        self.t, self.height, self.limit = float(t), float(height), float(limit)
        super().__init__(f"{message} at t = {t:.4g} s, {where}. {advice}")


ADVICE_BREAKING = ("Use a smaller stroke (a lower wave), a longer period or deeper water, or absorb what "
                   "comes back to the paddle (a beach, a damping zone, active absorption).")


class BreakingWatch:
    """Wave-by-wave heights at a wavemaker's surface gauge (zero up-crossing analysis): a
    wave runs from an up-crossing of the still-water level to the next, its height H is
    its crest minus its trough and its period T the time between the crossings. It is
    beyond Miche's limit when H > 0.142 tanh(kh) L, with k = 2 pi/L from the linear
    dispersion relation at T in ``depth`` [m]. A crossing counts once the surface has
    passed +``band`` after -``band`` [m] (a fraction of dp: the noise of the kernel-sum
    surface makes no waves of its own). :meth:`update` returns (H, T, limit) of a wave
    beyond the limit as it completes, else None."""

    FIELDS = ("band", "side", "t_prev", "eta_prev", "t_cross", "t_start", "crest", "trough")

    def __init__(self, depth: float, band: float, g: float):
        self.depth, self.band, self.g = float(depth), float(band), float(g)
        self.side, self.t_prev, self.eta_prev = 0.0, math.nan, math.nan
        self.t_cross = self.t_start = math.nan
        self.crest, self.trough = -math.inf, math.inf

    def limit(self, period: float) -> float:
        """Miche's breaking height [m] of a wave of ``period`` [s] in the watch's depth."""
        k = float(wavenumber(2 * math.pi / period, self.depth, self.g))
        return MICHE * math.tanh(k * self.depth) * 2 * math.pi / k

    def update(self, t: float, eta: float):
        if not math.isfinite(eta):
            return None
        if self.eta_prev <= 0.0 < eta:  # the latest up-crossing, interpolated
            self.t_cross = self.t_prev + (t - self.t_prev) * (-self.eta_prev) / (eta - self.eta_prev)
        self.t_prev, self.eta_prev = t, eta
        self.crest, self.trough = max(self.crest, eta), min(self.trough, eta)
        out = None
        if eta < -self.band:
            self.side = -1.0
        elif eta > self.band and self.side < 0:  # a wave ends and the next begins
            self.side = 1.0
            if math.isfinite(self.t_start) and self.t_cross > self.t_start:
                height, period = self.crest - self.trough, self.t_cross - self.t_start
                limit = self.limit(period)
                if height > limit:
                    out = (height, period, limit)
            self.t_start, self.crest, self.trough = self.t_cross, eta, eta
        return out

    def state(self) -> dict:
        return {n: float(getattr(self, n)) for n in self.FIELDS}

    def restore(self, state: dict) -> None:
        for n in self.FIELDS:
            setattr(self, n, float(state[n]))


def overturned(sum_w, z, dp: float):
    """Water over air in a vertical column of kernel sums ``sum_w`` at heights ``z``
    (ascending, uniform): the thickness [m] of the thickest water layer (sum >= 0.5) lying
    on an air gap (sum < 0.5) that lies on water, the gap and the layer each at least
    ``dp`` thick (a lone particle or a thin film is no overturning surface); 0 where none."""
    wet = np.asarray(sum_w) >= 0.5
    if not np.any(~wet[:-1] & wet[1:]):  # no air below water: nothing overturns
        return 0.0
    bounds = np.concatenate([[0], np.flatnonzero(wet[1:] != wet[:-1]) + 1, [len(wet)]])
    is_wet, size = wet[bounds[:-1]], np.diff(bounds) * float(z[1] - z[0])  # runs from the bottom up
    over = is_wet[:-2] & ~is_wet[1:-1] & is_wet[2:] & (size[1:-1] >= dp) & (size[2:] >= dp)
    return float(size[2:][over].max(initial=0.0))
