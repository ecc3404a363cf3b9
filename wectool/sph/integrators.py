"""Time integration (DualSPHysics schemes) and the variable time step.

Symplectic (2 force evaluations per step, second order):
  predictor  rho^{n+1/2} = rho^n + dt/2*D^n,  v^{n+1/2} = v^n + dt/2*a^n,
             x^{n+1/2} = x^n + dt/2*v^n
  corrector  v^{n+1} = v^n + dt*a^{n+1/2},  x^{n+1} = x^n + dt/2*(v^{n+1} + v^n),
             rho^{n+1} = rho^n*(2 - eps)/(2 + eps),  eps = -D^{n+1/2}/rho^{n+1/2}*dt
Verlet (1 evaluation per step): v^{n+1} = v^{n-1} + 2dt*a^n, rho likewise,
  x^{n+1} = x^n + dt*v^n + dt^2/2*a^n; every ``verlet_every`` steps a forward-Euler step
  v^{n+1} = v^n + dt*a^n re-couples the two leapfrog sequences.
Only fluid particles move here; boundary particles follow their prescribed motion (hooks)
and, with DBC, integrate their density (kept >= rho0).

Time step: dt = cfl*min(min_a sqrt(h/|f_a|), h/(c0 + max_ab |mu_ab|)).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from wectool.sph.particles import Particles, append_copies, take_columns


def cfl_dt(ace_fluid: np.ndarray, viscmax: np.ndarray, h: float, c0: float, cfl: float) -> float:
    """CFL time step [s] from the force and the sound-speed + viscous conditions."""
    fmax = math.sqrt(float(np.max(np.einsum("ij,ij->j", ace_fluid, ace_fluid), initial=0.0)))
    dt_f = math.sqrt(h / fmax) if fmax > 0 else math.inf
    dt_cv = h / (c0 + float(np.max(viscmax, initial=0.0)))
    return cfl * min(dt_f, dt_cv)


def _clamp_boundary(p: Particles, rho0: float) -> None:
    np.maximum(p.rho[: p.nb], rho0, out=p.rho[: p.nb])


class Symplectic:
    evaluations = 2

    def __init__(self, n: int):
        self.pos0 = np.empty((3, n))
        self.vel0 = np.empty((3, n))
        self.rho0 = np.empty(n)

    def permute(self, perm) -> None:
        """The state at the start of the step follows a re-sort between the predictor and
        the corrector (a pair-list rebuild, see runner)."""
        self.pos0, self.vel0 = take_columns(self.pos0, perm), take_columns(self.vel0, perm)
        self.rho0 = self.rho0[perm]

    def grow(self, parents) -> None:
        """Particles were appended as copies of ``parents``: scratch for the new count."""
        self.__init__(self.rho0.shape[0] + len(parents))

    def state(self) -> dict:
        """Checkpoint state: none (pos0, vel0, rho0 are scratch within a step)."""
        return {}

    def restore(self, state: dict) -> None:
        """Nothing to restore."""

    def predict(self, p: Particles, ace, drho, dt: float, rho0: float) -> None:
        _predict(p.pos, p.vel, p.rho, ace, drho, dt, rho0, p.nb, self.pos0, self.vel0, self.rho0)

    def correct(self, p: Particles, ace, drho, dt: float, rho0: float) -> None:
        _correct(p.pos, p.vel, p.rho, ace, drho, dt, rho0, p.nb, self.pos0, self.vel0, self.rho0)


@njit(cache=True, parallel=True, error_model="numpy")
def _predict(pos, vel, rho, ace, drho, dt, rho0, nb, pos0, vel0, rho_0):
    """Symplectic predictor in place (start of step saved in pos0, vel0, rho_0); boundary
    densities kept >= rho0."""
    for i in prange(rho.shape[0]):
        for d in range(3):
            pos0[d, i], vel0[d, i] = pos[d, i], vel[d, i]
        rho_0[i] = rho[i]
        rho[i] += 0.5 * dt * drho[i]
        if i < nb:
            rho[i] = max(rho[i], rho0)
            continue
        for d in range(3):
            vel[d, i] += 0.5 * dt * ace[d, i]
            pos[d, i] += 0.5 * dt * vel0[d, i]


@njit(cache=True, parallel=True, error_model="numpy")
def _correct(pos, vel, rho, ace, drho, dt, rho0, nb, pos0, vel0, rho_0):
    """Symplectic corrector in place; boundary densities kept >= rho0."""
    for i in prange(rho.shape[0]):
        eps = -drho[i] / rho[i] * dt
        rho[i] = rho_0[i] * (2.0 - eps) / (2.0 + eps)
        if i < nb:
            rho[i] = max(rho[i], rho0)
            continue
        for d in range(3):
            vel[d, i] = vel0[d, i] + dt * ace[d, i]
            pos[d, i] = pos0[d, i] + 0.5 * dt * (vel[d, i] + vel0[d, i])


class Verlet:
    evaluations = 1

    def __init__(self, n: int, every: int):
        self.every = every
        self.count = 0
        self.vel_old = None  # v^{n-1}, rho^{n-1}; None until the first step
        self.rho_old = None

    def permute(self, perm) -> None:
        if self.vel_old is not None:
            self.vel_old = np.ascontiguousarray(self.vel_old[:, perm])
            self.rho_old = self.rho_old[perm]

    def grow(self, parents) -> None:
        """Particles were appended as copies of ``parents``: so is their v^{n-1}, rho^{n-1}."""
        if self.vel_old is not None:
            self.vel_old = append_copies(self.vel_old, parents)
            self.rho_old = append_copies(self.rho_old, parents)

    def state(self) -> dict:
        """Checkpoint state: the step count and v^{n-1}, rho^{n-1} (None before step 1)."""
        return {"count": self.count, "vel_old": self.vel_old, "rho_old": self.rho_old}

    def restore(self, state: dict) -> None:
        self.count = int(state["count"])
        self.vel_old, self.rho_old = state.get("vel_old"), state.get("rho_old")

    def step(self, p: Particles, ace, drho, dt: float, rho0: float) -> None:
        f = p.fluid
        self.count += 1
        euler = self.vel_old is None or self.count % self.every == 0
        vel_base = p.vel if euler else self.vel_old
        rho_base = p.rho if euler else self.rho_old
        k = dt if euler else 2.0 * dt
        vel_new = vel_base[:, f] + k * ace[:, f]
        rho_new = rho_base + k * drho
        self.vel_old, self.rho_old = p.vel.copy(), p.rho.copy()
        p.pos[:, f] += dt * p.vel[:, f] + 0.5 * dt * dt * ace[:, f]
        p.vel[:, f] = vel_new
        p.rho[:] = rho_new
        _clamp_boundary(p, rho0)
