"""Prescribed (open-loop) force signals on the float: F(t) [N] in +z, whatever the motion.

Each has ``force(t, z, v)`` (z and v ignored) and, for the frequency domain, ``spectrum()``:
angular frequencies [rad/s] and complex amplitudes [N] of exp(+i omega t). A start ramp is
a half-cosine from 0 to 1 over ``ramp_time`` [s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wectool.domain.errors import SceneError, check_range
from wectool.domain.forces import Force, saturate


def ramp(t, ramp_time: float):
    """Half-cosine ramp from 0 to 1 over [0, ramp_time]."""
    if ramp_time <= 0:
        return 1.0
    s = np.clip(np.asarray(t, dtype=float) / ramp_time, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * s))


@dataclass(frozen=True)
class MonochromaticForce(Force):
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
        f = self.amplitude * np.cos(self.omega * t + self.phase) * ramp(t, self.ramp_time)
        return saturate(f, self.max_force)

    def spectrum(self):
        return np.array([self.omega]), np.array([self.amplitude * np.exp(1j * self.phase)])

    def describe(self) -> dict:
        return {"signal": "monochromatic", "amplitude [N]": self.amplitude, "frequency [Hz]": self.frequency}


@dataclass(frozen=True)
class MultisineForce(Force):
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
        f = np.real(np.exp(1j * np.multiply.outer(t, w)) @ a) * ramp(t, self.ramp_time)
        return saturate(f, self.max_force)

    def describe(self) -> dict:
        return {"signal": "multisine", "band [Hz]": (self.f_min, self.f_max), "period [s]": self.period,
                "rms [N]": self.rms, "components": len(self._freqs), "seed": self.seed}


@dataclass(frozen=True)
class TabulatedForce(Force):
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
        return saturate(np.interp(t, self.time, self.values, left=0.0, right=0.0), self.max_force)

    def describe(self) -> dict:
        return {"signal": "time series", "source": self.source, "duration [s]": float(self.time[-1] - self.time[0])}
