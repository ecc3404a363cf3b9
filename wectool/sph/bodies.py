"""Rigid bodies made of boundary particles: fixed, forced or floating (the study's Eq. 5-8).

A body is one boundary group: lattice particles inside its shape, within the boundary
thickness of the surface, each with the mDBC ghost vector to its mirror image across the
surface (the interface is the geometric hull). Any generator shape serves
(:func:`body_shape`): a Box, a Cylinder, a solid of revolution of an (r, z) profile
(:func:`revolved`), a closed STL/OBJ mesh (:class:`~wectool.sph.generator.Mesh`) or a
:class:`~wectool.domain.device.Device` hull. Its mass, centre of gravity and inertia are
given (a Device's, or the user's) or integrated over the solid's lattice cells at a given
density (:func:`mass_properties`, :meth:`RigidBody.from_shape`; per metre of width in 2D).

A body is fixed (no free DOF: its load is still measured), forced (``prescribed``:
displacement and velocity of the CoG, (3,) translation or (6,) translation and rotation
vector) or floating in any subset of the six DOFs (surge, sway, heave, roll, pitch,
yaw; in 2D of surge, heave, pitch); the locked DOFs stay at their start values.

Dynamics (SI, z up, world frame). The fluid force and moment on the body are the sums
over its particles k of the fluid-interaction accelerations (gravity excluded),

    F = sum_k m*dv_k/dt,   T = sum_k (x_k - X) x m*dv_k/dt,

and the body obeys  M dV/dt = F/fraction - M*g*e_z + (F_ext + F_trim)*e_z,
I_w dW/dt = T - W x (I_w W)  (I_w = R I R^T), restricted to its free degrees of freedom.
``fraction`` is the part of the body inside the simulated domain (1/4 for a quarter
domain cut by two symmetry planes): the fluid force on that part, divided by it, is the
force on the whole body. ``F_ext`` is the sum of the external heave forces
``f.force(t, z, v)`` (the PTO objects of the fast model: a closed-loop PIController evaluated from
the instantaneous heave z and velocity v, or a prescribed open-loop signal; a linear
spring-damper F = -k z - c v is :func:`spring_damper`).

``F_trim`` ballasts the body to its design draft, as a model is ballasted in a tank: a
particle hull is a staircase of dp-sized particles and its buoyancy at the design draft
differs from the Device's displaced mass by a few per cent at a coarse dp (Case149 at
dp = 0.1 m: the fluid carries 8610 N of the 8417 N weight; untrimmed, the free float rises
14 mm before the first wave arrives). :meth:`RigidBody.trim_to` sets F_trim = M*g - F_z from
the mean heave load at rest on the body held at its design position
(:meth:`Simulation.settle`); it is 0 unless set, and the recorded ``pto_force`` leaves it out.

The body is a runner hook and follows the fluid's scheme: at the symplectic predictor
(hook time t + dt/2) X^{n+1/2} = X^n + dt/2 V^n, V^{n+1/2} = V^n + dt/2 A(F^n); at the
corrector V^{n+1} = V^n + dt A(F^{n+1/2}), X^{n+1} = X^n + dt/2 (V^n + V^{n+1}); rotations
likewise with R = exp(theta) about the integrated angular velocity. With the Verlet
integrator (one hook call per step) it takes a semi-implicit Euler step. Its particles
then move rigidly: x_k = X + R (x_k^0 - X^0), v_k = V + W x (x_k - X), ghost_k = R ghost_k^0.
A body whose particles leave the simulation box stops the run
(:class:`~wectool.sph.stability.BodyLeftTank`). With ``record`` set it appends its state,
load and PTO force to ``history`` after every full step (:meth:`RigidBody.series`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from wectool.domain.device import DOF_NAMES, Device
from wectool.domain.errors import SceneError
from wectool.domain.hull import AxisymmetricHull, MeshHull
from wectool.sph.damping import full_step
from wectool.sph.generator import Box, Cylinder, Mesh, fluid_fill, solid_layers
from wectool.sph.stability import check_body_inside

# --- the hull as a particle-generator shape ---------------------------------------------


@dataclass
class RevolvedHull:
    """Solid of revolution of an :class:`AxisymmetricHull` meridian, body frame moved to
    ``offset`` (x, y, z) [m]. Gives ``sdf`` (> 0 outside) and ``closest_surface``."""

    hull: AxisymmetricHull
    offset: tuple = (0.0, 0.0, 0.0)

    def _rz(self, x):
        o = np.asarray(self.offset, float)
        dx, dy = x[:, 0] - o[0], x[:, 1] - o[1]
        return dx, dy, np.hypot(dx, dy), x[:, 2] - o[2]

    def _nearest(self, r, z):
        """Distance to the meridian polyline and the nearest point (r_c, z_c) on it."""
        p = self.hull.profile
        a, b = p[:-1], p[1:]
        ab = b - a
        t = ((r[:, None] - a[:, 0]) * ab[:, 0] + (z[:, None] - a[:, 1]) * ab[:, 1]) / np.sum(ab**2, axis=1)
        t = np.clip(t, 0.0, 1.0)
        rc, zc = a[:, 0] + t * ab[:, 0], a[:, 1] + t * ab[:, 1]
        d2 = (r[:, None] - rc) ** 2 + (z[:, None] - zc) ** 2
        k = np.argmin(d2, axis=1)
        rows = np.arange(len(r))
        return np.sqrt(d2[rows, k]), rc[rows, k], zc[rows, k]

    def _inside(self, r, z):
        """Crossing-number test against the closed meridian (the axis closes it)."""
        p = self.hull.profile
        inside = np.zeros(len(r), bool)
        for (ra, za), (rb, zb) in zip(p[:-1], p[1:]):
            if za == zb:
                continue
            crosses = (za > z) != (zb > z)
            rx = ra + (z - za) / (zb - za) * (rb - ra)
            inside ^= crosses & (rx > r)
        return inside

    def sdf(self, x):
        _, _, r, z = self._rz(x)
        d, _, _ = self._nearest(r, z)
        return np.where(self._inside(r, z), -d, d)

    def closest_surface(self, x):
        dx, dy, r, z = self._rz(x)
        _, rc, zc = self._nearest(r, z)
        safe = np.where(r > 0, r, 1.0)
        ux, uy = np.where(r > 0, dx / safe, 1.0), np.where(r > 0, dy / safe, 0.0)
        o = np.asarray(self.offset, float)
        return np.stack([o[0] + rc * ux, o[1] + rc * uy, o[2] + zc], axis=1)

    def bounds(self):
        o = np.asarray(self.offset, float)
        rmax = self.hull.max_radius
        return (o + [-rmax, -rmax, -self.hull.draft], o + [rmax, rmax, self.hull.z_top])


def revolved(profile, offset=(0.0, 0.0, 0.0)) -> RevolvedHull:
    """Solid of revolution about the vertical through ``offset`` [m] of the meridian
    ``profile`` [(r, z), ...] [m] (from the top of the axis outward and down, back to the
    axis; see :class:`~wectool.domain.hull.AxisymmetricHull`)."""
    return RevolvedHull(AxisymmetricHull(np.asarray(profile, float)), tuple(float(c) for c in offset))


SHAPES = (Box, Cylinder, Mesh, RevolvedHull)  # generator shapes a body may be made of as they are


def body_shape(shape, offset=(0.0, 0.0, 0.0)):
    """Generator shape of a body: a Box, Cylinder, Mesh or :func:`revolved` solid as it is
    (``offset`` must be zero: place the shape itself), or a Device hull (an
    :class:`AxisymmetricHull` or a closed :class:`MeshHull`) with its body frame at ``offset`` [m]."""
    if isinstance(shape, SHAPES):
        if np.any(np.asarray(offset, float) != 0.0):
            raise SceneError("body.offset", f"{type(shape).__name__}: place the shape itself; offset applies "
                             "to Device hulls")
        return shape
    return hull_shape(shape, offset)


def hull_shape(hull, offset=(0.0, 0.0, 0.0)):
    """Generator shape (sdf, closest_surface) of a Device hull placed at ``offset`` [m]."""
    if isinstance(hull, AxisymmetricHull):
        return RevolvedHull(hull, tuple(float(c) for c in offset))
    if isinstance(hull, MeshHull):
        import trimesh

        if not hull.closed:
            raise SceneError("device.mesh", "an SPH body needs a closed hull mesh (with its deck); "
                             "this one is open at the waterline")
        return Mesh(trimesh.Trimesh(hull.vertices, hull.faces, process=False), offset=tuple(float(c) for c in offset))
    raise SceneError("body.shape", f"unsupported shape {type(hull).__name__}; expected a Box, Cylinder, Mesh, "
                     "revolved profile or a Device hull")


def mass_properties(shape, dp: float, dim: int, density: float, centring: str = "cell"):
    """(mass [kg], centre of gravity (3,) [m], inertia about it (3, 3) [kg m^2]) of a
    homogeneous solid of ``density`` [kg/m^3]: the sums over the lattice cells inside
    ``shape`` (each dp^dim, mass density*dp^dim), the particles the body would be made of
    if it were filled. In 2D per metre of width (I_yy is the pitch inertia). The cell sums
    converge to the exact integrals at O(dp) on a staircase surface."""
    if not density > 0 or not np.isfinite(density):
        raise SceneError("body.density", f"{density!r}; must be > 0 kg/m^3")
    x = fluid_fill(shape, dp, dim, centring=centring)
    if len(x) == 0:
        raise SceneError("sph.dp", f"{dp:g} m is too coarse for the body: no lattice cell inside it")
    m = density * dp**dim
    cog = x.mean(axis=0)
    r = x - cog
    inertia = m * (np.sum(r * r) * np.eye(3) - r.T @ r)
    return m * len(x), cog, inertia


def spring_damper(stiffness: float, damping: float, max_force: float | None = None):
    """A linear spring-damper PTO in heave, F = -stiffness*z - damping*v [N] (stiffness
    [N/m], damping [N s/m], per metre of width in 2D): the PI law with k_pto = -stiffness,
    b_pto = -damping."""
    from wectool.domain.control.laws import PIController

    return PIController(k_pto=-float(stiffness), b_pto=-float(damping), max_force=max_force)


def shape_bounds(shape):
    """(lo, hi) corners [m] of a generator shape's bounding box."""
    from wectool.sph.generator import _bbox  # Box, Cylinder, Mesh, or a shape with bounds()

    return _bbox(shape)


def hull_layers(shape, dp: float, dim: int, thickness: float, lo=None, hi=None):
    """Boundary particles of a body: lattice points inside ``shape`` within ``thickness``
    [m] of its surface (clipped to the box [lo, hi] when given: symmetry planes) and their
    mDBC ghost vectors 2*(closest surface point - x). Returns (points, ghosts) (m, 3)."""
    blo, bhi = shape_bounds(shape)
    clip = (blo if lo is None else np.maximum(blo, lo), bhi if hi is None else np.minimum(bhi, hi))
    return solid_layers(shape, dp, dim, thickness, clip=clip)


# --- rigid-body kinematics --------------------------------------------------------------


def rotation(theta) -> np.ndarray:
    """Rotation matrix of the rotation vector ``theta`` [rad] (Rodrigues)."""
    th = np.asarray(theta, float)
    a = float(np.linalg.norm(th))
    if a < 1e-14:
        return np.eye(3)
    k = th / a
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(a) * kx + (1.0 - np.cos(a)) * (kx @ kx)


def rotation_vector(r: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a rotation matrix (inverse of :func:`rotation`)."""
    c = np.clip(0.5 * (np.trace(r) - 1.0), -1.0, 1.0)
    a = np.arccos(c)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return w * (0.5 if a < 1e-8 else a / (2.0 * np.sin(a)))


def dof_masks(dofs, dim: int):
    """(translation, rotation) 0/1 masks of the free degrees of freedom by name."""
    bad = [d for d in dofs if d not in DOF_NAMES]
    if bad or len(set(dofs)) != len(dofs):
        raise SceneError("body.dofs", f"{list(dofs)}; choose distinct names from {list(DOF_NAMES)}")
    if dim == 2 and set(dofs) & {"sway", "roll", "yaw"}:
        raise SceneError("body.dofs", f"{list(dofs)}: a 2D (x-z) body moves in surge, heave and pitch only")
    lin = np.array([float(n in dofs) for n in DOF_NAMES[:3]])
    ang = np.array([float(n in dofs) for n in DOF_NAMES[3:]])
    return lin, ang


@dataclass
class RigidBody:
    """A rigid body on boundary group ``group`` (a runner hook; see the module doc).

    mass [kg], center_of_gravity (3,) [m] and inertia (3, 3) [kg m^2] at the design
    position (per metre of width in 2D); ``offset`` (3,) [m]: initial displacement from the
    design position (heave z is measured from the design position); ``dofs``: free
    degrees of freedom by name (empty: fixed; the force is still measured);
    ``prescribed``: (displacement(t), velocity(t)) -> (3,) arrays (a translation of the CoG
    from the design position) or (6,) arrays (translation, then rotation vector [rad] and
    angular velocity [rad/s]); ``forces``: objects with ``force(t, z, v)`` [N] in +z
    (``closed_loop`` ones are the PTO); ``record``: keep ``history`` (see :meth:`series`).
    """

    group: str
    mass: float
    center_of_gravity: np.ndarray
    inertia: np.ndarray
    dofs: tuple = ("heave",)
    forces: tuple = ()
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    fraction: float = 1.0
    gravity: float = 9.81
    dim: int = 3
    prescribed: tuple[Callable, Callable] | None = None
    trim: float = 0.0  # [N] in +z, see the module doc
    record: bool = False
    history: list = field(default_factory=list)
    # state (world frame): CoG position, velocity, rotation, angular velocity
    X: np.ndarray = field(init=False)
    V: np.ndarray = field(init=False)
    R: np.ndarray = field(init=False)
    W: np.ndarray = field(init=False)

    def __post_init__(self):
        self.center_of_gravity = np.asarray(self.center_of_gravity, float).reshape(3)
        self.inertia = np.asarray(self.inertia, float).reshape(3, 3)
        self.offset = np.asarray(self.offset, float).reshape(3)
        self.dofs = tuple(self.dofs)
        if not self.mass > 0 or not np.isfinite(self.mass):
            raise SceneError("body.mass", f"{self.mass!r}; must be > 0 kg")
        if not np.all(np.isfinite(self.inertia)) or not np.all(np.isfinite(self.center_of_gravity)):
            raise SceneError("body.inertia", "the centre of gravity and inertia must be finite")
        if self.dim not in (2, 3):
            raise SceneError("body.dim", f"{self.dim!r}; allowed 2 or 3")
        self.lin, self.ang = dof_masks(self.dofs, self.dim)
        if self.fraction != 1.0 and (self.lin[:2].any() or self.ang.any()):
            raise SceneError("device.dofs", f"{list(self.dofs)}: a body cut by symmetry planes "
                             f"(fraction {self.fraction:g}) may only heave")
        self.X = self.center_of_gravity + self.offset
        self.V, self.R, self.W = np.zeros(3), np.eye(3), np.zeros(3)
        self.fluid_force, self.fluid_moment = np.zeros(3), np.zeros(3)
        self._saved = None
        self._ghost0 = None
        self._id0 = 0
        self._rotates = bool(self.ang.any())  # set by a prescribed rotation too
        self._extent = None  # (lo, hi, radius) of the particles about the CoG, see _check_inside

    @classmethod
    def from_device(cls, device: Device, group: str = "body", *, position=(0.0, 0.0, 0.0),
                    offset=(0.0, 0.0, 0.0), forces=(), fraction: float = 1.0, dofs=None,
                    prescribed=None) -> "RigidBody":
        """The Device's mass, centre of gravity, inertia and DOFs (``dofs`` overrides), its
        body frame at ``position`` [m] in the tank at the design position."""
        return cls(group, device.mass, device.center_of_gravity + np.asarray(position, float), device.inertia,
                   dofs=device.dofs if dofs is None else tuple(dofs), forces=tuple(forces),
                   offset=np.asarray(offset, float), fraction=fraction, gravity=device.g,
                   prescribed=prescribed)

    @classmethod
    def from_shape(cls, group: str, shape, dp: float, dim: int, *, density: float | None = None,
                   mass: float | None = None, center_of_gravity=None, inertia=None, dofs=("heave",),
                   centring: str = "cell", **kwargs) -> "RigidBody":
        """A body of generator ``shape``: mass, CoG and inertia from its lattice cells at
        ``density`` [kg/m^3] (:func:`mass_properties`), each overridden where given (a
        ``mass`` alone scales the inertia of the homogeneous solid). Other keywords go to
        the constructor (forces, prescribed, offset, fraction, gravity, record)."""
        if density is None and mass is None:
            raise SceneError("body", f"{group!r}: give its density (mass from the shape) or its mass")
        m, cog, inertia0 = mass_properties(shape, dp, dim, 1000.0 if density is None else density, centring)
        if mass is not None:
            inertia0, m = inertia0 * (float(mass) / m), float(mass)
        return cls(group, m, cog if center_of_gravity is None else center_of_gravity,
                   inertia0 if inertia is None else inertia, dofs=tuple(dofs), dim=dim, **kwargs)

    # -- state queries -------------------------------------------------------------------

    @property
    def heave(self) -> float:
        """z [m] from the design position."""
        return float(self.X[2] - self.center_of_gravity[2])

    @property
    def heave_velocity(self) -> float:
        return float(self.V[2])

    def external_force(self, t: float, z: float | None = None, v: float | None = None) -> float:
        """Sum of the external heave forces [N] at time t and heave state (z, v)."""
        z = self.heave if z is None else z
        v = self.heave_velocity if v is None else v
        return float(sum(float(np.asarray(f.force(t, z, v))) for f in self.forces))

    def pto_force(self, t: float) -> float:
        """Sum of the closed-loop (PTO) heave forces [N] at time t and the current heave state."""
        return float(sum(float(np.asarray(f.force(t, self.heave, self.heave_velocity)))
                         for f in self.forces if f.closed_loop))

    def signal_force(self, t: float) -> float:
        """Sum of the prescribed (open-loop) heave forces [N] at time t."""
        return float(sum(float(np.asarray(f.force(t, self.heave, self.heave_velocity)))
                         for f in self.forces if not f.closed_loop))

    def accelerations(self, t: float):
        """(dV/dt, dW/dt) [m/s^2, rad/s^2] at time t from the current fluid load."""
        f = self.fluid_force / self.fraction
        f = f + np.array([0.0, 0.0, self.external_force(t) + self.trim - self.mass * self.gravity])
        a = self.lin * f / self.mass
        if not self.ang.any():
            return a, np.zeros(3)
        iw = self.R @ self.inertia @ self.R.T
        alpha = np.linalg.solve(iw, self.fluid_moment - np.cross(self.W, iw @ self.W))
        return a, self.ang * alpha

    def trim_to(self, sim) -> float | None:
        """Ballast a free heaving body to its design draft: F_trim = M*g - F_z with F_z
        the whole body's mean heave load in ``sim.settled_forces`` (held at rest in the
        settled water). Only a body that starts at its design position and moves freely
        in heave can be trimmed; returns F_trim [N], or None where it is not trimmed."""
        load = sim.settled_forces.get(self.group)
        if load is None or self.prescribed is not None or not self.lin[2] or np.any(self.offset != 0.0):
            return None
        self.trim = float(self.mass * self.gravity - load[2] / self.fraction)
        return self.trim

    # -- the runner hook -----------------------------------------------------------------

    def __call__(self, sim, t: float, dt: float) -> None:
        if getattr(sim, "device", None) is not None:  # the CUDA backend: sums and placement on the device
            sim.device.rigid_body(sim, self, t, dt)
        else:
            idx = sim.group_index(self.group)
            p = sim.particles
            if self._ghost0 is None:
                self._attach(p, idx)
            if self.prescribed is None:
                self.measure(sim, idx, moment=bool(self.ang.any()))
            self._move(sim, t, dt)
            self._place(p, idx)
        self._check_inside(sim)
        if self.record and full_step(sim, t):
            if not self._rotates:
                self.measure(sim, moment=True)  # the moment is recorded, even where it does not act
            self.history.append(self._row(sim))

    def _move(self, sim, t: float, dt: float) -> None:
        """Advance X, V, R, W over the hook's interval (see the module doc) from the load
        measured (or to the prescribed motion, whose load is then measured)."""
        if self.prescribed is not None:
            disp, vel = self.prescribed
            d, v = np.asarray(disp(t), float).ravel(), np.asarray(vel(t), float).ravel()
            if d.shape not in ((3,), (6,)) or v.shape != d.shape or not np.all(np.isfinite(np.r_[d, v])):
                raise SceneError("body.prescribed", f"{self.group!r} at t = {t:g} s: displacement and velocity must "
                                 "be finite (3,) or (6,) arrays of the same length")
            self.X, self.V = self.center_of_gravity + d[:3], v[:3]
            if len(d) == 6:
                self.R, self.W, self._rotates = rotation(d[3:]), v[3:], True
            self.measure(sim, moment=self._rotates)
        elif self.lin.any() or self.ang.any():
            if t > sim.t + 1e-9 * dt:  # symplectic predictor: hook time t^n + dt/2
                self._saved = (self.X.copy(), self.V.copy(), self.R.copy(), self.W.copy())
                a, al = self.accelerations(sim.t)
                self.X = self.X + dt * self.V
                self.R = self._turned(dt * self.W, self.R)
                self.V, self.W = self.V + dt * a, self.W + dt * al
            elif self._saved is not None:  # symplectic corrector with the mid-step load
                x0, v0, r0, w0 = self._saved
                a, al = self.accelerations(t - 0.5 * dt)
                v1, w1 = v0 + dt * a, w0 + dt * al
                self.X = x0 + 0.5 * dt * (v0 + v1)
                self.R = self._turned(0.5 * dt * (w0 + w1), r0)
                self.V, self.W, self._saved = v1, w1, None
            else:  # Verlet: semi-implicit Euler with the load at t^n
                a, al = self.accelerations(t - dt)
                self.V, self.W = self.V + dt * a, self.W + dt * al
                self.X = self.X + dt * self.V
                self.R = self._turned(dt * self.W, self.R)

    @staticmethod
    def _turned(theta, r):
        """r turned by the rotation vector theta [rad] (r itself when theta is zero: a body
        that does not turn skips the matrix algebra every step)."""
        return rotation(theta) @ r if theta.any() else r

    def _check_inside(self, sim) -> None:
        """The body's box (its particles' extent about the CoG at the start, or the sphere
        around the CoG that holds them once it rotates) must stay in the simulation box."""
        if self._extent is None:
            arm = sim.particles.ref[:, sim.group_index(self.group)] - (self.center_of_gravity + self.offset)[:, None]
            self._extent = (arm.min(axis=1), arm.max(axis=1), float(np.sqrt((arm * arm).sum(axis=0)).max()))
        lo, hi, radius = self._extent
        if self._rotates:
            lo, hi = np.full(3, -radius), np.full(3, radius)
        check_body_inside(sim, self.group, self.X + lo, self.X + hi, self.X)

    def _attach(self, p, idx) -> None:
        ids = p.ids[idx]
        self._id0 = int(ids.min())
        if ids.max() - self._id0 + 1 != len(ids):
            raise ValueError(f"boundary group {self.group!r} is not one contiguous block of particles")
        self._ghost0 = np.empty((3, len(ids)))
        self._ghost0[:, ids - self._id0] = p.ghost[:, idx]

    def measure(self, sim, idx=None, moment: bool = True) -> None:
        """Fluid force and moment about the CoG [N, N m] from the last force evaluation."""
        if getattr(sim, "device", None) is not None:  # the CUDA backend: from the group sums
            sim.device.measure(sim, self, moment)
            return
        idx = sim.group_index(self.group) if idx is None else idx
        self.fluid_force = np.asarray(sim.forces[self.group], float).copy()
        if moment:
            m_ace = sim.particles.mass * sim.ace[:, idx]
            arm = sim.particles.pos[:, idx] - self.X[:, None]
            self.fluid_moment = np.cross(arm, m_ace, axis=0).sum(axis=1)

    def _place(self, p, idx) -> None:
        start = self.center_of_gravity + self.offset
        if not self._rotates:  # translation only
            p.pos[:, idx] = p.ref[:, idx] + (self.X - start)[:, None]
            p.vel[:, idx] = self.V[:, None]
            return
        arm = self.R @ (p.ref[:, idx] - start[:, None])
        p.pos[:, idx] = self.X[:, None] + arm
        p.vel[:, idx] = self.V[:, None] + np.cross(self.W, arm, axis=0)
        p.ghost[:, idx] = self.R @ self._ghost0[:, p.ids[idx] - self._id0]

    # -- checkpoints ---------------------------------------------------------------------

    STATE = ("X", "V", "R", "W", "fluid_force", "fluid_moment", "trim", "_ghost0", "_id0")

    def state(self) -> dict:
        """Motion state, the symplectic predictor's saved start of step, the attached
        ghost vectors, and the state of any external force that has one (the PI
        controller and the prescribed signals have none: they are functions of t, z, v)."""
        from wectool.sph.checkpoint import attrs_state

        out = attrs_state(self, self.STATE)
        if self._saved is not None:
            out["saved"] = dict(zip("XVRW", (a.copy() for a in self._saved)))
        out["forces"] = {str(k): f.state() for k, f in enumerate(self.forces) if hasattr(f, "state")}
        return out

    def restore(self, state: dict) -> None:
        from wectool.sph.checkpoint import attrs_restore

        attrs_restore(self, state, self.STATE)
        self.trim = float(state.get("trim", 0.0))  # a checkpoint without a trim: none
        saved = state.get("saved")
        self._saved = None if saved is None else tuple(np.array(saved[k]) for k in "XVRW")
        for k, f in enumerate(self.forces):
            if hasattr(f, "restore"):
                f.restore(state["forces"][str(k)])

    # -- output --------------------------------------------------------------------------

    COLUMNS = {"heave": 1, "heave_velocity": 1, "position": 3, "velocity": 3, "rotation": 3,
               "angular_velocity": 3, "fluid_force": 3, "fluid_moment": 3, "pto_force": 1, "signal_force": 1}

    def _row(self, sim) -> tuple:
        return (sim.t, *self.X, *self.V, *rotation_vector(self.R), *self.W, *(self.fluid_force / self.fraction),
                *(self.fluid_moment / self.fraction), self.pto_force(sim.t), self.signal_force(sim.t))

    SERIES = (("time", 1), ("position", 3), ("velocity", 3), ("rotation", 3), ("angular_velocity", 3),
              ("fluid_force", 3), ("fluid_moment", 3), ("pto_force", 1), ("signal_force", 1))

    def series(self) -> dict:
        """The recorded ``history`` as arrays: time [s], position and velocity of the CoG
        (m, 3) [m, m/s], rotation vector and angular velocity (m, 3) [rad, rad/s], the
        whole body's fluid force and moment about the CoG (m, 3) [N, N m], pto_force and
        signal_force (m,) [N]; plus heave = z - z_design and heave_velocity (m,)."""
        rows = np.array(self.history, float).reshape(-1, sum(w for _, w in self.SERIES))
        out, k = {}, 0
        for name, w in self.SERIES:
            out[name] = rows[:, k] if w == 1 else rows[:, k:k + w]
            k += w
        out["heave"] = out["position"][:, 2] - self.center_of_gravity[2]
        out["heave_velocity"] = out["velocity"][:, 2]
        return out

    def widths(self) -> dict:
        return {f"body/{self.group}/{k}": w for k, w in self.COLUMNS.items()}

    def sample(self, sim) -> dict:
        """Record at the current time: motion, full-body fluid load, the PTO's force and the
        prescribed force signals'."""
        self.measure(sim)
        g = f"body/{self.group}"
        return {f"{g}/heave": [self.heave], f"{g}/heave_velocity": [self.heave_velocity],
                f"{g}/position": self.X, f"{g}/velocity": self.V,
                f"{g}/rotation": rotation_vector(self.R), f"{g}/angular_velocity": self.W,
                f"{g}/fluid_force": self.fluid_force / self.fraction,
                f"{g}/fluid_moment": self.fluid_moment / self.fraction,
                f"{g}/pto_force": [self.pto_force(sim.t)], f"{g}/signal_force": [self.signal_force(sim.t)]}
