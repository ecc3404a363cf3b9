"""wectool: design toolkit for heaving point-absorber wave energy converters.

Conventions (SI units, z up, still water at z = 0, waves in +x, complex amplitudes of
exp(+i*omega*t)) are those of docs/design.md.
"""

from .device import Device, Hydrostatics, wavebot
from .errors import InstabilityError, MeshError, SceneError
from .hull import AxisymmetricHull, MeshHull
from .hydro import HydroData

__version__ = "0.1.0"


def load_scene(path):
    """Load and validate a TOML scene file (see :mod:`wectool.scene`)."""
    from .scene import load_scene as _load

    return _load(path)


__all__ = ["Device", "Hydrostatics", "wavebot", "AxisymmetricHull", "MeshHull", "HydroData",
           "SceneError", "MeshError", "InstabilityError", "load_scene", "__version__"]
