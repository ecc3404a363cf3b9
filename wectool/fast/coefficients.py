"""Heave coefficients for the fast models: A(w), B(w), X(w) interpolated from a HydroData
(cubic spline or linear in omega [rad/s], no extrapolation) with the hydrostatic stiffness
K_hs [N/m], and the viscous correction's plain form (b_f [N s/m], cd [-], area [m^2]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline, interp1d

from wectool.domain.errors import SceneError


class HeaveCoefficients:
    """Heave A(w), B(w), X(w) interpolated from a HydroData, plus K_hs; SI, omega in rad/s."""

    def __init__(self, hydro, interpolation: str = "cubic"):
        if interpolation not in ("cubic", "linear"):
            raise SceneError("interpolation", f"{interpolation!r}; allowed 'cubic' or 'linear'")
        a, b, x, k = hydro.heave()
        self.omega_data = hydro.omega
        self.b_data = b
        self.stiffness = float(k)
        self.hydro = hydro
        self.interpolation = interpolation
        if interpolation == "cubic" and len(hydro.omega) >= 4:
            make = lambda y: CubicSpline(hydro.omega, y)  # noqa: E731
        else:
            make = lambda y: interp1d(hydro.omega, y, assume_sorted=True)  # noqa: E731
        self._a, self._b = make(a), make(b)
        self._xr, self._xi = make(x.real), make(x.imag)

    @property
    def band(self) -> tuple[float, float]:
        return float(self.omega_data[0]), float(self.omega_data[-1])

    def check_band(self, omega) -> np.ndarray:
        w = np.asarray(omega, dtype=float)
        lo, hi = self.band
        tol = 1e-9 * hi
        if np.any(w < lo - tol) or np.any(w > hi + tol):
            raise SceneError("omega", f"frequencies [{w.min():.4g}, {w.max():.4g}] rad/s leave the hydro data "
                             f"range [{lo:.4g}, {hi:.4g}] rad/s; recompute the BEM over a wider band")
        return np.clip(w, lo, hi)

    def added_mass(self, omega):
        return self._a(self.check_band(omega))

    def damping(self, omega):
        return self._b(self.check_band(omega))

    def excitation(self, omega):
        """Heave excitation force per unit wave amplitude [N/m], heading 0."""
        w = self.check_band(omega)
        return self._xr(w) + 1j * self._xi(w)


@dataclass(frozen=True)
class Correction:
    """The simplest viscous correction: constant b_f [N s/m], drag cd [-], area [m^2]."""

    b_f: float = 0.0
    cd: float = 0.0
    area: float | None = None
