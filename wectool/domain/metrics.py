"""Agreement metrics and harmonic analysis of records (SI units, complex amplitudes of
exp(+i*omega*t))."""

from __future__ import annotations

import numpy as np

from wectool.domain.errors import SceneError, check_range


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
    The fit has three unknowns (mean, cosine, sine), so it needs at least three samples at
    distinct times; and the samples must cover at least one period (span plus the longest
    sample interval >= 1/frequency): over less, the mean and the harmonic are not separable from
    the record and the amplitude is whatever the window happens to hold. Raises SceneError
    otherwise, and on non-finite samples.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    check_range("frequency", frequency, 0.0, low_open=True)
    if t.ndim != 1 or t.shape != x.shape:
        raise SceneError("records", f"t and x must be 1-D arrays of one length (got {t.shape}, {x.shape})")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise SceneError("records", "the record contains non-finite times or samples")
    times = np.unique(t)
    if len(times) < 3:
        raise SceneError("records", f"{len(times)} distinct sample times; a fit of mean + cos + sin needs at least 3")
    covered = np.ptp(times) + np.max(np.diff(times))  # span plus one sample interval
    if covered < (1.0 - 1e-6) / frequency:
        raise SceneError("records", f"the samples cover {covered:.4g} s, less than one period ({1.0 / frequency:.4g} s) "
                         f"at {frequency:g} Hz; give a longer record")
    w = 2 * np.pi * frequency
    m = np.column_stack([np.cos(w * t), -np.sin(w * t), np.ones_like(t)])
    (a, b, _), _, rank, _ = np.linalg.lstsq(m, x, rcond=None)
    if rank < 3:
        raise SceneError("records", f"the sample times alias {frequency:g} Hz (e.g. two samples per period in "
                         "phase with it): mean, cosine and sine cannot be told apart")
    return complex(a, b)
