"""The device: a hull, a rigid-body mass and its degrees of freedom.

One Device feeds every model (BEM, frequency domain, Cummins, SPH). SI units, z up,
still water at z = 0; the hull is given at its design (equilibrium) position.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wectool.domain.errors import SceneError, check_range
from wectool.domain.hull import AxisymmetricHull, MeshHull

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
RHO_WATER = 1000.0
GRAVITY = 9.81


@dataclass(frozen=True)
class Hydrostatics:
    """Linear hydrostatics at the design position."""

    volume: float  # displaced volume [m^3]
    waterplane_area: float  # [m^2]
    center_of_buoyancy: np.ndarray  # (x, y, z) [m]
    stiffness: float  # heave stiffness rho*g*A_wp [N/m]
    displaced_mass: float  # rho*V [kg]


@dataclass(frozen=True)
class Device:
    """A floating rigid body: hull, mass [kg], centre of gravity [m], inertia [kg m^2], DOFs."""

    hull: AxisymmetricHull | MeshHull
    mass: float
    dofs: tuple = ("heave",)
    center_of_gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray | None = None
    name: str = "device"
    rho: float = RHO_WATER
    g: float = GRAVITY

    def __post_init__(self):
        check_range("device.mass", self.mass, 0.0, low_open=True)
        check_range("device.rho", self.rho, 1.0)
        check_range("device.g", self.g, 0.0, low_open=True)
        dofs = tuple(self.dofs)
        bad = [d for d in dofs if d not in DOF_NAMES]
        if bad or not dofs or len(set(dofs)) != len(dofs):
            raise SceneError("device.dofs", f"{list(dofs)} is not allowed; choose distinct names from {list(DOF_NAMES)}")
        object.__setattr__(self, "dofs", dofs)
        cog = np.asarray(self.center_of_gravity, dtype=float).reshape(3)
        object.__setattr__(self, "center_of_gravity", cog)
        if self.inertia is None:
            object.__setattr__(self, "inertia", self._default_inertia())
        else:
            inertia = np.asarray(self.inertia, dtype=float)
            if inertia.shape == (3,):
                inertia = np.diag(inertia)
            if inertia.shape != (3, 3) or np.any(np.linalg.eigvalsh(0.5 * (inertia + inertia.T)) <= 0):
                raise SceneError("device.inertia", "must be 3 positive moments or a positive-definite 3x3 matrix [kg m^2]")
            object.__setattr__(self, "inertia", inertia)

    def _default_inertia(self) -> np.ndarray:
        """Inertia of a uniform solid cylinder spanning the hull's radius and height."""
        r = self.hull.max_radius
        h = self.hull.z_top + self.hull.draft
        ixx = self.mass * (3 * r**2 + h**2) / 12.0
        return np.diag([ixx, ixx, 0.5 * self.mass * r**2])

    @property
    def is_axisymmetric(self) -> bool:
        return isinstance(self.hull, AxisymmetricHull)

    def hydrostatics(self) -> Hydrostatics:
        vol = self.hull.submerged_volume(0.0)
        awp = self.hull.waterplane_area(0.0)
        return Hydrostatics(
            volume=vol,
            waterplane_area=awp,
            center_of_buoyancy=self.hull.center_of_buoyancy(0.0),
            stiffness=self.rho * self.g * awp,
            displaced_mass=self.rho * vol,
        )

    def submerged_volume(self, z: float) -> float:
        """Exact displaced volume [m^3] at heave offset z [m] (body raised by z)."""
        return self.hull.submerged_volume(z)

    def restoring_force(self, z: float) -> float:
        """Nonlinear heave force buoyancy - weight [N] at heave offset z, from the real hull."""
        return self.rho * self.g * self.hull.submerged_volume(z) - self.mass * self.g

    def restoring_table(self, amplitude: float, n: int = 401):
        """(z, F) table of :meth:`restoring_force` over [-amplitude, amplitude] for fast lookup."""
        z = np.linspace(-amplitude, amplitude, n)
        return z, np.array([self.restoring_force(zi) for zi in z])


def float_device(radius: float = 0.88, wall_draft: float = 0.16, cone_depth: float = 0.37,
                 bottom_radius: float = 0.35, mass: float | None = None, freeboard: float = 0.2,
                 name: str = "float") -> Device:
    """The WaveBot family: a vertical cylinder over a truncated cone with a flat bottom.

    ``radius`` [m] of the cylinder, which runs from ``freeboard`` above the waterline down to
    ``-wall_draft``; a cone of height ``cone_depth`` narrows it to ``bottom_radius``. With
    ``mass=None`` the float is neutrally buoyant at z = 0 (mass = rho * displaced volume).
    """
    check_range("device.radius", radius, 0.0, low_open=True)
    check_range("device.wall_draft", wall_draft, 0.0)
    check_range("device.cone_depth", cone_depth, 0.0)
    check_range("device.bottom_radius", bottom_radius, 0.0, radius)
    check_range("device.freeboard", freeboard, 0.0, low_open=True)
    if wall_draft + cone_depth <= 0:
        raise SceneError("device.cone_depth", "wall_draft + cone_depth must be > 0: the hull needs a submerged part")
    draft = wall_draft + cone_depth
    pts = [(0.0, freeboard), (radius, freeboard), (radius, -wall_draft)]
    if cone_depth > 0:
        pts.append((bottom_radius, -draft))
    if pts[-1][0] > 0:
        pts.append((0.0, -draft))
    hull = AxisymmetricHull(np.array(pts), name=name)
    if mass is None:
        mass = RHO_WATER * hull.submerged_volume(0.0)
    return Device(hull, mass=mass, name=name)


def wavebot(freeboard: float = 0.2, mass: float = 858.0) -> Device:
    """The Sandia 1/17-scale WaveBot float (reference/wavebot_paper.json).

    Vertical cylinder r = 0.88 m from above the waterline to z = -0.16 m, cone to r = 0.35 m
    at z = -0.53 m, flat bottom; 858 kg; heave only. ``freeboard`` [m] is the dry height of
    the cylinder above z = 0 (not wetted in linear theory; used by nonlinear hydrostatics
    and SPH).
    """
    return float_device(0.88, 0.16, 0.37, 0.35, mass=mass, freeboard=freeboard, name="WaveBot")
