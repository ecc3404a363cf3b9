"""PTO laws and force signals shared by every model (frequency domain, Cummins, SPH)."""

from .pto import (
    PTO,
    MonochromaticForce,
    MultisineForce,
    PIController,
    TabulatedForce,
)

__all__ = ["PTO", "PIController", "MonochromaticForce", "MultisineForce", "TabulatedForce"]
