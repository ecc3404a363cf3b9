"""Forces on the float: the closed-loop PI PTO and prescribed (open-loop) force signals.

Every object here has ``force(t, z, v)`` [N], the force on the float in +z at time t [s]
for heave z [m] and velocity v [m/s]; arrays broadcast. Closed-loop laws use z and v,
prescribed signals ignore them. Frequency-domain models use ``spectrum()`` (prescribed
signals: frequencies [rad/s] and complex amplitudes of exp(+i*omega*t)) or
``impedance(omega)`` (linear laws: F = -Z_pto(omega) * v).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SceneError, check_range


def _saturate(force, max_force):
    return force if max_force is None else np.clip(force, -max_force, max_force)


def _ramp(t, ramp_time: float):
    """Half-cosine ramp from 0 to 1 over [0, ramp_time]."""
    if ramp_time <= 0:
        return 1.0
    s = np.clip(np.asarray(t, dtype=float) / ramp_time, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * s))


class PTO:
    """Base of every force law: ``force(t, z, v)`` and whether it needs the state."""

    closed_loop = False
    max_force: float | None = None

    def force(self, t, z=0.0, v=0.0):
        raise NotImplementedError

    def describe(self) -> dict:
        raise NotImplementedError


@dataclass(frozen=True)
class PIController(PTO):
    """Linear PI law F = k_pto*z + b_pto*v on the float [N], optionally saturated.

    With the study's Case149 gains (k = 3527 N/m, b = -1754 N s/m) the law is a negative
    spring plus positive damping: it tunes the resonance down and absorbs power.
    """

    k_pto: float
    b_pto: float
    max_force: float | None = None
    closed_loop = True

    def __post_init__(self):
        check_range("pto.k_pto", self.k_pto)
        check_range("pto.b_pto", self.b_pto)
        if self.max_force is not None:
            check_range("pto.max_force", self.max_force, 0.0, low_open=True)

    def force(self, t, z=0.0, v=0.0):
        return _saturate(self.k_pto * np.asarray(z) + self.b_pto * np.asarray(v), self.max_force)

    def impedance(self, omega):
        """Z_pto(omega) with F_pto = -Z_pto*v: Z_pto = -(b_pto + k_pto/(i*omega))."""
        omega = np.asarray(omega, dtype=float)
        return -(self.b_pto + self.k_pto / (1j * omega))

    def describe(self) -> dict:
        return {"law": "PI (F = k_pto*z + b_pto*v)", "k_pto [N/m]": self.k_pto,
                "b_pto [N s/m]": self.b_pto, "max_force [N]": self.max_force}


@dataclass(frozen=True)
class MonochromaticForce(PTO):
    """F(t) = amplitude * cos(2*pi*frequency*t + phase), with an optional start ramp."""

    amplitude: float
    frequency: float  # [Hz]
    phase: float = 0.0
    ramp_time: float = 0.0
    max_force: float | None = None

    def __post_init__(self):
        check_range("force.amplitude", self.amplitude, 0.0)
        check_range("force.frequency", self.frequency, 0.0, 50.0, low_open=True)
        check_range("force.ramp_time", self.ramp_time, 0.0)

    @property
    def omega(self) -> float:
        return 2 * math.pi * self.frequency

    def force(self, t, z=0.0, v=0.0):
        t = np.asarray(t, dtype=float)
        f = self.amplitude * np.cos(self.omega * t + self.phase) * _ramp(t, self.ramp_time)
        return _saturate(f, self.max_force)

    def spectrum(self):
        return np.array([self.omega]), np.array([self.amplitude * np.exp(1j * self.phase)])

    def describe(self) -> dict:
        return {"signal": "monochromatic", "amplitude [N]": self.amplitude, "frequency [Hz]": self.frequency}


@dataclass(frozen=True)
class MultisineForce(PTO):
    """Periodic multisine over [f_min, f_max] Hz with period ``period`` [s].

    Components at every multiple of 1/period in the band, random phases from ``seed``,
    amplitudes proportional to f**slope (slope = -0.5 is pink: power ~ 1/f), scaled to the
    requested ``rms`` [N].
    """

    f_min: float
    f_max: float
    period: float
    rms: float
    seed: int = 0
    slope: float = -0.5
    ramp_time: float = 0.0
    max_force: float | None = None
    _freqs: np.ndarray = field(init=False, repr=False, compare=False)
    _amps: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        check_range("force.f_min", self.f_min, 0.0, low_open=True)
        check_range("force.f_max", self.f_max, 0.0, 50.0, low_open=True)
        check_range("force.period", self.period, 0.0, low_open=True)
        check_range("force.rms", self.rms, 0.0)
        check_range("force.seed", self.seed, 0)
        if self.f_max <= self.f_min:
            raise SceneError("force.f_max", f"{self.f_max:g} Hz must exceed f_min = {self.f_min:g} Hz")
        n = np.arange(math.ceil(self.f_min * self.period - 1e-9), math.floor(self.f_max * self.period + 1e-9) + 1)
        n = n[n > 0]
        if len(n) < 1:
            raise SceneError("force.period", f"{self.period:g} s leaves no harmonic of 1/period in [{self.f_min:g}, {self.f_max:g}] Hz")
        freqs = n / self.period
        mag = freqs**self.slope
        mag *= self.rms / math.sqrt(0.5 * np.sum(mag**2))
        phase = np.random.default_rng(self.seed).uniform(0, 2 * math.pi, len(freqs))
        object.__setattr__(self, "_freqs", freqs)
        object.__setattr__(self, "_amps", mag * np.exp(1j * phase))

    def spectrum(self):
        """Angular frequencies [rad/s] and complex amplitudes [N]."""
        return 2 * math.pi * self._freqs, self._amps.copy()

    def force(self, t, z=0.0, v=0.0):
        t = np.asarray(t, dtype=float)
        w, a = self.spectrum()
        f = np.real(np.exp(1j * np.multiply.outer(t, w)) @ a) * _ramp(t, self.ramp_time)
        return _saturate(f, self.max_force)

    def describe(self) -> dict:
        return {"signal": "multisine", "band [Hz]": (self.f_min, self.f_max), "period [s]": self.period,
                "rms [N]": self.rms, "components": len(self._freqs), "seed": self.seed}


@dataclass(frozen=True)
class TabulatedForce(PTO):
    """A force time series F(t), linearly interpolated; zero outside the record."""

    time: np.ndarray
    values: np.ndarray
    max_force: float | None = None
    source: str = "table"

    def __post_init__(self):
        t = np.asarray(self.time, dtype=float)
        f = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or t.shape != f.shape or len(t) < 2:
            raise SceneError(f"force.{self.source}", "needs two columns (t, F) of equal length, at least 2 rows")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
            raise SceneError(f"force.{self.source}", "contains non-finite values")
        if np.any(np.diff(t) <= 0):
            raise SceneError(f"force.{self.source}", "time column must be strictly increasing")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "values", f)

    @classmethod
    def from_csv(cls, path: str | Path, max_force: float | None = None) -> "TabulatedForce":
        """Read a CSV of (time [s], force [N]); '#' comments and one header line allowed."""
        path = Path(path)
        if not path.is_file():
            raise SceneError("force.file", f"{path} not found")
        rows = []
        for line in path.read_text().splitlines():
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            parts = line.replace(";", ",").split(",")
            try:
                rows.append((float(parts[0]), float(parts[1])))
            except (ValueError, IndexError):
                if rows:
                    raise SceneError("force.file", f"{path}: cannot read row {line!r} as two numbers") from None
        if not rows:
            raise SceneError("force.file", f"{path}: no numeric rows")
        t, f = np.array(rows).T
        return cls(t, f, max_force=max_force, source=str(path))

    def force(self, t, z=0.0, v=0.0):
        return _saturate(np.interp(t, self.time, self.values, left=0.0, right=0.0), self.max_force)

    def describe(self) -> dict:
        return {"signal": "time series", "source": self.source, "duration [s]": float(self.time[-1] - self.time[0])}
