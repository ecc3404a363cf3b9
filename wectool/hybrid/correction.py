"""Viscous correction of the potential-flow heave model, estimated from SPH runs.

Potential flow has no viscous loss, so the intrinsic impedance measured in SPH (or in the
tank) has a larger real part than the BEM one. The excess is modelled as a linear friction
plus a quadratic drag, turned into an equivalent linear damping by its describing function:

    Re(Zi_sph - Zi_bem)(omega, v) = b_f(omega) + c_v * 0.5 * rho * Cd * A_p

with c_v = 8/(3*pi) * |v| for a monochromatic motion of velocity amplitude |v|, and
c_v = sqrt(8/pi) * sigma_v for a multisine (stochastic linearisation, sigma_v the velocity
standard deviation). ``b_f`` is a constant or a low-degree polynomial in omega [N s/m];
``Cd`` >= 0 and ``A_p`` is the projected (waterplane) area [m^2]. A single amplitude cannot
separate the two parts (they are then collinear): the fit keeps b_f and sets Cd = 0, and
says so in ``notes``.

:func:`correction_from_runs` takes a set of forced-radiation records (monochromatic runs at
several amplitudes/frequencies, or multisines), estimates Zi of each by harmonic least
squares over whole periods of the record's second half, subtracts the BEM impedance and
fits the two parts over all amplitudes at once; the observations and their residuals are
stored with the correction.

The fast model uses the correction as an equivalent damping in the frequency domain and as
a true quadratic force ``-0.5*rho*Cd*A_p*|v|*v`` (plus ``-b_f*v``) in the Cummins model.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wectool.domain.atomicio import atomic_h5
from wectool.domain.errors import SceneError, check_range

FORMAT = "wectool-correction"


def describing_factor(v_amplitude, multisine: bool = False):
    """c_v: equivalent-damping factor of |v|*v for a harmonic (or Gaussian) velocity."""
    v = np.abs(np.asarray(v_amplitude, dtype=float))
    return math.sqrt(8 / math.pi) * v if multisine else 8 / (3 * math.pi) * v


@dataclass
class ViscousCorrection:
    """b_f(omega) = polyval(b_f_coeffs, omega) [N s/m] plus quadratic drag Cd on area [m^2]."""

    b_f_coeffs: np.ndarray
    cd: float
    area: float
    rho: float = 1000.0
    residual_rms: float = 0.0
    notes: str = ""
    provenance: dict = field(default_factory=dict)
    observations: dict = field(default_factory=dict)  # omega, delta_re, v_factor, residual arrays

    def __post_init__(self):
        self.b_f_coeffs = np.atleast_1d(np.asarray(self.b_f_coeffs, dtype=float))

    def b_f(self, omega):
        """Linear friction [N s/m] at omega [rad/s]."""
        return np.polyval(self.b_f_coeffs, np.asarray(omega, dtype=float))

    def equivalent_damping(self, omega, v_amplitude, multisine: bool = False):
        """Linear damping [N s/m] equivalent to the correction at velocity amplitude |v|."""
        return self.b_f(omega) + describing_factor(v_amplitude, multisine) * 0.5 * self.rho * self.cd * self.area

    def force(self, v, omega_ref: float | None = None):
        """Time-domain correction force [N] on the float at velocity v [m/s].

        A frequency-dependent b_f has no single time-domain value: it is taken at the
        dominant frequency ``omega_ref`` [rad/s], which is then required.
        """
        if len(self.b_f_coeffs) > 1 and omega_ref is None:
            raise SceneError("correction.omega_ref", "b_f depends on frequency: give the dominant frequency for a time-domain run")
        b = float(self.b_f(omega_ref if omega_ref is not None else 0.0))
        v = np.asarray(v, dtype=float)
        return -b * v - 0.5 * self.rho * self.cd * self.area * np.abs(v) * v

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        with atomic_h5(path) as f:
            f.attrs["format"] = FORMAT
            f["b_f_coeffs"] = self.b_f_coeffs
            for key in ("cd", "area", "rho", "residual_rms"):
                f.attrs[key] = getattr(self, key)
            f.attrs["notes"] = self.notes
            f.attrs["provenance"] = json.dumps(self.provenance, default=str)
            for key, values in self.observations.items():
                f[f"observations/{key}"] = np.asarray(values)
            f.attrs["units"] = ("b_f_coeffs: polynomial in omega [rad/s] -> [N s/m]; area [m^2]; rho [kg/m^3]; "
                                "observations: omega [rad/s], delta_re = Re(Zi_sph - Zi_bem) [N s/m], "
                                "v_factor [m/s], residual [N s/m]")
        return path

    @classmethod
    def load(cls, path: str | Path) -> "ViscousCorrection":
        import h5py

        path = Path(path)
        if not path.is_file():
            raise SceneError(str(path), "correction file not found")
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise SceneError(str(path), f"is not a {FORMAT} file")
            obs = {k: v[()] for k, v in f["observations"].items()} if "observations" in f else {}
            return cls(b_f_coeffs=f["b_f_coeffs"][()], cd=float(f.attrs["cd"]), area=float(f.attrs["area"]),
                       rho=float(f.attrs["rho"]), residual_rms=float(f.attrs["residual_rms"]),
                       notes=str(f.attrs["notes"]), provenance=json.loads(f.attrs["provenance"]),
                       observations=obs)


def fit_correction(omega, delta_re, v_factor, area: float, rho: float = 1000.0, degree: int = 0,
                   weights=None, provenance: dict | None = None) -> ViscousCorrection:
    """Least-squares fit of Re(Zi_sph - Zi_bem) = b_f(omega) + v_factor * 0.5*rho*Cd*area.

    ``omega`` [rad/s], ``delta_re`` [N s/m] and ``v_factor`` (the describing factor c_v of
    each observation, see :func:`describing_factor`) are arrays of the same length. Cd is
    constrained to >= 0; it is fitted only when the observations span more than one
    amplitude (c_v varying by more than 10 % at a given frequency class), otherwise set to 0.
    """
    from scipy.optimize import lsq_linear

    omega, delta_re, v_factor = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (omega, delta_re, v_factor))
    if not (omega.shape == delta_re.shape == v_factor.shape) or omega.size == 0:
        raise SceneError("correction", "omega, delta_re and v_factor must be non-empty arrays of one length")
    for name, values in (("omega", omega), ("delta_re", delta_re), ("v_factor", v_factor)):
        if not np.all(np.isfinite(values)):
            raise SceneError(f"correction.{name}", f"contains non-finite values at indices "
                             f"{np.flatnonzero(~np.isfinite(values)).tolist()}")
    if np.any(omega <= 0):
        raise SceneError("correction.omega", "frequencies must be > 0 rad/s")
    if np.any(v_factor < 0):
        raise SceneError("correction.v_factor", "describing factors must be >= 0 m/s")
    check_range("correction.area", area, 0.0, low_open=True)
    check_range("correction.rho", rho, 0.0, low_open=True)
    degree = min(int(degree), max(len(np.unique(omega)) - 1, 0))
    w = np.ones_like(omega) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != omega.shape or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise SceneError("correction.weights", "must be finite, >= 0 and one per observation")
    scale = float(np.max(omega)) or 1.0
    cols = [(omega / scale) ** p for p in range(degree, -1, -1)]
    spread = np.ptp(v_factor) / max(np.max(np.abs(v_factor)), 1e-300)
    fit_cd = spread > 0.1 and len(omega) > degree + 1
    if fit_cd:
        notes = ""
    elif spread <= 0.1:
        notes = "one velocity amplitude only: Cd not identifiable, fitted as linear friction"
    else:
        notes = (f"{len(omega)} observations for {degree + 2} unknowns: Cd not identifiable, "
                 "fitted as linear friction")
    if fit_cd:
        cols.append(v_factor * 0.5 * rho * area)
    a = np.stack(cols, axis=1) * w[:, None]
    lower = [-np.inf] * (degree + 1) + ([0.0] if fit_cd else [])
    upper = [np.inf] * len(lower)
    sol = lsq_linear(a, delta_re * w, bounds=(lower, upper))
    coeffs = sol.x[: degree + 1] / scale ** np.arange(degree, -1, -1)
    cd = float(sol.x[-1]) if fit_cd else 0.0
    resid = a @ sol.x - delta_re * w
    fitted = np.polyval(coeffs, omega) + v_factor * 0.5 * rho * area * cd
    return ViscousCorrection(b_f_coeffs=coeffs, cd=cd, area=area, rho=rho,
                             residual_rms=float(np.sqrt(np.mean(resid**2))), notes=notes,
                             provenance=provenance or {},
                             observations={"omega": omega, "delta_re": delta_re, "v_factor": v_factor,
                                           "residual": delta_re - fitted})


def _window(t, period: float):
    """Mask of the last n whole periods of record t, n = max(1, floor of half the record
    length in periods): the first half is left to the start transient."""
    n = max(1, math.floor(0.5 * (t[-1] - t[0]) / period + 1e-9))
    if t[-1] - t[0] < n * period - 1e-9:
        raise SceneError("correction", f"the record ({t[-1] - t[0]:.3g} s) is shorter than one period "
                         f"({period:.3g} s) of its forcing")
    return t >= t[-1] - n * period - 1e-9


def run_observations(t, force, velocity, signal):
    """Impedance observations of one forced-radiation record.

    ``t`` [s], the applied ``force`` [N] and heave ``velocity`` [m/s] on one grid; ``signal``
    is the MonochromaticForce or MultisineForce that drove it. Returns (omega [rad/s], Zi
    [N s/m], v_factor [m/s]) arrays: one entry for a monochromatic run (describing factor of
    its velocity amplitude), one per component for a multisine (sqrt(8/pi) sigma_v).
    """
    from wectool.domain.metrics import harmonic_fit

    t, force, velocity = (np.asarray(a, dtype=float) for a in (t, force, velocity))
    omega = np.atleast_1d(signal.spectrum()[0])
    multisine = len(omega) > 1
    keep = _window(t, getattr(signal, "period", None) or 2 * math.pi / omega[0])
    tk, fk, vk = t[keep], force[keep], velocity[keep]
    f_hz = omega / (2 * math.pi)
    v_hat = np.array([harmonic_fit(tk, vk, f) for f in f_hz])
    zi = np.array([harmonic_fit(tk, fk, f) for f in f_hz]) / v_hat
    v_factor = np.full(len(omega), float(describing_factor(np.std(vk), multisine=True)) if multisine
                       else float(describing_factor(abs(v_hat[0]))))
    return omega, zi, v_factor


def correction_from_runs(runs, bem_impedance, area: float, rho: float = 1000.0, degree: int = 0,
                         provenance: dict | None = None) -> ViscousCorrection:
    """Fit friction + drag to a set of forced-radiation runs (several amplitudes/frequencies).

    ``runs``: dicts with "time", "force", "velocity" arrays and "signal" (see
    :func:`run_observations`), optionally "label" and "dp" [m]; ``bem_impedance``:
    omega [rad/s] -> Zi_BEM [N s/m] (e.g. ``FrequencyModel(...).impedance``). The
    provenance lists every run with its Zi, velocity factor and fit residual.
    """
    if not runs:
        raise SceneError("correction", "needs at least one run")
    omegas, deltas, factors, rows = [], [], [], []
    for run in runs:
        w, zi, cv = run_observations(run["time"], run["force"], run["velocity"], run["signal"])
        zb = np.asarray(bem_impedance(w), complex)
        omegas.append(w)
        deltas.append(zi.real - zb.real)
        factors.append(cv)
        rows.append({"label": str(run.get("label", "")), "dp": run.get("dp"), "omega": w.tolist(),
                     "force_amplitude": float(np.max(np.abs(run["signal"].spectrum()[1]))),
                     "zi_re": zi.real.tolist(), "zi_im": zi.imag.tolist(), "zi_bem_re": zb.real.tolist(),
                     "v_factor": float(cv[0])})
    corr = fit_correction(np.concatenate(omegas), np.concatenate(deltas), np.concatenate(factors), area, rho,
                          degree=degree, provenance=dict(provenance or {}))
    start = 0
    for row, w in zip(rows, omegas):
        row["residual"] = corr.observations["residual"][start:start + len(w)].tolist()
        start += len(w)
    corr.provenance["runs"] = rows
    return corr
