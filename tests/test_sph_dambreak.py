"""2D dam break (Koshizuka & Oka 1996): surge front against the experiment, no time shift."""

import numpy as np
import pytest

from wectool.domain.metrics import index_of_agreement
from wectool.validation import cases


@pytest.mark.parametrize("integrator,boundary", [("symplectic", "mdbc"), ("verlet", "dbc")])
def test_dambreak_front_coarse(integrator, boundary):
    """dp 0.05 m: d1 >= 0.80 against the experiment, never more than 0.1 m behind it (an
    instant release leads the experiment's gate opening); the validation report's case."""
    comparison = cases.dam_break(0.05, integrator, boundary)
    assert not comparison.failures(), comparison.failures()


@pytest.mark.slow
def test_dambreak_front_converges():
    """dp 0.01 m against 0.02 m: the front moves by less than 2 % of the tank's length."""
    ref = cases.dambreak_experiment()
    x1, x2 = cases.dambreak_fronts(0.01, ref[:, 0]), cases.dambreak_fronts(0.02, ref[:, 0])
    assert index_of_agreement(x1, ref[:, 1]) >= 0.80
    assert np.max(np.abs(x1 - x2)) <= 0.02 * 4.0
