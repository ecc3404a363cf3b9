"""wectool: design toolkit for heaving point-absorber wave energy converters.

The domain objects are here (``wectool.wavebot()``, ``Device``, ``HydroData``, the PTO law
and force signals, waves); the models are ``wectool.bem``, ``wectool.fast`` and
``wectool.sph``; the levels are in docs/architecture.md.

Conventions (SI units, z up, still water at z = 0, waves in +x, complex amplitudes of
exp(+i*omega*t)) are those of docs/design.md.
"""

import os

# idle OpenMP workers spin briefly, then sleep (before numba's layer loads; see wectool.sph.threads)
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["OMP_WAIT_POLICY"], os.environ["GOMP_SPINCOUNT"] = "ACTIVE", "50000"

from wectool.domain.control import PIController
from wectool.domain.device import Device, Hydrostatics, wavebot
from wectool.domain.errors import InstabilityError, MeshError, SceneError
from wectool.domain.hull import AxisymmetricHull, MeshHull
from wectool.domain.hydro import HydroData
from wectool.domain.signals import MonochromaticForce, MultisineForce, TabulatedForce
from wectool.domain.waves import IrregularWave, RegularWave

__version__ = "0.1.0"


def load_scene(path):
    """Load and validate a TOML scene file (see :mod:`wectool.scene`)."""
    from wectool.scene import load_scene as _load

    return _load(path)


__all__ = ["Device", "Hydrostatics", "wavebot", "AxisymmetricHull", "MeshHull", "HydroData", "PIController",
           "MonochromaticForce", "MultisineForce", "TabulatedForce", "RegularWave", "IrregularWave",
           "SceneError", "MeshError", "InstabilityError", "load_scene", "__version__"]
