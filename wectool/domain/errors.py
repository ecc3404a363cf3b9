"""Errors a user can cause.

Every mistake in a scene file, a mesh or a parameter raises :class:`SceneError` (or a
subclass) with a message that names the field, the bad value and what is allowed. The
CLI prints that message on one line and exits with status 2; tracebacks are for bugs.
"""


class SceneError(ValueError):
    """Bad user input: the message names the field, the value and the allowed range."""

    def __init__(self, field: str, problem: str):
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}")


class MeshError(SceneError):
    """A hull mesh that cannot be used (file, topology, orientation, waterline)."""


class InstabilityError(RuntimeError):
    """A simulation left its range of validity (NaN, blow-up, divergent loop).

    ``cause`` is a short tag, ``advice`` one paragraph on the likely fix.
    """

    def __init__(self, cause: str, message: str, advice: str = ""):
        self.cause = cause
        self.advice = advice
        super().__init__(f"{cause}: {message}" + (f" {advice}" if advice else ""))


class Interrupted(RuntimeError):
    """A run stopped by a signal after saving its state to ``path`` at time ``t`` [s]."""

    def __init__(self, signum: int, t: float, path):
        import signal

        self.signum, self.t, self.path = signum, t, path
        super().__init__(f"stopped by {signal.Signals(signum).name} at t = {t:.6g} s; state saved to {path}")


def check_range(field: str, value, low=None, high=None, *, low_open=False, high_open=False):
    """Return float(value) if it is a finite number within [low, high], else raise SceneError."""
    import math

    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(field, f"expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise SceneError(field, f"expected a finite number, got {value!r}")
    lo_bad = low is not None and (v <= low if low_open else v < low)
    hi_bad = high is not None and (v >= high if high_open else v > high)
    if lo_bad or hi_bad:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "(" if low_open or low is None else "["
        rb = ")" if high_open or high is None else "]"
        raise SceneError(field, f"{v:g} is out of range; allowed {lb}{lo}, {hi}{rb}")
    return v
