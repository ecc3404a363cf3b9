"""Published reference data, loaded as arrays (SI units unless a column says otherwise).

The files lie in ``wectool/validation/data``; its README cites each source (paper, table or
figure, units, how the values were taken).
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources

import numpy as np


def path(name: str):
    """The packaged reference file ``name`` (a Traversable usable with ``open``)."""
    return resources.files(__package__) / "data" / name


def _csv(name: str) -> np.ndarray:
    """The numeric rows of a CSV file whose first non-comment line is its header."""
    with path(name).open() as f:
        rows = [line for line in f if line.strip() and not line.startswith("#")]
    return np.loadtxt(rows[1:], delimiter=",", ndmin=2)


def hulme_1982_hemisphere() -> np.ndarray:
    """Floating hemisphere in deep water, heave (Hulme 1982): columns K = omega^2 a / g,
    A / (rho 2/3 pi a^3), B / (rho 2/3 pi a^3 omega)."""
    return _csv("hulme1982_hemisphere_heave.csv")


def koshizuka_oka_1996_dambreak() -> np.ndarray:
    """2-D dam break, surge-front position (Koshizuka & Oka 1996): columns t [s], x [m]
    (1 m x 2 m column against the left wall of a 4 m tank)."""
    return _csv("dambreak_koshizuka_oka_1996.csv")


@cache
def wavebot_study() -> dict:
    """The WaveBot device and the published figures of its SPH study (Ropero-Giralda et al.,
    Energies 2021, 14, 760), as a nested dict; see its ``_about`` field."""
    with path("wavebot_paper.json").open() as f:
        return json.load(f)
