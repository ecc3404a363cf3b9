"""PTO laws: closed-loop forces on the float computed from its heave z [m] and velocity
v [m/s] at every step, F = k_pto z + b_pto v [N] (+z up), and their impedance for the
frequency domain, Z_pto = -(b_pto + k_pto / (i omega)) with F_pto = -Z_pto v.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wectool.domain.errors import check_range
from wectool.domain.forces import Force, saturate


@dataclass(frozen=True)
class PIController(Force):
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
        return saturate(self.k_pto * np.asarray(z) + self.b_pto * np.asarray(v), self.max_force)

    def impedance(self, omega):
        """Z_pto(omega) with F_pto = -Z_pto*v: Z_pto = -(b_pto + k_pto/(i*omega))."""
        omega = np.asarray(omega, dtype=float)
        return -(self.b_pto + self.k_pto / (1j * omega))

    def describe(self) -> dict:
        return {"law": "PI (F = k_pto*z + b_pto*v)", "k_pto [N/m]": self.k_pto,
                "b_pto [N s/m]": self.b_pto, "max_force [N]": self.max_force}
