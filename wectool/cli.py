"""The ``wectool`` command.

User errors (scene files, meshes, parameters) print one line on stderr and exit 2;
tracebacks are for bugs only.
"""

from __future__ import annotations

import argparse
import sys

from wectool import __version__
from wectool.domain.errors import InstabilityError, Interrupted, SceneError


def _cmd_info(args) -> int:
    from wectool.scene import load_scene

    scene = load_scene(args.scene)
    print(format_scene(scene))
    return 0


def format_scene(scene) -> str:
    """A readable table of the scene's device, hydrostatics, PTO/force, waves and tank."""
    rows = [("scene", f"{scene.name}  (test: {scene.test}, method: {scene.method})")]
    if scene.test == "tank":
        return "\n".join(f"{k:<9}  {v}" for k, v in rows + tank_rows(scene))
    dev = scene.device
    hs = dev.hydrostatics()
    rows += [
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


def tank_rows(scene) -> list:
    """The rows of a test = "tank" scene's own tank (validated: wectool.tanks.spec)."""
    from wectool.tanks.options import options

    t = options(scene).tank
    plan = f"{t.length:g} m" + (f" x {t.width:g} m" if t.dim == 3 else "")
    kind = "r-z (axisymmetric)" if t.axisymmetric else f"{t.dim}D"
    rows = [("tank", (f"{kind}, {plan}, depth {t.depth:g} m, walls {t.top:g} m above still water, "
                      f"{t.lattice}-centred lattice, {t.fill} fill"
                      + (f", mirrors {', '.join(t.mirror)}" if t.mirror else "")))]
    if t.beach is not None:
        rows.append(("beach", f"slope {t.beach.slope:g} from x = {t.beach.toe:g} m" if t.beach.points is None else
                     f"bed through {len(t.beach.points)} points"))
    if t.wavemaker is not None:
        rows.append(("wavemaker", f"piston at x = {t.wavemaker.position:g} m"
                     + (", absorbing" if t.wavemaker.absorb else "")))
    rows += [("body", f"{b.name}: {b.shape} at {list(b.position)}, dofs {list(b.dofs) or 'fixed'}"
              + ("" if b.force is None else f", force {type(b.force).__name__}")) for b in t.bodies]
    rows += [("gauge", f"{g.name}: {g.kind} at {list(g.position)}") for g in t.gauges]
    rows += [("damping", f"from {list(z.origin)} along {list(z.direction)}, {z.length:g} m") for z in t.damping]
    return rows


def _scene_and_out(args):
    """The scene and the output folder (--out, else the scene's run.output)."""
    from pathlib import Path

    from wectool.scene import load_scene

    scene = load_scene(args.scene)
    out = Path(args.out) if args.out else Path(scene.run.output)
    if out.exists() and not out.is_dir() and not (args.command == "bem" and out.suffix == ".h5"):
        raise SceneError("--out", f"{out} is a file; give a folder for the outputs")
    return scene, out


def _cmd_run(args) -> int:
    from wectool.runners import METHODS

    scene, out = _scene_and_out(args)
    if args.method:
        import dataclasses

        scene = dataclasses.replace(scene, method=args.method)
    if scene.test == "tank" and scene.method != "sph":
        raise SceneError("--method", f"{scene.method!r}; a test = 'tank' scene is an SPH experiment (method sph)")
    if scene.method not in METHODS:
        raise SceneError("scene.method", f"{scene.method!r} cannot be run here; `wectool run` knows {sorted(METHODS)}")
    if args.resume and scene.method != "sph":
        raise SceneError("--resume", f"only SPH runs keep checkpoints; a {scene.method} run is simply run again")
    check_outputs(scene, out, scene.method, args.overwrite, args.resume)
    hydro = None
    if args.hydro:
        from wectool.cache import scene_hydro

        hydro = scene_hydro(scene, args.hydro)
    kwargs = {"resume": args.resume, "force": args.force} if scene.method == "sph" else {}
    for path in METHODS[scene.method](scene, out, hydro, **kwargs):
        print(f"wrote {path}")
    return 0


def check_outputs(scene, out, stem: str, overwrite: bool, resume: bool) -> None:
    """Refuse to replace a run's files (<out>/<scene>_<stem>.h5, .png) without --overwrite,
    and to start an SPH run over an interrupted one's checkpoint without --resume or
    --overwrite."""
    if overwrite or resume:
        return
    refuse_existing((out / f"{scene.name}_{stem}.h5", out / f"{scene.name}_{stem}.png"), overwrite)
    checkpoint, partial = out / f"{scene.name}_{stem}.checkpoint.h5", out / f"{scene.name}_{stem}.partial.h5"
    if checkpoint.exists():
        raise SceneError(str(checkpoint), "an interrupted run left this file; continue it with --resume, "
                         "or start over with --overwrite")
    if partial.exists():
        raise SceneError(str(partial), "a run stopped before its first checkpoint left this file; start over "
                         "with --overwrite")


def refuse_existing(paths, overwrite: bool) -> None:
    """No output is replaced unless the user asks (--overwrite)."""
    if overwrite:
        return
    for path in paths:
        if path.exists():
            raise SceneError(str(path), "already exists; pass --overwrite to replace it (or --out for another folder)")


def _cmd_gains(args) -> int:
    from wectool.cache import scene_hydro
    from wectool.domain import plots
    from wectool.fast.gains import scene_gain_study

    scene, out = _scene_and_out(args)
    check_grid(args)
    refuse_existing((out / f"{scene.name}_gains.h5", out / f"{scene.name}_gains.png"), args.overwrite)
    study = scene_gain_study(scene, scene_hydro(scene, args.hydro), args.nk, args.nb, args.k_range, args.b_range)
    out.mkdir(parents=True, exist_ok=True)
    k, b, p = study.best
    print(f"{scene.name}: best stable PI gains k_pto = {k:.6g} N/m, b_pto = {b:.6g} N s/m, "
          f"mean absorbed power {p:.6g} W; {100 * (1 - study.stable.mean()):.1f} % of the grid unstable")
    for path in (study.save(out / f"{scene.name}_gains.h5"),
                 plots.gain_contour(study, out / f"{scene.name}_gains.png", title=f"{scene.name}: PI gain study")):
        print(f"wrote {path}")
    return 0


def check_grid(args) -> None:
    """The gain grid's arguments: at least 2 points per axis, ranges MIN < MAX (finite)."""
    import math

    for flag, n in (("--nk", args.nk), ("--nb", args.nb)):
        if n < 2:
            raise SceneError(flag, f"{n}; a gain grid needs at least 2 points per axis")
    for flag, r in (("--k-range", args.k_range), ("--b-range", args.b_range)):
        if r is not None and not (math.isfinite(r[0]) and math.isfinite(r[1]) and r[0] < r[1]):
            raise SceneError(flag, f"{r[0]:g} {r[1]:g}; expected finite MIN < MAX")


def _cmd_bem(args) -> int:
    from pathlib import Path

    from tqdm import tqdm

    from wectool import bem
    from wectool.domain.hydrofiles import harmonic_grid, rigid_inertia

    scene, out = _scene_and_out(args)
    s, dev = scene.bem, scene.device
    path = Path(args.out) if args.out and args.out.endswith(".h5") else out / f"{scene.name}_hydro.h5"
    extra = [Path(p) for p in (args.bemio, args.netcdf) if p]
    refuse_existing([path] + extra, args.overwrite)
    if args.harmonics and s.file is not None:
        raise SceneError("--harmonics", f"the scene's coefficients come from {s.file}; their frequencies are the file's")
    omega = harmonic_grid(args.harmonics[0], _count("--harmonics", args.harmonics[1])) if args.harmonics else s.omega
    path.parent.mkdir(parents=True, exist_ok=True)
    if s.file is not None:
        from wectool.cache import scene_hydro

        hd = scene_hydro(scene)
    else:
        with tqdm(total=len(omega), desc="bem", unit="freq", disable=args.quiet) as bar:
            hd = bem.solve(dev, omega, depth=scene.depth, dofs=tuple(dev.dofs),
                           progress=bar.update, **s.mesh_options(dev.hull))
    print(bem.summary(hd, dev.mass))
    print(f"wrote {hd.save(path)}")
    if args.bemio:
        print(f"wrote {hd.to_bemio(args.bemio, volume=dev.hydrostatics().volume)}")
    if args.netcdf:
        mass = rigid_inertia(dev.mass, dev.inertia, hd.dofs)
        print(f"wrote {hd.to_netcdf(args.netcdf, mass=mass, body_name=dev.name)}")
    return 0


def _count(flag: str, value: float) -> int:
    """A count given on the command line as a number: a whole number >= 1."""
    if not (value >= 1 and float(value).is_integer()):
        raise SceneError(flag, f"{value:g}; the number of harmonics must be a whole number >= 1")
    return int(value)


def _cmd_study(args) -> int:
    from wectool.runners.study import run_study

    run_study(args.scene, out=args.out, sph=not args.no_sph, overwrite=args.overwrite)
    return 0


def _cmd_correct(args) -> int:
    from wectool.runners.correct import run_correction
    from wectool.scene import load_scene

    run_correction(load_scene(args.scene), out=args.out, progress=not args.quiet)
    return 0


def _cmd_validity(args) -> int:
    import numpy as np

    from wectool.fast.coefficients import Correction
    from wectool.hybrid.correction import ViscousCorrection
    from wectool.hybrid.validity import scene_validity
    from wectool.tanks.options import options

    scene, out = _scene_and_out(args)
    corr = ViscousCorrection.load(args.correction) if args.correction else Correction(b_f=args.b_f, cd=args.cd)
    amps = np.geomspace(args.amplitudes[0], args.amplitudes[1], int(args.amplitudes[2]))
    lo, hi, n = args.frequencies if args.frequencies else (scene.bem.f_min, scene.bem.f_max, 12)
    dp = args.dp if args.dp is not None else options(scene).dp
    vmap, paths = scene_validity(scene, corr, amps, np.linspace(lo, hi, int(n)), out, dp=dp)
    for name, err in (("linear", vmap.err_linear), ("corrected", vmap.err_corrected)):
        print(f"{name}: {100 * np.mean(err > vmap.threshold):.0f} % of the grid departs by more than "
              f"{100 * vmap.threshold:g} % from the nonlinear Cummins reference")
    print(f"SPH unreliable (heave < dp = {dp:g} m) on {100 * np.mean(vmap.sph_unreliable):.0f} % of the grid; "
          f"{len(vmap.sph)} SPH points")
    for path in paths:
        print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wectool",
        description="Design toolkit for heaving point-absorber wave energy converters.",
    )
    parser.add_argument("--version", action="version", version=f"wectool {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("study", help="the design study: BEM, SPH radiation run, viscous correction, gain study, "
                       "design sweep, speed vs accuracy -> report.md + PNG")
    p.add_argument("scene", help="study scene file (TOML), e.g. examples/wavebot.toml")
    p.add_argument("--out", help="output folder (default: the scene's run.output)")
    p.add_argument("--no-sph", action="store_true", help="skip the SPH run (and so the correction)")
    p.add_argument("--overwrite", action="store_true", help="replace a sweep file of other settings in the output folder")
    p.set_defaults(func=_cmd_study)

    p = sub.add_parser("correct", help="run the SPH cases of a forced-radiation scene's [correction] table "
                       "(cached runs reused) and fit the viscous correction -> HDF5")
    p.add_argument("scene", help="forced-radiation scene file (TOML), e.g. examples/case130_radiation.toml")
    p.add_argument("--out", help="output folder (default: the scene's run.output)")
    p.add_argument("--quiet", action="store_true", help="no SPH progress bar")
    p.set_defaults(func=_cmd_correct)

    p = sub.add_parser("validity", help="map of where the linear and corrected fast models depart from the "
                       "nonlinear reference (forcing amplitude x frequency) -> HDF5 + PNG")
    p.add_argument("scene", help="scene file (TOML): its device, [bem] band, tank depth and [sph] dp")
    p.add_argument("--out", help="output folder (default: the scene's run.output)")
    p.add_argument("--correction", help="ViscousCorrection HDF5 (from `wectool correct`); its SPH runs become points")
    p.add_argument("--cd", type=float, default=0.0, help="quadratic drag coefficient without --correction")
    p.add_argument("--b-f", type=float, default=0.0, help="linear friction [N s/m] without --correction")
    p.add_argument("--amplitudes", type=float, nargs=3, default=(10.0, 5000.0, 12), metavar=("MIN", "MAX", "N"),
                   help="forcing amplitudes [N], log-spaced")
    p.add_argument("--frequencies", type=float, nargs=3, metavar=("MIN", "MAX", "N"),
                   help="forcing frequencies [Hz] (default: the [bem] band, 12)")
    p.add_argument("--dp", type=float, help="SPH particle spacing [m] for the unreliable region (default: the scene's)")
    p.set_defaults(func=_cmd_validity)

    p = sub.add_parser("info", help="print a scene's device, hydrostatics, PTO and waves")
    p.add_argument("scene", help="scene file (TOML)")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("run", help="run a scene with its method (frequency, cummins, sph) -> HDF5 + PNG")
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--out", help="output folder (default: the scene's run.output)")
    p.add_argument("--hydro", help="HydroData HDF5 file to use instead of running the BEM")
    p.add_argument("--method", choices=("cummins", "frequency", "sph"),  # the keys of wectool.runners.METHODS
                   help="run with this method instead of the scene's")
    p.add_argument("--overwrite", action="store_true", help="replace the files of an earlier run of the scene")
    p.add_argument("--resume", action="store_true", help="SPH: continue an interrupted run from its checkpoint")
    p.add_argument("--force", action="store_true", help="SPH: run even if the memory estimate exceeds the free memory")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("gains", help="PI gain study (k_pto x b_pto) for a scene's waves -> HDF5 + PNG")
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--out", help="output folder (default: the scene's run.output)")
    p.add_argument("--hydro", help="HydroData HDF5 file to use instead of running the BEM")
    p.add_argument("--nk", type=int, default=201, help="grid points in k_pto")
    p.add_argument("--nb", type=int, default=201, help="grid points in b_pto")
    p.add_argument("--k-range", type=float, nargs=2, metavar=("MIN", "MAX"), help="k_pto range [N/m]")
    p.add_argument("--b-range", type=float, nargs=2, metavar=("MIN", "MAX"), help="b_pto range [N s/m]")
    p.add_argument("--overwrite", action="store_true", help="replace the files of an earlier gain study")
    p.set_defaults(func=_cmd_gains)

    p = sub.add_parser("bem", help="BEM radiation/diffraction for a scene's device and [bem] band -> HDF5")
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--out", help="output .h5 file or folder (default: the scene's run.output)")
    p.add_argument("--bemio", metavar="PATH", help="also write the WEC-Sim BEMIO .h5 layout to PATH")
    p.add_argument("--netcdf", metavar="PATH", help="also write the Capytaine/WecOptTool NetCDF layout to PATH "
                   "(inertia from the scene's device)")
    p.add_argument("--harmonics", type=float, nargs=2, metavar=("F1", "N"),
                   help="solve at omega = 2 pi F1 (1..N) [Hz] instead of the [bem] band (WecOptTool's grid)")
    p.add_argument("--overwrite", action="store_true", help="replace earlier coefficient files")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_bem)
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
    except Interrupted as exc:
        again = f"; continue with `wectool run {args.scene} --resume`" if args.command == "run" else ""
        print(f"wectool: {exc}{again}", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("wectool: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
