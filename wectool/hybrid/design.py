"""Design-space sweeps: hull parameters x controller gains, with or without the correction.

Each design point is a float of the WaveBot family (:func:`wectool.domain.device.float_device`:
radius, vertical-wall draft, cone depth, bottom radius, mass). For each point the BEM runs
once (through the disk cache, keyed by a hash of the hull and settings), then the
frequency-domain model gives the resonance and a k_pto x b_pto gain study for the sea
state (or regular wave); the best stable gains and power are kept. Results go to one
resumable HDF5 file (:class:`wectool.domain.resultstore.ResultStore`): an interrupted sweep
restarted with the same settings computes only the missing points, and every executor
(serial, process pool, Dask) writes the same numbers.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field
from functools import partial
from pathlib import Path

import numpy as np

from wectool.domain.errors import SceneError, check_range

HULL_PARAMETERS = ("radius", "wall_draft", "cone_depth", "bottom_radius", "mass")


@dataclass(frozen=True)
class SweepSettings:
    """What every design point is evaluated with (all SI; frequencies in Hz)."""

    f_min: float = 0.2
    f_max: float = 1.2
    n_freq: int = 30
    depth: float = math.inf
    panel_size: float = 0.08
    waves: dict = field(default_factory=lambda: {"type": "jonswap", "hs": 0.127, "tp": 1.58, "gamma": 3.3})
    k_range: tuple = (-20000.0, 20000.0)
    b_range: tuple = (-6000.0, 500.0)
    nk: int = 50
    nb: int = 50
    correction: str | None = None  # path of a ViscousCorrection file
    cache: str | None = None  # BEM cache folder (None: the default)

    def __post_init__(self):
        check_range("sweep.f_min", self.f_min, 0.0, low_open=True)
        check_range("sweep.f_max", self.f_max, self.f_min, low_open=True)
        for name in ("nk", "nb", "n_freq"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 2:
                raise SceneError(f"sweep.{name}", f"{v!r}; must be an integer >= 2")
        if self.waves.get("type") not in ("jonswap", "regular"):
            raise SceneError("sweep.waves.type", f"{self.waves.get('type')!r}; allowed jonswap or regular")

    @property
    def omega(self) -> np.ndarray:
        return 2 * np.pi * np.linspace(self.f_min, self.f_max, self.n_freq)

    def meta(self) -> dict:
        d = asdict(self)
        d["depth"] = str(self.depth)
        del d["cache"]  # where BEM results are cached does not change the sweep
        if self.correction:  # the correction's values, not just its file name, define the sweep
            from wectool.hybrid.correction import ViscousCorrection

            c = ViscousCorrection.load(self.correction)
            d["correction"] = {"file": self.correction, "b_f_coeffs": c.b_f_coeffs.tolist(), "cd": c.cd, "area": c.area}
        return d


def grid_points(**axes) -> dict:
    """Cartesian product of hull-parameter axes -> dict of equal-length 1-D arrays.

    Axes not given keep the WaveBot value; ``mass = nan`` means neutrally buoyant.
    """
    defaults = {"radius": [0.88], "wall_draft": [0.16], "cone_depth": [0.37], "bottom_radius": [0.35], "mass": [math.nan]}
    unknown = sorted(set(axes) - set(HULL_PARAMETERS))
    if unknown:
        raise SceneError(f"sweep.{unknown[0]}", f"unknown hull parameter; allowed {', '.join(HULL_PARAMETERS)}")
    defaults.update({k: list(np.atleast_1d(v)) for k, v in axes.items()})
    combos = list(itertools.product(*(defaults[k] for k in HULL_PARAMETERS)))
    return {k: np.array([c[i] for c in combos], dtype=float) for i, k in enumerate(HULL_PARAMETERS)}


def evaluate_design(point: tuple, settings: SweepSettings) -> dict:
    """BEM + frequency model + gain study for one hull (radius, wall_draft, cone_depth,
    bottom_radius, mass); returns scalars and the power grid."""
    from wectool.cache import cached_bem
    from wectool.domain.device import float_device
    from wectool.fast.frequency import FrequencyModel
    from wectool.fast.gains import gain_study_regular, gain_study_sea
    from wectool.hybrid.correction import ViscousCorrection

    radius, wall, cone, bottom, mass = point
    device = float_device(radius, wall, cone, bottom, mass=None if math.isnan(mass) else mass)
    hydro = cached_bem(device, settings.omega, depth=settings.depth, cache=settings.cache,
                       panel_size=settings.panel_size)
    corr = ViscousCorrection.load(settings.correction) if settings.correction else None
    model = FrequencyModel(device, hydro, correction=corr)
    k = np.linspace(*settings.k_range, settings.nk)
    b = np.linspace(*settings.b_range, settings.nb)
    w = settings.waves
    if w["type"] == "regular":
        study = gain_study_regular(model, w["height"], w["period"], k, b)
    else:
        study = gain_study_sea(model, w["hs"], w["tp"], k, b, gamma=w.get("gamma", 3.3))
    k_best, b_best, p_best = study.best
    try:
        f_res = model.resonance() / (2 * math.pi)
    except SceneError:
        f_res = math.nan
    hs = device.hydrostatics()
    return {"mass": device.mass, "volume": hs.volume, "stiffness": hs.stiffness, "resonance_hz": f_res,
            "best_k_pto": k_best, "best_b_pto": b_best, "best_power": p_best,
            "stable_fraction": float(np.mean(study.stable)), "power": study.power}


def design_sweep(points: dict, settings: SweepSettings, output: str | Path, executor: str = "process",
                 workers: int | None = None, scheduler: str | None = None, progress: bool = True,
                 overwrite: bool = False, flush_seconds: float = 2.0) -> dict:
    """Evaluate every design point not yet in ``output``; return the result arrays."""
    from wectool.domain.executors import run_points
    from wectool.domain.resultstore import ResultStore

    params = {k: np.asarray(points[k], dtype=float) for k in HULL_PARAMETERS}
    store = ResultStore(output, params, meta=settings.meta(), overwrite=overwrite, flush_seconds=flush_seconds)
    todo = [int(i) for i in store.missing]
    tuples = [tuple(params[k][i] for k in HULL_PARAMETERS) for i in todo]
    try:
        run_points(partial(evaluate_design, settings=settings), tuples, executor=executor, workers=workers,
                   scheduler=scheduler, on_result=lambda j, r: store.put(todo[j], r), progress=progress,
                   description="designs")
    finally:
        store.flush()
    return store.arrays()
