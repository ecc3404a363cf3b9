"""The ``wectool`` command.

User errors (scene files, meshes, parameters) print one line on stderr and exit 2;
tracebacks are for bugs only.
"""

from __future__ import annotations

import argparse
import sys

from . import __version__
from .errors import InstabilityError, SceneError


def _cmd_info(args) -> int:
    from .scene import load_scene

    scene = load_scene(args.scene)
    print(format_scene(scene))
    return 0


def format_scene(scene) -> str:
    """A readable table of the scene's device, hydrostatics, PTO/force, waves and tank."""
    dev = scene.device
    hs = dev.hydrostatics()
    rows = [
        ("scene", f"{scene.name}  (test: {scene.test}, method: {scene.method})"),
        ("device", dev.name),
        ("hull", f"{type(dev.hull).__name__}: max radius {dev.hull.max_radius:.4f} m, draft {dev.hull.draft:.4f} m"),
        ("mass", f"{dev.mass:.2f} kg"),
        ("DOFs", ", ".join(dev.dofs)),
        ("displaced volume", f"{hs.volume:.6f} m^3  (displaced mass {hs.displaced_mass:.1f} kg)"),
        ("waterplane area", f"{hs.waterplane_area:.6f} m^2"),
        ("centre of buoyancy", "(" + ", ".join(f"{c:.4f}" for c in hs.center_of_buoyancy) + ") m"),
        ("heave stiffness", f"{hs.stiffness:.1f} N/m"),
        ("equilibrium", f"buoyancy - weight = {dev.g * (dev.rho * hs.volume - dev.mass):.1f} N"),
    ]
    for label, obj in (("PTO", scene.pto), ("force", scene.force)):
        if obj is not None:
            rows.append((label, ", ".join(f"{k} = {v}" for k, v in obj.describe().items())))
    if scene.waves is not None:
        w = scene.waves
        if hasattr(w, "height"):
            rows.append(("waves", f"regular H = {w.height:g} m, T = {w.period:g} s, L = {w.length:.3f} m"))
        else:
            rows.append(("waves", f"irregular Hs = {w.hs:g} m, Tp = {w.tp:g} s, gamma = {w.gamma:g}, seed = {w.seed}"))
    rows.append(("water depth", "infinite" if scene.depth == float("inf") else f"{scene.depth:g} m"))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wectool",
        description="Design toolkit for heaving point-absorber wave energy converters.",
    )
    parser.add_argument("--version", action="version", version=f"wectool {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("info", help="print a scene's device, hydrostatics, PTO and waves")
    p.add_argument("scene", help="scene file (TOML)")
    p.set_defaults(func=_cmd_info)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return int(exc.code or 0)
    try:
        return int(args.func(args) or 0)
    except SceneError as exc:
        print(f"wectool: error: {exc}", file=sys.stderr)
        return 2
    except InstabilityError as exc:
        print(f"wectool: unstable: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("wectool: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
