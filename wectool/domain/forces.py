"""The force interface every model reads: ``force(t, z, v)`` [N] on the float in +z.

Closed-loop PTO laws (:mod:`wectool.domain.control`) use the heave z [m] and velocity v
[m/s]; prescribed force signals (:mod:`wectool.domain.signals`) use the time t [s] only.
Arrays broadcast. Frequency-domain models use a law's ``impedance(omega)`` (F = -Z_pto v)
or a signal's ``spectrum()`` (complex amplitudes of exp(+i omega t)).
"""

from __future__ import annotations

import numpy as np


def saturate(force, max_force):
    """``force`` clipped to [-max_force, max_force] [N]; unchanged when max_force is None."""
    return force if max_force is None else np.clip(force, -max_force, max_force)


class Force:
    """Base of every force on the float: ``force(t, z, v)`` and whether it needs the state."""

    closed_loop = False
    max_force: float | None = None

    def force(self, t, z=0.0, v=0.0):
        raise NotImplementedError

    def describe(self) -> dict:
        raise NotImplementedError
