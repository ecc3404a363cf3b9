"""Agreement metrics and harmonic analysis of records (SI units, complex amplitudes of
exp(+i*omega*t))."""

from __future__ import annotations

import numpy as np

from .errors import SceneError


def index_of_agreement(computed, reference) -> float:
    """Willmott's index of agreement d1 = 1 - sum|C - E| / sum(|C - mean E| + |E - mean E|).

    1 is perfect agreement, 0 none; C is the computed, E the reference record.
    """
    c = np.asarray(computed, float)
    e = np.asarray(reference, float)
    if c.shape != e.shape or c.size == 0:
        raise SceneError("records", f"need two records of equal, non-zero length (got {c.shape}, {e.shape})")
    em = e.mean()
    den = np.sum(np.abs(c - em) + np.abs(e - em))
    return 1.0 if den == 0 else float(1.0 - np.sum(np.abs(c - e)) / den)


def harmonic_fit(t, x, frequency: float) -> complex:
    """Complex amplitude X of x(t) ~ mean + Re(X exp(i 2 pi f t)), by linear least squares.

    ``abs(X)`` is the amplitude, ``np.angle(X)`` the phase [rad] of the record at ``frequency`` [Hz].
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    w = 2 * np.pi * frequency
    m = np.column_stack([np.cos(w * t), -np.sin(w * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(m, x, rcond=None)
    return complex(a, b)
