"""Speed against accuracy of every method on Case130 (forced radiation) and Case149 (waves + PI PTO).

Rows, each timed here (SPH: its recorded wall time):
    BEM at 3 meshes      (2 with --quick) the frequency-domain heave from that mesh's coefficients (runtime: the BEM)
    frequency domain     linear and with the viscous correction (describing function)
    Cummins              linear and with the correction as a true quadratic force
    SPH                  at the quick preset's dp and 0.75 of it (through the SPH run cache)
Error against the finest SPH run of the scene: the heave's first-harmonic amplitude error
|A - A_ref| / A_ref and 1 - d1 (Willmott) over the comparison window (the record's second
half in calm water; after the wave front's arrival in waves). One PNG per scene (runtime
log x, error log y, one marker per method and setting) and a Markdown table.

The correction: --correction FILE (e.g. from `wectool correct`), else fitted from the
Case130 reference run (one amplitude: friction only, as in the design study).

--quick: the cheap rows plus one coarse SPH run (Case130, dp 0.2 m, 4 s; under a minute,
instant once cached). Case149 then has no SPH run: its amplitude reference is the published
SPH heave amplitude (0.02 m at dp 0.02 m, Ropero-Giralda et al. 2021) and 1 - d1 is not
available. SPH runs are cached (wectool.cache), so a rerun costs only the fast rows. The
full cases (each SPH run takes tens of minutes to about an hour on two cores):

    python benchmarks/speed_accuracy.py --scenes Case130 --duration Case130=26 --dp Case130=0.04,0.03
    python benchmarks/speed_accuracy.py --scenes Case149 --duration Case149=11 \
        --dp Case149=0.1,0.085 --correction runs/wavebot_study/correction.h5

(11 s covers Case149's comparison window from 7.9 s, two wave periods; the correction is the
one the design study fits.) Both Case149 dps are coarser than the 0.055 m its 0.11 m wave
needs (the run warns: SPH damps a wave spanning 1.1-1.3 particles), so part of the fast
models' error there is the reference's weak wave.

Output: the rows on stdout and as a Markdown table in DIR/speed_accuracy.md, then one
``name: value unit`` line per row, name = <scene>_<method>_<setting>: ``..._runtime`` [s],
``..._amplitude_error`` [-] and ``..._one_minus_d1`` [-] (the last two where defined).

    python benchmarks/speed_accuracy.py [--quick] [--out DIR] [--correction FILE] [--scenes ...] [--dp DP | NAME=DP,DP ...] [--duration S | NAME=S ...]
"""

from __future__ import annotations

import argparse
import copy
import math
import re
from pathlib import Path

import numpy as np

from wectool.cache import cached_bem, cached_sph
from wectool.domain.plots import speed_accuracy
from wectool.fast.frequency import FrequencyModel
from wectool.hybrid.correction import ViscousCorrection, correction_from_runs
from wectool.hybrid.speedaccuracy import Row, bem_rows, fast_rows, heave_errors, scene_frequency
from wectool.scene import load_scene, scene_from_dict
from wectool.tanks.options import options
from wectool.tanks.run import read_series
from wectool.validation import references

ROOT = Path(__file__).resolve().parents[1]
SCENES = {"Case130": ROOT / "examples" / "case130_radiation.toml", "Case149": ROOT / "examples" / "case149_closed_loop.toml"}
PANELS = {"quick": (0.15, 0.1), "full": (0.15, 0.1, 0.06)}  # [m]


def sph_scene(scene, dp: float, duration: float | None):
    raw = copy.deepcopy(scene.raw)
    raw.setdefault("sph", {})["dp"] = dp
    if duration is not None:
        raw["sph"]["duration"] = duration
    return scene_from_dict(raw, base=scene.path.parent, path=scene.path)


def comparison_start(series) -> float:
    """The wave front's arrival (recorded by the SPH analysis) or half the record."""
    return max(float(series["attrs"].get("comparison_start_s", 0.0)), 0.5 * float(series["time"][-1]))


def sph_runs(scene, dps, duration, hydro) -> list:
    """(dp, series) of the scene's SPH runs at each dp, through the SPH run cache."""
    runs = []
    for dp in dps:
        run = sph_scene(scene, dp, duration)
        print(f"{scene.name}: SPH dp = {dp:g} m, {options(run).duration:g} s ...", flush=True)
        h5, reused = cached_sph(run, progress=False)
        print(f"{scene.name}:   {'cached' if reused else 'ran'} {h5}", flush=True)
        runs.append((dp, read_series(h5)))
    return runs


def scene_rows(scene, runs, correction, hydro, panels):
    """All rows of one scene and the reference's description."""
    f = scene_frequency(scene)
    depth = scene.depth
    rows = []
    if runs:
        dp_ref, ref = min(runs, key=lambda r: r[0])
        t0 = comparison_start(ref)
        ref_text = f"finest SPH run here, dp = {dp_ref:g} m"
    else:
        paper = references.wavebot_study()["dynamic_case149_mask3"]
        dp_ref, t0 = None, 0.0
        t = np.linspace(0, 20 / f, 2001)
        ref = {"time": t, "heave": paper["heave_amplitude_m"] * np.cos(2 * np.pi * f * t)}
        ref_text = f"published SPH heave amplitude {paper['heave_amplitude_m']:g} m (dp {paper['sph_dp_cm']:g} cm); 1 - d1 n/a"
    rows += bem_rows(scene.device, scene.bem.omega, depth, panels, f, scene=scene, reference=ref, t_start=t0)
    rows += fast_rows(scene, hydro, ref, correction, t_start=t0)
    if dp_ref is None:  # an amplitude-only reference has no phase or waveform to compare
        rows = [Row(r.method, r.setting, r.runtime, r.amplitude_error, math.nan) for r in rows]
    for dp, s in runs:
        if dp == dp_ref:
            rows.append(Row("SPH", f"dp = {dp:g} m (reference)", float(s["attrs"]["wall_s"]), math.nan, math.nan))
            continue
        keep = ref["time"] >= t0
        rows.append(Row("SPH", f"dp = {dp:g} m", float(s["attrs"]["wall_s"]),
                        *heave_errors(s["time"], s["heave"], ref["time"][keep], ref["heave"][keep], f)))
    return rows, ref_text


def correction_from_reference(scene, hydro, runs):
    """Friction fitted to the finest Case130 SPH run (one amplitude: no drag)."""
    dp, s = min(runs, key=lambda r: r[0])
    records = [{"time": s["time"], "force": s["signal_force"], "velocity": s["heave_velocity"], "signal": scene.force,
                "label": f"Case130 SPH dp {dp:g} m", "dp": dp}]
    return correction_from_runs(records, FrequencyModel(scene.device, hydro).impedance,
                                scene.device.hydrostatics().waterplane_area, rho=scene.device.rho)


def per_scene(items, scenes, parse, option: str) -> dict:
    """Values of an option given for every scene (VALUE: key None) or per scene (NAME=VALUE)."""
    out = {}
    for item in items:
        name, _, value = item.partition("=") if "=" in item else ("", "", item)
        if name and name not in scenes:
            raise SystemExit(f"{option} {item}: unknown scene {name!r}; one of {', '.join(sorted(scenes))}")
        try:
            out[name or None] = parse(value)
        except ValueError:
            raise SystemExit(f"{option} {item}: expected a number, or NAME=number") from None
    return out


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="cheap rows plus one coarse Case130 SPH run")
    ap.add_argument("--out", default=str(ROOT / "runs" / "speed_accuracy"), help="folder for PNG and table")
    ap.add_argument("--correction", help="ViscousCorrection HDF5 (default: fitted to the Case130 reference run)")
    ap.add_argument("--duration", nargs="+", default=[],
                    help="simulated SPH time [s] for every scene, or per scene as NAME=S (e.g. Case149=11); "
                         "default: the scene's (--quick 4 s)")
    ap.add_argument("--scenes", nargs="+", choices=sorted(SCENES), default=sorted(SCENES), help="which scenes")
    ap.add_argument("--dp", nargs="+", default=[],
                    help="SPH dps [m] for every scene, or per scene as NAME=DP,DP (e.g. Case149=0.1,0.085); default: "
                         "--quick 0.2 m for Case130, else the quick preset's dp and 0.75 of it")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    durations = per_scene(args.duration, SCENES, float, "--duration")
    dps = per_scene(args.dp, SCENES, lambda v: [float(x) for x in v.split(",")], "--dp")

    def plan(scene):
        """(dps, duration) of the scene's SPH runs: --quick one coarse short Case130 run; else
        the quick preset's dp (of the mode the scene runs in) and 0.75 of it."""
        duration = durations.get(scene.name, durations.get(None))
        chosen = dps.get(scene.name, dps.get(None))
        if args.quick:
            return (chosen or [0.2], duration or 4.0) if scene.force is not None else ([], None)
        dp = options(scene).dp
        return chosen or [dp, round(0.75 * dp, 4)], duration
    correction = ViscousCorrection.load(args.correction) if args.correction else None
    table = ["| scene | method | setting | runtime [s] | amplitude error | 1 - d1 |", "|---|---|---|---|---|---|"]
    lines = []
    for name in args.scenes:
        scene = load_scene(SCENES[name])
        b = scene.bem
        hydro = cached_bem(scene.device, b.omega, depth=scene.depth, panel_size=b.panel_size, lid=b.lid)
        runs = sph_runs(scene, *plan(scene), hydro)
        if correction is None and runs and scene.force is not None:  # fitted to the reference run, used for both scenes
            correction = correction_from_reference(scene, hydro, runs)
            print(f"correction from the {min(r[0] for r in runs):g} m SPH run: b_f = {correction.b_f(1.0):.1f} N s/m, "
                  f"Cd = {correction.cd:.3g} ({correction.notes or 'fitted'})")
        rows, ref_text = scene_rows(scene, runs, correction, hydro, PANELS["quick" if args.quick else "full"])
        png = speed_accuracy(rows, out / f"speed_accuracy_{name}.png", f"{name}: error against the {ref_text}")
        print(f"\n{name} (reference: {ref_text}); wrote {png}")
        for r in rows:
            print(f"  {r.method:<17} {r.setting:<32} {r.runtime:10.3g} s   amplitude {r.amplitude_error:9.3g}   "
                  f"1 - d1 {r.one_minus_d1:9.3g}")
            table.append(f"| {name} | {r.method} | {r.setting} | {r.runtime:.3g} | {r.amplitude_error:.3g} | "
                         f"{r.one_minus_d1:.3g} |")
            key = f"{slug(name)}_{slug(r.method)}_{slug(r.setting)}"
            lines.append(f"{key}_runtime: {r.runtime:.4g} s")
            if math.isfinite(r.amplitude_error):
                lines.append(f"{key}_amplitude_error: {r.amplitude_error:.4g} -")
            if math.isfinite(r.one_minus_d1):
                lines.append(f"{key}_one_minus_d1: {r.one_minus_d1:.4g} -")
    (out / "speed_accuracy.md").write_text("\n".join(table) + "\n")
    print(f"\nwrote {out / 'speed_accuracy.md'}\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
