"""Tiny SPH runs on the CUDA backend and on the CPU backend, for tests/test_sph_cuda.py.

Run as a script in a process started with NUMBA_ENABLE_CUDASIM=1 (numba's CUDA simulator
runs the kernels in Python: a few hundred particles, a few steps); prints one JSON object:

- ``<case>``: the largest difference after the same steps between the two backends, of
  density [relative to rho0], velocity [relative to the largest |v|], position [m] and each
  body's fluid force [relative to its largest component], a rotating body's rotation matrix
  [absolute] and moment [relative to |X| |F|], particles matched by id; ``traffic``: the
  bytes to the host and to the device and the neighbour rebuilds of each CUDA step;
- ``momentum_<dim>d``: one evaluation of a fluid-only cloud (jittered lattice, random
  velocities): |sum_a m a_a| and |sum_a x_a x m a_a| over sum_a |m a_a| (and times the
  cloud's size), zero to round-off for antisymmetric central pair forces;
- ``resume``: a CUDA run resumed from a checkpoint against the uninterrupted one;
- ``hooked``: what a hook reading ``sim.particles`` saw on both backends;
- ``crossed``: checkpoints written by one backend and resumed on the other.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from wectool import sph
from wectool.domain.waves import RegularWave
from wectool.sph.bodies import RigidBody
from wectool.sph.damping import DampingZone
from wectool.sph.wavemaker import Piston


def dambreak_2d(backend):
    """A 0.5 x 0.3 m column in a 0.8 m tank around a fixed 0.1 x 0.15 m obstacle (mDBC)."""
    dp = 0.05
    s = sph.Settings(dim=2, dp=dp, backend=backend)
    t = sph.layers_for(s.h, dp)
    c = sph.Case(2, dp)
    obstacle = sph.Box((0.3, 0, 0.0), (0.4, 0, 0.15))
    c.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (0.5, 0, 0.3)), dp, 2, exclude=[obstacle]), surface=0.3)
    c.add_boundary("tank", *sph.tank_walls((0, 0, 0), (0.8, 0, 0.45), dp, 2, t))
    c.add_boundary("obstacle", *sph.solid_layers(obstacle, dp, 2, t))
    return sph.Simulation(c, s), ()


def float_2d_half(backend):
    """A heaving box float in a half tank x >= 0 (symmetry plane x = 0: halos), DBC walls,
    Verlet, Molteni diffusion, the column released with a downward velocity."""
    dp = 0.05
    s = sph.Settings(dim=2, dp=dp, backend=backend, boundary="dbc", integrator="verlet", diffusion="molteni",
                     h_water=0.4)
    t = sph.layers_for(s.h, dp)
    c = sph.Case(2, dp)
    hull = sph.Box((0.0, 0, 0.3), (0.15, 0, 0.5))
    c.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (0.6, 0, 0.4)), dp, 2, exclude=[hull]), velocity=(0.0, 0.0, -0.2),
                surface=0.4)
    walls = sph.tank_walls((-0.6, 0, 0), (0.6, 0, 0.6), dp, 2, t)
    keep = walls[0][:, 0] > 0.0
    c.add_boundary("tank", walls[0][keep], walls[1][keep])
    pts, ghost = sph.solid_layers(hull, dp, 2, t)
    keep = pts[:, 0] > 0.0
    c.add_boundary("float", pts[keep], ghost[keep])
    body = RigidBody("float", 1000.0 * 0.3 * 0.1, (0.0, 0.0, 0.4), np.eye(3), fraction=0.5, dim=2)
    sim = sph.Simulation(c, s, symmetry=[sph.Symmetry(0, 0.0, 1)], hooks=[body],
                         domain=((0.0, 0.0, -t - 0.1), (0.6 + t + 0.1, 0.0, 0.8)))
    return sim, (body,)


def float_2d_pitch(backend):
    """A box float free in heave and pitch released 2 cm below its design draft in a full 2D
    tank (symplectic, mDBC), a damping zone at the far end, a thin pair-list skin (the view
    is rebuilt within the steps)."""
    dp = 0.05
    s = sph.Settings(dim=2, dp=dp, backend=backend, h_water=0.25, neighbour_skin=1.5e-4)
    t = sph.layers_for(s.h, dp)
    c = sph.Case(2, dp)
    hull = sph.Box((0.15, 0, 0.15), (0.3, 0, 0.35))
    c.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (0.6, 0, 0.25)), dp, 2, exclude=[hull]), surface=0.25)
    c.add_boundary("tank", *sph.tank_walls((0, 0, 0), (0.6, 0, 0.4), dp, 2, t))
    c.add_boundary("float", *sph.solid_layers(hull, dp, 2, t))
    inertia = np.eye(3) * 1000.0 * 0.15 * 0.1 * (0.15 ** 2 + 0.2 ** 2) / 12.0  # [kg m^2 per m]
    body = RigidBody("float", 1000.0 * 0.15 * 0.1, (0.225, 0.0, 0.25), inertia, dofs=("heave", "pitch"), dim=2,
                     offset=(0.0, 0.0, -0.02))
    zone = DampingZone((0.45, 0.0, 0.0), (1.0, 0.0, 0.0), 0.15, rate=20.0)
    return sph.Simulation(c, s, hooks=[body, zone]), (body,)


def flume_2d_piston(backend):
    """A 0.6 m flume, 0.2 m deep, driven by a piston paddle at x = 0 with active absorption
    (its gauge reads the free surface every step), symplectic, DBC walls."""
    dp = 0.05
    s = sph.Settings(dim=2, dp=dp, backend=backend, boundary="dbc", h_water=0.2)
    t = sph.layers_for(s.h, dp)
    c = sph.Case(2, dp)
    c.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (0.6, 0, 0.2)), dp, 2), surface=0.2)
    pts, ghost = sph.tank_walls((0, 0, 0), (0.6, 0, 0.35), dp, 2, t)
    paddle = (pts[:, 0] < 0.0) & (pts[:, 2] > 0.0)
    c.add_boundary("tank", pts[~paddle], ghost[~paddle])
    c.add_boundary("piston", pts[paddle], ghost[paddle])
    pad = Piston.from_wave("piston", RegularWave(0.02, 1.0, depth=0.2), x0=0.0, still_water=0.2, absorb=True, record=True)
    return sph.Simulation(c, s, hooks=[pad]), ()


def tank_3d(backend):
    """Still water 0.25 x 0.2 x 0.15 m in a box tank with a fixed 0.1 m cube in it (mDBC),
    periodic in y."""
    dp = 0.05
    s = sph.Settings(dim=3, dp=dp, coefh=sph.DAMBREAK_COEFH, backend=backend)
    t = sph.layers_for(s.h, dp)
    c = sph.Case(3, dp)
    cube = sph.Box((0.1, 0.05, 0.0), (0.2, 0.15, 0.1))
    c.add_fluid(sph.fluid_fill(sph.Box((0, 0, 0), (0.3, 0.2, 0.15)), dp, 3, exclude=[cube]), surface=0.15)
    walls = sph.tank_walls((0, 0, 0), (0.3, 0.2, 0.25), dp, 3, t)
    keep = (walls[0][:, 1] > 0.0) & (walls[0][:, 1] < 0.2)  # the side walls y = 0, 0.2 are periodic
    c.add_boundary("tank", walls[0][keep], walls[1][keep])
    c.add_boundary("cube", *sph.solid_layers(cube, dp, 3, t))
    sim = sph.Simulation(c, s, periodic=[sph.Periodic(1, 0.0, 0.2)],
                         domain=((-t - 0.1, 0.0, -t - 0.1), (0.3 + t + 0.1, 0.2, 0.4)))
    return sim, ()


CASES = {"dambreak_2d_mdbc": (dambreak_2d, 3), "float_2d_symmetry_dbc_verlet": (float_2d_half, 3),
         "tank_3d_periodic_mdbc": (tank_3d, 2), "float_2d_pitch_symplectic_rebuilds": (float_2d_pitch, 5),
         "flume_2d_piston_awas": (flume_2d_piston, 3)}


def compare(build, steps) -> dict:
    """Run the case on both backends; the largest differences (see the module doc)."""
    runs, traffic = {}, []
    for backend in ("cpu", "cuda"):
        sim, bodies = build(backend)
        t0 = time.perf_counter()
        for _ in range(steps):
            if sim.device is not None:  # bytes each way and the rebuilds of each step
                before, rebuilds = dict(sim.device.copied), sim.device.rebuilds
            sim.step()
            if sim.device is not None:
                traffic.append([sim.device.copied[k] - before[k] for k in ("to_host", "to_device")]
                               + [sim.device.rebuilds - rebuilds])
        runs[backend] = (sim, bodies, time.perf_counter() - t0)
    (a, ba, _), (g, bg, wall) = runs["cpu"], runs["cuda"]
    ia, ig = np.argsort(a.particles.ids), np.argsort(g.particles.ids)
    out = {"particles": a.particles.n, "steps": steps, "cuda_wall_s": wall,
           "rho": float(np.abs(a.particles.rho[ia] - g.particles.rho[ig]).max() / a.settings.rho0),
           "vel": float(np.abs(a.particles.vel[:, ia] - g.particles.vel[:, ig]).max()
                        / np.abs(a.particles.vel).max()),
           "pos": float(np.abs(a.particles.pos[:, ia] - g.particles.pos[:, ig]).max()),
           "t": abs(a.t - g.t) / a.t}
    for name, f in a.forces.items():
        out[f"force_{name}"] = float(np.abs(f - g.forces[name]).max() / np.abs(f).max())
        out[f"force_{name}_N"] = float(np.abs(f).max())
    for x, y in zip(ba, bg):
        out[f"heave_{x.group}"] = abs(x.heave - y.heave) / abs(x.heave)
        if x.ang.any():
            out[f"pitch_{x.group}"] = float(np.abs(x.R - y.R).max())  # (entries of order 1)
            # a moment about the CoG is the difference of moments about the origin ~ |X| |F|
            out[f"moment_{x.group}"] = float(np.abs(x.fluid_moment - y.fluid_moment).max()
                                             / (np.linalg.norm(x.X) * np.linalg.norm(x.fluid_force)))
            out[f"moment_{x.group}_Nm"] = float(np.abs(x.fluid_moment).max())
    pistons = [(x, y) for x, y in zip(a.hooks, g.hooks) if type(x).__name__ == "Piston"]
    for x, y in pistons:  # the paddle's position and the gauge's reading [m] (history: t, x, u, eta_t, eta_m)
        hx, hy = np.array(x.history), np.array(y.history)
        out[f"paddle_{x.group}"] = float(np.abs(hx[:, 1] - hy[:, 1]).max())
        out[f"gauge_{x.group}"] = float(np.abs(hx[:, 4] - hy[:, 4]).max())
        out[f"paddle_{x.group}_m"] = float(np.abs(hx[:, 1]).max())  # (how far it moved [m])
    n, ng, rotating = g.particles.n, len(g.group_ids) + 1, sum(bool(b.ang.any()) for b in bg)
    out.update(traffic=traffic, state_bytes=8 * 17 * n, groups=ng, bodies=len(bg), rotating=rotating,
               zones=sum(type(h).__name__ == "DampingZone" for h in g.hooks), pistons=len(pistons),
               column_points=sum(len(y.gauge_z) for _, y in pistons if y.absorb or y.watch_breaking),
               symplectic=g.settings.integrator == "symplectic")
    return out


def resumed(build, steps) -> dict:
    """A CUDA run checkpointed after one step (wectool.sph.checkpoint, HDF5) and resumed in
    a fresh simulation, against the uninterrupted run: the largest differences."""
    import tempfile

    from wectool.sph import checkpoint

    whole, _ = build("cuda")
    for _ in range(steps):
        whole.step()
    first, _ = build("cuda")
    first.step()
    with tempfile.TemporaryDirectory() as tmp:
        checkpoint.save(first, f"{tmp}/run.h5")
        again, _ = build("cuda")
        checkpoint.restore(again, f"{tmp}/run.h5")
    for _ in range(steps - 1):
        again.step()
    a, b = whole.particles, again.particles
    return {"rho": float(np.abs(a.rho - b.rho).max()), "vel": float(np.abs(a.vel - b.vel).max()),
            "t": abs(whole.t - again.t), "steps": again.steps}


class PositionLog:
    """A hook of the generic kind (it reads and writes ``sim.particles``): it records the
    positions by particle id at every call and slows the fluid by 0.1 % on full steps."""

    def __init__(self):
        self.seen = []

    def __call__(self, sim, t, dt):
        p = sim.particles
        self.seen.append(p.pos[:, np.argsort(p.ids)].copy())
        if abs(t - sim.t) < 1e-12:
            p.vel[:, p.nb:] *= 0.999


def hooked(build, steps) -> dict:
    """A run with a :class:`PositionLog` hook on both backends: the largest difference of
    what the hook read [m] and of the final velocities [relative]; what a stale read would
    give instead (the positions of the previous call) [m]."""
    logs, sims = {}, {}
    for backend in ("cpu", "cuda"):
        sim, _ = build(backend)
        sim.hooks.append(log := PositionLog())
        for _ in range(steps):
            sim.step()
        logs[backend], sims[backend] = np.array(log.seen), sim
    a, g = sims["cpu"].particles, sims["cuda"].particles
    ia, ig = np.argsort(a.ids), np.argsort(g.ids)
    return {"calls": len(logs["cuda"]), "read": float(np.abs(logs["cpu"] - logs["cuda"]).max()),
            "stale": float(np.abs(np.diff(logs["cpu"], axis=0)).max()),
            "vel": float(np.abs(a.vel[:, ia] - g.vel[:, ig]).max() / np.abs(a.vel).max())}


def crossed(build, steps) -> dict:
    """Checkpoints across the backends: a CUDA run saved after one step and resumed on the
    CPU, and a CPU run resumed on CUDA, against the uninterrupted CPU run (largest
    differences in density [relative to rho0], velocity [relative], position [m])."""
    import tempfile

    from wectool.sph import checkpoint

    whole, _ = build("cpu")
    for _ in range(steps):
        whole.step()
    ref = whole.particles
    iref = np.argsort(ref.ids)
    out = {}
    for first_backend, then in (("cuda", "cpu"), ("cpu", "cuda")):
        first, _ = build(first_backend)
        first.step()
        with tempfile.TemporaryDirectory() as tmp:
            checkpoint.save(first, f"{tmp}/run.h5")
            again, _ = build(then)
            checkpoint.restore(again, f"{tmp}/run.h5")
        for _ in range(steps - 1):
            again.step()
        p = again.particles
        ip = np.argsort(p.ids)
        out[f"{first_backend}_to_{then}"] = {
            "rho": float(np.abs(ref.rho[iref] - p.rho[ip]).max() / whole.settings.rho0),
            "vel": float(np.abs(ref.vel[:, iref] - p.vel[:, ip]).max() / np.abs(ref.vel).max()),
            "pos": float(np.abs(ref.pos[:, iref] - p.pos[:, ip]).max()), "steps": again.steps}
    return out


def momentum(dim) -> dict:
    """Pair-force sums of one evaluation of a fluid-only cloud on the CUDA backend."""
    dp = 0.05
    s = sph.Settings(dim=dim, dp=dp, coefh=sph.DAMBREAK_COEFH, backend="cuda", h_water=0.3)
    rng = np.random.default_rng(7)
    extent = (0.3, 0.0 if dim == 2 else 0.25, 0.3)
    pts = sph.lattice((0, 0, 0), extent, dp, dim)
    pts = pts + 0.15 * dp * rng.standard_normal(pts.shape) * (np.array([1, 0, 1]) if dim == 2 else 1.0)
    c = sph.Case(dim, dp)
    c.add_fluid(pts, velocity=rng.standard_normal(pts.shape) * (np.array([1, 0, 1]) if dim == 2 else 1.0),
                surface=extent[2])  # hydrostatic densities: pressures differ between partners
    sim = sph.Simulation(c, s)
    p = sim.particles
    f = p.mass * (sim.ace - sim.gravity[:, None])  # the pair forces [N], without gravity
    scale = np.abs(f).sum()
    torque = np.cross(p.pos.T, f.T).sum(axis=0)
    return {"particles": p.n, "force": float(np.linalg.norm(f.sum(axis=1)) / scale),
            "moment": float(np.linalg.norm(torque) / (scale * max(extent))),
            "drho_finite": bool(np.isfinite(sim.drho).all())}


def main(names) -> None:
    out = {}
    for name in names:
        if name.startswith("momentum_"):
            out[name] = momentum(int(name[-2]))
        elif name == "resume":
            out[name] = resumed(float_2d_half, 3)
        elif name == "hooked":
            out[name] = hooked(float_2d_half, 2)
        elif name == "crossed":
            out[name] = crossed(float_2d_half, 3)
        else:
            build, steps = CASES[name]
            out[name] = compare(build, steps)
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:] or [*CASES, "momentum_2d", "momentum_3d", "resume", "hooked", "crossed"])
