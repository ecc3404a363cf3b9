"""The WaveBot design study, end to end, on one machine in a few minutes.

    1. BEM coefficients of the scene's device (radiation-tank and wave-tank depths)
    2. intrinsic impedance and resonance
    3. a quick SPH forced-radiation run (Case130 by default; through the SPH run cache,
       so a rerun with the same scene, settings and code reuses it) and its impedance
    4. the viscous correction: Re(Zi_SPH - Zi_BEM) fitted as friction (+ drag if several
       amplitudes are given)
    5. the corrected model's PI gain study for the scene's wave (Case149)
    6. a small design sweep with the correction applied
    7. speed against accuracy of every method on Case130
    -> <out>/report.md with PNG figures, and the data files beside it.

The [study] table of the scene (all optional): radiation = scene file of the SPH radiation
run (relative to the scene) ["case130_radiation.toml"], sph_dp [m] [0.052], sph_duration
[s] [12.0], gains = [nk, nb] [[81, 81]], sweep = {radius = [...], wall_draft = [...], ...}
(hull parameters of wectool.hybrid.design), sweep_n_freq [20], sweep_panel_size [0.1 m],
executor ["process"], workers, bem_panel_sizes (speed-accuracy chart) [[0.15, 0.1, 0.05]].
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wectool.domain.errors import SceneError, check_range

KEYS = ("radiation", "sph_dp", "sph_duration", "gains", "sweep", "sweep_n_freq", "sweep_panel_size", "executor",
        "workers", "bem_panel_sizes")


@dataclass
class StudyOptions:
    radiation: Path
    sph_dp: float = 0.052  # WaveBot in r-z: 0.0518 m, the wall-cone corner off the lattice phase that adds damping
    sph_duration: float = 12.0
    gains: tuple = (81, 81)
    sweep: dict = field(default_factory=lambda: {"radius": [0.7, 0.88, 1.05], "wall_draft": [0.1, 0.16, 0.25]})
    sweep_n_freq: int = 20
    sweep_panel_size: float = 0.1
    executor: str = "process"
    workers: int | None = None
    bem_panel_sizes: tuple = (0.15, 0.1, 0.05)


def study_options(scene) -> StudyOptions:
    from wectool.scene import check_table

    raw = check_table("study", scene.raw.get("study", {}), KEYS)
    base = scene.path.parent if scene.path else Path(".")
    opts = StudyOptions(radiation=base / str(raw.get("radiation", "case130_radiation.toml")))
    if "sph_dp" in raw:
        opts.sph_dp = check_range("study.sph_dp", raw["sph_dp"], 0.005, 0.3)
    if "sph_duration" in raw:
        opts.sph_duration = check_range("study.sph_duration", raw["sph_duration"], 1.0, 1e5)
    if "gains" in raw:
        g = raw["gains"]
        if not (isinstance(g, list) and len(g) == 2 and all(isinstance(n, int) and 2 <= n <= 2001 for n in g)):
            raise SceneError("study.gains", f"{g!r}; expected [nk, nb], integers in [2, 2001]")
        opts.gains = tuple(g)
    if "sweep" in raw:
        if not isinstance(raw["sweep"], dict) or not raw["sweep"]:
            raise SceneError("study.sweep", "expected a table of hull parameters -> lists of values")
        opts.sweep = raw["sweep"]
    if "sweep_n_freq" in raw:
        opts.sweep_n_freq = int(check_range("study.sweep_n_freq", raw["sweep_n_freq"], 5, 200))
    if "sweep_panel_size" in raw:
        opts.sweep_panel_size = check_range("study.sweep_panel_size", raw["sweep_panel_size"], 0.02, 0.5)
    if "executor" in raw:
        opts.executor = str(raw["executor"])
    if "workers" in raw:
        opts.workers = int(check_range("study.workers", raw["workers"], 1, 1024))
    if "bem_panel_sizes" in raw:
        opts.bem_panel_sizes = tuple(check_range("study.bem_panel_sizes", v, 0.01, 0.5) for v in raw["bem_panel_sizes"])
    return opts


class _Log:
    """Prints numbered steps with their wall time, and collects the report's lines."""

    def __init__(self, n_steps: int):
        self.n, self.k, self.lines, self.t0 = n_steps, 0, [], time.perf_counter()

    def step(self, text: str):
        self.k += 1
        print(f"[{self.k}/{self.n}] {text}  (t = {time.perf_counter() - self.t0:.0f} s)", flush=True)

    def say(self, text: str = ""):
        print("      " + text if text else "", flush=True)
        self.lines.append(text)


def _sph_radiation_scene(opts: StudyOptions):
    from wectool.scene import load_scene, scene_from_dict

    base = load_scene(opts.radiation)
    raw = copy.deepcopy(base.raw)
    raw.setdefault("sph", {}).update({"preset": "quick", "dp": opts.sph_dp, "duration": opts.sph_duration})
    raw["scene"]["method"] = "sph"
    return scene_from_dict(raw, base=opts.radiation.parent, path=opts.radiation)


def run_study(path, out=None, sph: bool = True, overwrite: bool = False) -> Path:
    """Run the design study of the scene file ``path``; returns the report path. An existing
    sweep file of other settings in ``out`` is replaced only with ``overwrite``."""
    from wectool.cache import cached_bem, cached_sph
    from wectool.domain import plots
    from wectool.domain.waves import RegularWave
    from wectool.fast.frequency import FrequencyModel
    from wectool.fast.gains import gain_study_regular
    from wectool.hybrid.correction import correction_from_runs, describing_factor
    from wectool.hybrid.design import SweepSettings, design_sweep, grid_points
    from wectool.scene import load_scene

    scene = load_scene(path)
    opts = study_options(scene)
    if not isinstance(scene.waves, RegularWave) or scene.pto is None:
        raise SceneError("study", "the study scene needs regular [waves] and a [pto] (the Case149 setting)")
    out = Path(out if out is not None else scene.run.output)
    out.mkdir(parents=True, exist_ok=True)
    log = _Log(7)
    dev, bem = scene.device, scene.bem
    if bem.file is not None:
        raise SceneError("bem.file", "the study runs its own BEM at two depths; give it the [bem] band, not a file")
    rad_scene = _sph_radiation_scene(opts)
    f_rad = rad_scene.force.frequency

    log.step(f"BEM: {dev.name}, {bem.n_freq} frequencies {bem.f_min:g}-{bem.f_max:g} Hz, {bem.mesh_label(dev.hull)}")
    t0 = time.perf_counter()
    hydro_rad = cached_bem(dev, bem.omega, depth=rad_scene.depth, **bem.mesh_options(dev.hull))
    hydro_wave = cached_bem(dev, bem.omega, depth=scene.depth, **bem.mesh_options(dev.hull))
    log.say(f"BEM at depths {rad_scene.depth:g} m and {scene.depth:g} m: {hydro_rad.mesh.get('panels')} panels, "
            f"{time.perf_counter() - t0:.1f} s (cached runs are instant)")

    log.step("impedance and resonance")
    model_rad = FrequencyModel(dev, hydro_rad)
    f_res = model_rad.resonance() / (2 * math.pi)
    a33 = float(model_rad.coeffs.added_mass(2 * math.pi * f_res))
    f_undamped = math.sqrt(model_rad.stiffness / (dev.mass + a33)) / (2 * math.pi)
    log.say(f"resonance (Im Zi = 0) at {f_res:.4f} Hz, depth {rad_scene.depth:g} m; "
            f"sqrt(K/(M + A33))/(2 pi) = {f_undamped:.4f} Hz; the study reads about 0.65 Hz")

    freq = np.linspace(bem.f_min, bem.f_max, 200)
    zi_bem = model_rad.impedance(2 * np.pi * freq)
    z_bem_rad = complex(model_rad.impedance(2 * np.pi * f_rad))
    correction, sph_point, sph_series = None, None, None
    from wectool.tanks.options import options as sph_options
    from wectool.tanks.run import read_series

    dp = sph_options(rad_scene).dp  # the run's dp: an r-z run rounds it to the waterline
    log.step(f"SPH radiation run {rad_scene.name} (dp = {dp:.4g} m, {opts.sph_duration:g} s)")
    if sph:
        h5, reused = cached_sph(rad_scene, progress=False)  # an identical earlier run is reused
        if reused:
            log.say(f"reused the cached SPH run {h5}")
        sph_series = read_series(h5)
        record = {"time": sph_series["time"], "force": sph_series["signal_force"], "velocity": sph_series["heave_velocity"],
                  "signal": rad_scene.force, "label": str(h5), "dp": opts.sph_dp}
        correction = correction_from_runs([record], model_rad.impedance, dev.hydrostatics().waterplane_area,
                                          rho=dev.rho, provenance={"scene": rad_scene.name})
        run = correction.provenance["runs"][0]
        z_sph = complex(run["zi_re"][0], run["zi_im"][0])
        v_amp = run["v_factor"] / describing_factor(1.0)
        sph_point = (f_rad, z_sph)
        log.say(f"SPH: {int(sph_series['attrs'].get('particles', 0))} particles, "
                f"{float(sph_series['attrs'].get('wall_s', math.nan)):.0f} s wall; Zi({f_rad:g} Hz) = {z_sph:.1f} N s/m "
                f"(BEM {z_bem_rad:.1f}); |v| = {v_amp:.3f} m/s")

        log.step("viscous correction")
        delta = z_sph.real - z_bem_rad.real
        corr_path = correction.save(out / "correction.h5")
        log.say(f"Re(Zi_SPH - Zi_BEM) = {delta:.1f} N s/m at {f_rad:g} Hz -> b_f = {correction.b_f(0.0):.1f} N s/m, "
                f"Cd = {correction.cd:.3g} ({correction.notes or 'fitted'}); written {corr_path.name}")
        if delta < 0:
            log.say("note: SPH shows less damping than potential flow at this dp; the correction is not physical "
                    "at this resolution (refine sph_dp)")
    else:
        log.step("viscous correction skipped (no SPH run)")
        corr_path = None

    log.step(f"PI gain study for the scene's wave (H = {scene.waves.height:g} m, T = {scene.waves.period:g} s)")
    models = {"BEM": FrequencyModel(dev, hydro_wave, pto=scene.pto)}
    if correction is not None:
        models["corrected"] = FrequencyModel(dev, hydro_wave, pto=scene.pto, correction=correction)
    k_hs = models["BEM"].stiffness
    k = np.linspace(-0.6 * k_hs, 0.6 * k_hs, opts.gains[0])
    b = np.linspace(-6000.0, 500.0, opts.gains[1])
    gain_pngs = {}
    for label, m in models.items():
        study = gain_study_regular(m, scene.waves.height, scene.waves.period, k, b)
        kb, bb, pb = study.best
        resp = m.response_to_wave(scene.waves.height, scene.waves.period)
        log.say(f"{label}: best k = {kb:.0f} N/m, b = {bb:.0f} N s/m, P = {pb:.3g} W; published gains give "
                f"|z| = {abs(complex(np.ravel(resp.z)[0])):.4f} m, |F_pto| = {abs(complex(np.ravel(resp.f_pto)[0])):.0f} N "
                f"(published 0.02 m, 160 N)")
        study.save(out / f"gains_{label}.h5")
        gain_pngs[label] = plots.gain_contour(study, out / f"gains_{label}.png", f"{scene.name}: {label} model")

    log.step("design sweep (JONSWAP sea state: in a regular wave every optimally controlled heaving float of "
             "revolution absorbs the same J/k)")
    pts = grid_points(**opts.sweep)
    settings = SweepSettings(f_min=bem.f_min, f_max=bem.f_max, n_freq=opts.sweep_n_freq, depth=scene.depth,
                             panel_size=opts.sweep_panel_size,
                             waves={"type": "jonswap", "hs": scene.waves.height, "tp": scene.waves.period, "gamma": 3.3},
                             nk=opts.gains[0], nb=opts.gains[1], k_range=(k[0], k[-1]), b_range=(b[0], b[-1]),
                             correction=str(corr_path) if corr_path else None)
    t0 = time.perf_counter()
    res = design_sweep(pts, settings, out / "sweep.h5", executor=opts.executor, workers=opts.workers, progress=False,
                       overwrite=overwrite)
    n = len(pts["radius"])
    log.say(f"{n} designs in {time.perf_counter() - t0:.1f} s; best: "
            + ", ".join(f"{p} = {pts[p][int(np.nanargmax(res['best_power']))]:g}" for p in opts.sweep)
            + f" -> {np.nanmax(res['best_power']):.3g} W")
    axes = [p for p in opts.sweep if len(opts.sweep[p]) > 1] + ["radius", "wall_draft"]
    sweep_png = plots.design_sweep_chart(pts, res, axes[0], axes[1] if axes[1] != axes[0] else axes[2],
                                         out / "sweep.png", f"design sweep in a JONSWAP sea (Hs = {scene.waves.height:g} m, "
                                         f"Tp = {scene.waves.period:g} s), best PI gains, "
                                         + ("SPH-corrected model" if corr_path else "uncorrected model"))

    log.step("speed against accuracy on Case130")
    from wectool.hybrid.speedaccuracy import Row, bem_rows, fast_rows

    rows = bem_rows(dev, bem.omega, rad_scene.depth, opts.bem_panel_sizes, f_rad)
    if sph_series is not None:
        rows += fast_rows(rad_scene, hydro_rad, sph_series, correction, t_start=sph_series["time"][-1] / 2)
        rows.append(Row("SPH", f"dp = {opts.sph_dp:g} m (reference)", float(sph_series["attrs"].get("wall_s", math.nan)),
                        math.nan, math.nan))
    sa_png = plots.speed_accuracy(rows, out / "speed_accuracy.png", "Case130: error against the SPH run")
    bode_png = plots.impedance_bode(freq, {"BEM": zi_bem} | ({"corrected": FrequencyModel(dev, hydro_rad, correction=correction).impedance(2 * np.pi * freq)} if correction else {}),
                                    out / "impedance.png", {"SPH": sph_point} if sph_point else None,
                                    f"{dev.name}: intrinsic impedance, depth {rad_scene.depth:g} m")
    report = _write_report(out, scene, log, rows, {"impedance": bode_png, **{f"gains ({k})": v for k, v in gain_pngs.items()},
                                                    "design sweep": sweep_png, "speed vs accuracy": sa_png})
    print(f"report: {report}  (total {time.perf_counter() - log.t0:.0f} s)")
    return report


def _write_report(out: Path, scene, log: _Log, rows, figures: dict) -> Path:
    lines = [f"# {scene.name}", "", scene.description or "", "", "## Findings", ""]
    lines += [f"- {line}" for line in log.lines if line]
    lines += ["", "## Speed and accuracy (Case130)", "",
              "| method | setting | runtime [s] | amplitude error | 1 - d1 |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.method} | {r.setting} | {r.runtime:.3g} | {r.amplitude_error:.3g} | {r.one_minus_d1:.3g} |")
    lines += ["", "## Figures", ""]
    lines += [f"### {name}\n\n![{name}]({Path(p).name})\n" for name, p in figures.items()]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
