"""A user's SPH tank from a scene file: the validated plain description of a test = "tank" scene.

A ``test = "tank"`` scene (method "sph") describes its own experiment in [sph] sub-tables;
:func:`tank_spec` checks them (unknown keys, types, ranges, what lies where) and returns a
:class:`TankSpec` that :func:`wectool.tanks.general.general_tank` builds. Coordinates [m]:
x along the tank, y across it (3D), z up from the still-water level z = 0. A point is
(x, y, z), or (x, z) in 2D.

    [sph.tank]      dim = 2 | 3, length (x of the end wall), width (3D only), depth (still
                    water), wall_height [depth/2] (walls' top above still water),
                    lattice = "cell" | "node" ["cell"] (particles at (i + 1/2) dp or i dp),
                    fill = "hydrostatic" | "compressed" ["hydrostatic"] (water on the
                    lattice with hydrostatic density, or the pre-compressed lattice of
                    wectool.tanks.fill: walls none, the x ends closed by the piston and
                    the beach or mirrors), mirror [[]] (sides from x_lo, x_hi, y_lo, y_hi
                    that are symmetry planes instead of walls), axisymmetric [false] (2D:
                    x is the radius r of an r-z meridian, its axis the mirror x_lo)
    [sph.beach]     slope (dz/dx) and toe (x where it leaves the floor), or
                    points = [[x, z], ...] (a piecewise-linear bed, x increasing)
    [[sph.damping]] origin (a point on the zone's start plane), direction [[1, 0, 0]]
                    (into the zone), length, rate [10 1/s], factor [[1, 1, 1]] (the weights of
                    the damped velocity components, [u, w] in 2D too):
                    wectool.sph.damping.DampingZone
    [sph.wavemaker] type = "piston", position [0] (x of its face at rest; the tank's left
                    wall moves behind it by its stroke), ramp [2 peak periods] [s],
                    absorb [false] (active absorption, AWAS), reference [position] (x
                    where the wave's phases are given); makes the scene's [waves]
    [[sph.body]]    name [body1, ...], shape = box (size: [x, z] or [x, y, z]) | cylinder
                    (radius, height; 3D) | revolved (profile [[r, z], ...]) | mesh (file,
                    relative to the scene; 3D) | device (the scene's [device] hull; 3D or r-z),
                    position (box, cylinder: its centre; revolved, mesh, device: its body
                    frame), density [kg/m^3] (mass, CoG and inertia from its lattice cells)
                    or mass [kg] (per metre of width in 2D) with optional center_of_gravity
                    and inertia ([Ixx, Iyy, Izz] or 3 x 3), dofs [[]: fixed] (from surge,
                    sway, heave, roll, pitch, yaw; 2D: surge, heave, pitch), offset [0]
                    (initial displacement), pto = {k, c[, max_force]} (F = -k z - c v) or
                    {law = "pi", k_pto, b_pto[, max_force]} (F = k_pto z + b_pto v),
                    force = {signal = ...} (a prescribed heave force, the keys of the
                    scene's [force]), record [true] (its series in the output file);
                    inside the tank, above the bed, apart from the other bodies (their
                    boxes); a body on a mirror plane is symmetric about it (box,
                    cylinder, revolved or a device of revolution, centred on it), half
                    of it simulated, and moves only in the DOFs the mirror keeps
    [[sph.gauge]]   name [gauge1, ...], kind = elevation | pressure | velocity, position
                    in the water, not in a body (for an elevation gauge z is not
                    used and its vertical must miss the bodies)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from wectool.domain.device import DOF_NAMES
from wectool.domain.errors import SceneError

SUBTABLES = ("tank", "beach", "damping", "wavemaker", "body", "gauge")
SHAPES = ("box", "cylinder", "revolved", "mesh", "device")
GAUGE_KINDS = ("elevation", "pressure", "velocity")
GROUPS = ("tank", "piston", "beach")  # the builder's boundary groups; bodies take other names
FILLS = ("hydrostatic", "compressed")
SIDES = ("x_lo", "x_hi", "y_lo", "y_hi")  # the sides of the plan a mirror may replace
SIDE_PLANES = {"x_lo": (0, 1), "x_hi": (0, -1), "y_lo": (1, 1), "y_hi": (1, -1)}  # (axis, simulated side)


@dataclass(frozen=True)
class BedSpec:
    """A beach: ``slope`` (dz/dx) from x = ``toe`` on the floor, or the bed ``points``."""

    slope: float | None = None
    toe: float | None = None
    points: tuple | None = None


@dataclass(frozen=True)
class DampingSpec:
    origin: tuple
    direction: tuple = (1.0, 0.0, 0.0)
    length: float = 1.0
    rate: float = 10.0
    factor: tuple = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class WavemakerSpec:
    """A piston whose face rests at x = ``position`` and makes ``wave`` (the scene's [waves])."""

    wave: object
    position: float = 0.0
    ramp: float | None = None  # None: two peak periods
    absorb: bool = False
    reference: float | None = None  # x [m] where the wave's phases are given (None: the face)


@dataclass(frozen=True)
class PtoSpec:
    """A heave PTO: law "spring_damper" (k [N/m], c [N s/m]) or "pi" (k_pto, b_pto)."""

    law: str
    a: float
    b: float
    max_force: float | None = None


@dataclass(frozen=True)
class BodySpec:
    name: str
    shape: str
    position: tuple
    size: tuple | None = None  # box
    radius: float | None = None  # cylinder
    height: float | None = None  # cylinder
    profile: tuple | None = None  # revolved
    file: Path | None = None  # mesh
    density: float | None = None
    mass: float | None = None
    center_of_gravity: tuple | None = None
    inertia: tuple | None = None  # 3 x 3
    dofs: tuple = ()
    offset: tuple = (0.0, 0.0, 0.0)
    pto: PtoSpec | None = None
    force: object = None  # a prescribed heave force signal (wectool.domain.signals)
    record: bool = True


@dataclass(frozen=True)
class GaugeSpec:
    name: str
    kind: str
    position: tuple


@dataclass(frozen=True)
class TankSpec:
    dim: int
    length: float
    depth: float
    width: float = 0.0
    wall_height: float | None = None
    lattice: str = "cell"
    fill: str = "hydrostatic"
    mirror: tuple = ()  # sides (SIDES) that are symmetry planes
    axisymmetric: bool = False  # 2D r-z: x is the radius
    beach: BedSpec | None = None
    damping: tuple = ()
    wavemaker: WavemakerSpec | None = None
    bodies: tuple = ()
    gauges: tuple = ()
    device: object = field(default=None, compare=False)  # the scene's Device (shape = "device")

    @property
    def top(self) -> float:
        """z [m] of the walls' top."""
        return 0.5 * self.depth if self.wall_height is None else self.wall_height

    def plane(self, side: str) -> float:
        """Coordinate [m] of a side of the plan (x_lo: where the water starts)."""
        return {"x_lo": water_start(self), "x_hi": self.length, "y_lo": 0.0, "y_hi": self.width}[side]


def _point(table, key: str, dim: int, default=None) -> tuple | None:
    """A point or vector: (x, y, z), or (x, z) in 2D (y = 0)."""
    from wectool.scene import numeric_array

    v = table.data.get(key, default)
    if v is None:
        return None
    arr = numeric_array(f"{table.name}.{key}", v)
    if arr.ndim == 1 and dim == 2 and len(arr) == 2:
        return (float(arr[0]), 0.0, float(arr[1]))
    if arr.ndim != 1 or len(arr) != 3:
        raise SceneError(f"{table.name}.{key}", f"{v!r}; expected [x, y, z]" + (" or [x, z]" if dim == 2 else ""))
    if dim == 2 and arr[1] != 0.0:
        raise SceneError(f"{table.name}.{key}", f"{v!r}: a 2D (x-z) tank has y = 0; give [x, z]")
    return tuple(float(c) for c in arr)


def _entries(sph: dict, key: str) -> list:
    v = sph.get(key, [])
    if isinstance(v, dict):
        v = [v]
    if not isinstance(v, list) or not all(isinstance(e, dict) for e in v):
        raise SceneError(f"sph.{key}", f"expected [[sph.{key}]] tables, got {v!r}")
    return v


def tank_spec(scene) -> TankSpec:
    """The validated :class:`TankSpec` of a test = "tank" scene (see the module doc)."""
    from wectool.scene import Table

    sph = scene.sph
    t = Table("sph.tank", sph.get("tank", {}), ("dim", "length", "width", "depth", "wall_height", "lattice", "fill",
                                                "mirror", "axisymmetric"))
    dim = t.integer("dim", 2, 2, 3)
    depth = scene.depth
    length = t.required("length", 0.0, 1e4, low_open=True)
    if dim == 3:
        width = t.required("width", 0.0, 1e4, low_open=True)
    elif t.has("width"):
        raise SceneError("sph.tank.width", "applies to a 3D tank; a 2D (x-z) tank is per metre of width")
    else:
        width = 0.0
    wall = t.num("wall_height", None, 0.0, 1e4, low_open=True)
    lattice = t.choice("lattice", ("cell", "node"), "cell")
    mirror = t.data.get("mirror", [])
    if not isinstance(mirror, list) or not all(m in SIDES for m in mirror) or len(set(mirror)) != len(mirror):
        raise SceneError("sph.tank.mirror", f"{mirror!r}; expected distinct sides from {list(SIDES)}")
    spec = TankSpec(dim=dim, length=length, depth=depth, width=width, wall_height=wall, lattice=lattice,
                    fill=t.choice("fill", FILLS, "hydrostatic"), mirror=tuple(mirror),
                    axisymmetric=t.flag("axisymmetric", False), device=scene.device)
    bed = _beach(Table("sph.beach", sph["beach"], ("slope", "toe", "points")), spec) if "beach" in sph else None
    damping = tuple(_damping(Table(f"sph.damping[{k}]", e, ("origin", "direction", "length", "rate", "factor")), dim)
                    for k, e in enumerate(_entries(sph, "damping")))
    maker = None
    if "wavemaker" in sph:
        maker = _wavemaker(Table("sph.wavemaker", sph["wavemaker"], ("type", "position", "ramp", "absorb",
                                                                      "reference")),
                           scene, spec)
    elif scene.waves is not None:
        raise SceneError("waves", "a tank scene's waves are made by a wavemaker: add [sph.wavemaker]")
    spec = replace(spec, beach=bed, damping=damping, wavemaker=maker)
    bodies = []
    for k, e in enumerate(_entries(sph, "body")):
        bodies.append(_body(Table(f"sph.body[{k}]", e, BODY_KEYS), k, spec, scene))
    _check_apart(bodies, spec)
    names = [b.name for b in bodies]
    for name in names:
        if name in GROUPS or names.count(name) > 1:
            raise SceneError("sph.body.name", f"{name!r} is taken; the bodies need distinct names other than "
                             f"{', '.join(GROUPS)}")
    gauges = [_gauge(Table(f"sph.gauge[{k}]", e, ("name", "kind", "position")), k, spec, bodies)
              for k, e in enumerate(_entries(sph, "gauge"))]
    gnames = [g.name for g in gauges]
    dup = sorted({n for n in gnames if gnames.count(n) > 1})
    if dup:
        raise SceneError("sph.gauge.name", f"{dup[0]!r} is used twice; the gauges need distinct names")
    spec = replace(spec, bodies=tuple(bodies), gauges=tuple(gauges))
    check_layout(spec)
    return spec


def _beach(b, spec: TankSpec) -> BedSpec:
    if b.has("points") == (b.has("slope") or b.has("toe")):
        raise SceneError("sph.beach", "give either slope and toe, or points")
    if b.has("points"):
        from wectool.scene import numeric_array

        p = numeric_array("sph.beach.points", b.data["points"])
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2:
            raise SceneError("sph.beach.points", f"{b.data['points']!r}; expected [[x, z], ...], two or more")
        if np.any(np.diff(p[:, 0]) <= 0):
            raise SceneError("sph.beach.points", "x must increase along the bed")
        if p[0, 0] <= 0 or p[-1, 0] > spec.length or np.any(p[:, 1] < -spec.depth) or np.any(p[:, 1] > spec.top):
            raise SceneError("sph.beach.points", f"the bed must lie in the tank: 0 < x <= length = {spec.length:g} m, "
                             f"-{spec.depth:g} <= z <= {spec.top:g} m (floor to the walls' top)")
        return BedSpec(points=tuple(map(tuple, p.tolist())))
    slope = b.required("slope", 0.0, 100.0, low_open=True)
    toe = b.required("toe", 0.0, spec.length, low_open=True)
    if toe >= spec.length:
        raise SceneError("sph.beach.toe", f"{toe:g} m must lie before the end wall at {spec.length:g} m")
    return BedSpec(slope=slope, toe=toe)


def _damping(z, dim: int) -> DampingSpec:
    origin = _point(z, "origin", dim)
    if origin is None:
        raise SceneError(f"{z.name}.origin", "is required (a point on the plane where the zone starts)")
    direction = _point(z, "direction", dim, [1.0, 0.0, 0.0])
    if not np.linalg.norm(direction) > 0:
        raise SceneError(f"{z.name}.direction", "must be a non-zero vector (pointing into the zone)")
    from wectool.scene import numeric_array

    factor = numeric_array(f"{z.name}.factor", z.data.get("factor", [1.0, 1.0, 1.0]))
    if dim == 2 and factor.shape == (2,):  # [u, w] in 2D
        factor = np.array([factor[0], 0.0, factor[1]])
    if factor.shape != (3,):
        raise SceneError(f"{z.name}.factor", f"{factor.tolist()}; expected [u, v, w]" + (" or [u, w]" if dim == 2 else ""))
    if np.any(factor < 0) or np.any(factor > 1):
        raise SceneError(f"{z.name}.factor", f"{factor.tolist()}; each component in [0, 1]")
    return DampingSpec(origin=origin, direction=direction, length=z.required("length", 0.0, 1e4, low_open=True),
                       rate=z.num("rate", 10.0, 0.0, 1e4), factor=tuple(float(f) for f in factor))


def _wavemaker(w, scene, spec: TankSpec) -> WavemakerSpec:
    w.choice("type", ("piston",), "piston")
    if scene.waves is None:
        raise SceneError("sph.wavemaker", "makes the scene's waves: add a [waves] section")
    position = w.num("position", 0.0, 0.0, spec.length)
    if position >= 0.5 * spec.length:
        raise SceneError("sph.wavemaker.position", f"{position:g} m; the piston's face must lie in the first half "
                         f"of the tank (x < {0.5 * spec.length:g} m)")
    return WavemakerSpec(wave=scene.waves, position=position, ramp=w.num("ramp", None, 0.0, 1e4),
                         absorb=w.flag("absorb", False), reference=w.num("reference", None, -1e4, 1e4))


BODY_KEYS = ("name", "shape", "size", "radius", "height", "profile", "file", "position", "density", "mass",
             "center_of_gravity", "inertia", "dofs", "offset", "pto", "force", "record")
SHAPE_KEYS = {"box": ("size",), "cylinder": ("radius", "height"), "revolved": ("profile",), "mesh": ("file",),
              "device": ()}


def _body(b, k: int, spec: TankSpec, scene) -> BodySpec:
    from wectool.scene import numeric_array

    dim, name = spec.dim, b.text("name", f"body{k + 1}") or f"body{k + 1}"
    shape = b.choice("shape", SHAPES)
    for other, keys in SHAPE_KEYS.items():
        for key in keys:
            if other != shape and b.has(key):
                raise SceneError(f"{b.name}.{key}", f"does not go with shape = {shape!r} (it belongs to {other!r})")
    if dim == 2 and shape in ("cylinder", "mesh", "device") and not (spec.axisymmetric and shape == "device"):
        raise SceneError(f"{b.name}.shape", f"{shape!r} is a 3D body; in a 2D tank use box or revolved (a section)"
                         + ("" if shape == "mesh" else ", or 'device' in an axisymmetric tank"))
    position = _point(b, "position", dim)
    if position is None:
        raise SceneError(f"{b.name}.position", "is required")
    extra: dict = {}
    if shape == "box":
        size = b.vector("size", dim)
        if size is None:
            raise SceneError(f"{b.name}.size", f"is required ({'[x, z]' if dim == 2 else '[x, y, z]'} [m])")
        if np.any(size <= 0):
            raise SceneError(f"{b.name}.size", f"{size.tolist()}; each side > 0 m")
        extra["size"] = (float(size[0]), 0.0, float(size[1])) if dim == 2 else tuple(float(c) for c in size)
    elif shape == "cylinder":
        extra = {"radius": b.required("radius", 0.0, 1e3, low_open=True),
                 "height": b.required("height", 0.0, 1e3, low_open=True)}
    elif shape == "revolved":
        if not b.has("profile"):
            raise SceneError(f"{b.name}.profile", "is required ([[r, z], ...] from the top of the axis outward and down)")
        p = numeric_array(f"{b.name}.profile", b.data["profile"])
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3 or np.any(p[:, 0] < 0):
            raise SceneError(f"{b.name}.profile", "expected three or more [r, z] points with r >= 0")
        extra["profile"] = tuple(map(tuple, p.tolist()))
    elif shape == "mesh":
        path = scene.base / b.text("file")
        if not b.text("file") or not path.is_file():
            raise SceneError(f"{b.name}.file", f"{str(path)!r}: no such mesh file (a closed STL/OBJ, relative to the scene)")
        extra["file"] = path
    elif scene.device is None:
        raise SceneError(f"{b.name}.shape", "'device' needs the scene's [device] section (its hull)")
    density = b.num("density", None, 0.0, 1e5, low_open=True)
    mass = b.num("mass", None, 0.0, 1e9, low_open=True)
    if density is not None and mass is not None:
        raise SceneError(f"{b.name}.mass", "give density or mass, not both")
    if density is None and mass is None and shape != "device":
        raise SceneError(f"{b.name}.density", "give its density [kg/m^3] (mass from its shape) or its mass [kg]")
    inertia = None
    if b.has("inertia"):
        arr = numeric_array(f"{b.name}.inertia", b.data["inertia"])
        if arr.shape == (3,):
            arr = np.diag(arr)
        if arr.shape != (3, 3) or np.any(np.diag(arr) <= 0):
            raise SceneError(f"{b.name}.inertia", "expected [Ixx, Iyy, Izz] > 0 or a 3 x 3 matrix [kg m^2]")
        inertia = tuple(map(tuple, arr.tolist()))
    dofs = b.data.get("dofs", [])
    if not isinstance(dofs, list) or not all(isinstance(d, str) for d in dofs):
        raise SceneError(f"{b.name}.dofs", f"{dofs!r}; expected a list of names from {list(DOF_NAMES)} ([] fixed)")
    allowed = ("surge", "heave", "pitch") if dim == 2 else DOF_NAMES
    bad = [d for d in dofs if d not in allowed]
    if bad or len(set(dofs)) != len(dofs):
        raise SceneError(f"{b.name}.dofs", f"{dofs!r}; distinct names from {list(allowed)}")
    pto = _pto(b, name) if b.has("pto") else None
    force = _force(b, scene) if b.has("force") else None
    for key, v in (("pto", pto), ("force", force)):
        if v is not None and "heave" not in dofs:
            raise SceneError(f"{b.name}.{key}", "acts in heave: the body needs 'heave' in its dofs")
    body = BodySpec(name=name, shape=shape, position=position, density=density, mass=mass,
                    center_of_gravity=_point(b, "center_of_gravity", dim), inertia=inertia, dofs=tuple(dofs),
                    offset=_point(b, "offset", dim, [0.0, 0.0, 0.0]), pto=pto, force=force,
                    record=b.flag("record", True), **extra)
    _check_inside(b.name, body, spec)
    return body


def _pto(b, name: str) -> PtoSpec:
    from wectool.scene import Table

    raw = b.data["pto"]
    if isinstance(raw, dict) and raw.get("law") == "pi":
        p = Table(f"{b.name}.pto", raw, ("law", "k_pto", "b_pto", "max_force"))
        return PtoSpec("pi", p.required("k_pto", -1e9, 1e9), p.required("b_pto", -1e9, 1e9),
                       p.num("max_force", None, 0.0, low_open=True))
    p = Table(f"{b.name}.pto", raw, ("law", "k", "c", "max_force"))
    p.choice("law", ("spring_damper", "pi"), "spring_damper")
    return PtoSpec("spring_damper", p.num("k", 0.0, -1e9, 1e9), p.num("c", 0.0, -1e9, 1e9),
                   p.num("max_force", None, 0.0, low_open=True))


def _force(b, scene):
    """A body's prescribed heave force: the keys of a scene's [force] table."""
    from wectool.scene import FORCE_KEYS, Table, force_signal

    raw = b.data["force"]
    if not isinstance(raw, dict):
        raise SceneError(f"{b.name}.force", f"{raw!r}; expected a table {{signal = ..., ...}}")
    return force_signal(Table(f"{b.name}.force", raw, FORCE_KEYS), scene.base)


def body_bounds(body: BodySpec, spec: TankSpec):
    """(lo, hi) corners [m] of a body's box at its start (position + offset)."""
    from wectool.sph.bodies import shape_bounds

    lo, hi = shape_bounds(body_geometry(body, spec, displaced=True))
    return np.asarray(lo, float), np.asarray(hi, float)


def body_geometry(body: BodySpec, spec: TankSpec, displaced: bool = False):
    """The generator shape of a body at its design position (``displaced``: moved by its
    initial offset, where its particles start)."""
    from wectool.sph.bodies import hull_shape, revolved
    from wectool.sph.generator import Box, Cylinder, Mesh

    p = np.asarray(body.position, float) + (np.asarray(body.offset, float) if displaced else 0.0)
    if body.shape == "box":
        half = 0.5 * np.asarray(body.size, float)
        return Box(tuple(p - half), tuple(p + half))
    if body.shape == "cylinder":
        return Cylinder((p[0], p[1]), body.radius, p[2] - 0.5 * body.height, p[2] + 0.5 * body.height)
    if body.shape == "revolved":
        return revolved(body.profile, offset=tuple(p))
    if body.shape == "mesh":
        return Mesh(body.file, offset=tuple(p))
    return hull_shape(spec.device.hull, tuple(p))


def bed_height(spec: TankSpec, x) -> np.ndarray:
    """z [m] of the bottom at x: the floor, or the beach where it is higher."""
    x = np.asarray(x, float)
    z = np.full_like(x, -spec.depth)
    bed = spec.beach
    if bed is None:
        return z
    if bed.points is not None:
        p = np.asarray(bed.points, float)
        inside = (x >= p[0, 0])
        return np.where(inside, np.maximum(z, np.interp(x, p[:, 0], p[:, 1])), z)
    return np.maximum(z, -spec.depth + bed.slope * (x - bed.toe))


def water_start(spec: TankSpec) -> float:
    """x [m] where the water starts: the piston's face, or the left wall x = 0."""
    return 0.0 if spec.wavemaker is None else spec.wavemaker.position


def _check_inside(field_name: str, body: BodySpec, spec: TankSpec) -> None:
    lo, hi = body_bounds(body, spec)
    x0, cut = water_start(spec), mirror_cuts(body, spec)
    ok = (lo[0] > x0 or "x_lo" in cut) and (hi[0] < spec.length or "x_hi" in cut) and lo[2] > -spec.depth \
        and hi[2] < spec.top
    if spec.dim == 3:
        ok &= (lo[1] > 0.0 or "y_lo" in cut) and (hi[1] < spec.width or "y_hi" in cut)
    if ok and np.any(lo[2] <= bed_height(spec, np.linspace(lo[0], hi[0], 65))):
        ok = False
    if not ok:
        y = f", 0 < y < {spec.width:g}" if spec.dim == 3 else ""
        raise SceneError(f"{field_name}.position", f"the body spans x {lo[0]:.3g}..{hi[0]:.3g}"
                         + (f", y {lo[1]:.3g}..{hi[1]:.3g}" if spec.dim == 3 else "")
                         + f", z {lo[2]:.3g}..{hi[2]:.3g} m: it must lie inside the tank ({x0:g} < x < {spec.length:g}"
                         f"{y}, above the bed and the floor z = -{spec.depth:g}, below the walls' top {spec.top:g} m)")


def mirror_cuts(body: BodySpec, spec: TankSpec) -> tuple:
    """The mirror sides whose plane passes through a body's box at its start."""
    lo, hi = body_bounds(body, spec)
    return tuple(side for side in spec.mirror
                 if lo[SIDE_PLANES[side][0]] < spec.plane(side) < hi[SIDE_PLANES[side][0]])


def body_fraction(body: BodySpec, spec: TankSpec) -> float:
    """The share of a body that is simulated: 1/2 per mirror plane through it (1 in r-z,
    where the axis is the body's own)."""
    return 1.0 if spec.axisymmetric else 0.5 ** len(mirror_cuts(body, spec))


TRANSLATIONS, ROTATIONS = ("surge", "sway", "heave"), ("roll", "pitch", "yaw")


def check_layout(spec: TankSpec) -> None:
    """The options that go together: fill, mirror, axisymmetric, and each body a mirror
    plane cuts (symmetric about it, centred on it, moving only as the mirror allows:
    along the plane and turning about its normal)."""
    if spec.fill not in FILLS:
        raise SceneError("sph.tank.fill", f"{spec.fill!r}; one of {', '.join(FILLS)}")
    bad = [m for m in spec.mirror if m not in SIDES or (spec.dim == 2 and m.startswith("y"))]
    if bad:
        raise SceneError("sph.tank.mirror", f"{bad[0]!r}; sides from {list(SIDES[:2] if spec.dim == 2 else SIDES)}")
    if spec.mirror and spec.lattice != "cell":
        raise SceneError("sph.tank.mirror", "needs lattice = 'cell' (a node lattice puts particles on the plane, "
                         "where their mirror images would double them)")
    if spec.fill == "compressed" and spec.lattice != "cell":
        raise SceneError("sph.tank.fill", "'compressed' lies on the cell lattice (lattice = 'cell')")
    if spec.wavemaker is not None and "x_lo" in spec.mirror:
        raise SceneError("sph.tank.mirror", "x_lo is the piston's side; it cannot also be a mirror")
    if spec.axisymmetric:
        if spec.dim != 2 or "x_lo" not in spec.mirror:
            raise SceneError("sph.tank.axisymmetric", "an r-z tank is 2D (dim = 2) with its axis r = 0 a mirror "
                             "(mirror = ['x_lo', ...])")
        if spec.wavemaker is not None:
            raise SceneError("sph.tank.axisymmetric", "waves from a piston are not axisymmetric: no [sph.wavemaker]")
    for k, body in enumerate(spec.bodies):
        name = f"sph.body[{k}]"
        if spec.axisymmetric:
            if abs(body.position[0]) > 1e-9 or any(abs(c) > 1e-9 for c in body.offset[:2]):
                raise SceneError(f"{name}.position", "an r-z body stands on the axis (x = 0, no sideways offset)")
            if set(body.dofs) - {"heave"}:
                raise SceneError(f"{name}.dofs", f"{list(body.dofs)}: an r-z body moves in heave only")
        for side in mirror_cuts(body, spec):
            axis = SIDE_PLANES[side][0]
            if abs(body.position[axis] + body.offset[axis] - spec.plane(side)) > 1e-9:
                raise SceneError(f"{name}.position", f"the mirror {side} cuts the body off its centre: put its "
                                 f"centre on the plane ({'xy'[axis]} = {spec.plane(side):g} m) or clear of it")
            from wectool.domain.hull import AxisymmetricHull

            symmetric = body.shape in ("box", "cylinder", "revolved") or (
                body.shape == "device" and isinstance(spec.device.hull, AxisymmetricHull))
            if not symmetric:
                raise SceneError(f"{name}.shape", f"the mirror {side} cuts a {body.shape} body, which need not be "
                                 "symmetric about it; a cut body is a box, cylinder, revolved or a device of revolution")
            moves = [d for d in body.dofs if d == TRANSLATIONS[axis] or (d in ROTATIONS and d != ROTATIONS[axis])]
            if moves:
                raise SceneError(f"{name}.dofs", f"{moves}: the mirror {side} keeps only motion along the plane and "
                                 f"rotation about its normal ({ROTATIONS[axis]})")


def _check_apart(bodies, spec: TankSpec) -> None:
    """No two bodies' boxes overlap."""
    boxes = [body_bounds(b, spec) for b in bodies]
    axes = [0, 2] if spec.dim == 2 else [0, 1, 2]
    for i in range(len(bodies)):
        for j in range(i):
            (lo1, hi1), (lo2, hi2) = boxes[i], boxes[j]
            if all(lo1[a] < hi2[a] and lo2[a] < hi1[a] for a in axes):
                raise SceneError(f"sph.body[{i}].position", f"body {bodies[i].name!r} overlaps body "
                                 f"{bodies[j].name!r} (their boxes intersect)")


def _gauge(g, k: int, spec: TankSpec, bodies) -> GaugeSpec:
    name = g.text("name", f"gauge{k + 1}") or f"gauge{k + 1}"
    kind = g.choice("kind", GAUGE_KINDS)
    pos = _point(g, "position", spec.dim)
    if pos is None:
        raise SceneError(f"{g.name}.position", "is required")
    x, y, z = pos
    bed = float(bed_height(spec, [x])[0])
    inside = water_start(spec) < x < spec.length and bed < 0.0 and (spec.dim == 2 or 0.0 < y < spec.width)
    if kind != "elevation":
        inside &= bed < z < 0.0
    for b in bodies:  # an elevation gauge's vertical, another gauge's point, in a body's box
        lo, hi = body_bounds(b, spec)
        if lo[0] <= x <= hi[0] and (spec.dim == 2 or lo[1] <= y <= hi[1]) and \
                (kind == "elevation" or lo[2] <= z <= hi[2]):
            raise SceneError(f"{g.name}.position", f"{list(pos)} lies in body {b.name!r}; "
                             + ("an elevation gauge's vertical must miss the bodies" if kind == "elevation"
                                else f"a {kind} gauge must be in the water"))
    if not inside:
        where = "the water column (x, y in the tank, bed below z = 0)" if kind == "elevation" else \
            f"the water (between the bed, {bed:.3g} m there, and the still-water level z = 0)"
        raise SceneError(f"{g.name}.position", f"{list(pos)} lies outside {where}")
    return GaugeSpec(name, kind, (x, y, 0.0) if kind == "elevation" else pos)
