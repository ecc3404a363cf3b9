"""Still water with mDBC walls: hydrostatic pressure, rest, exact mass, flat surface."""


import pytest

from wectool.validation import cases


def check(**run):
    """The still-water checks of the validation report: pressure within 2 % of hydrostatic,
    residual speed under 1 % of sqrt(g h), no particle or mass lost, the surface flat and at
    its depth within dp / 2."""
    comparison = cases.still_water(**run)
    assert not comparison.failures(), comparison.failures()


def test_still_water_2d_small():
    check(dim=2, dp=0.02, length=0.4, depth=0.3, t_end=4.0)


@pytest.mark.slow
def test_still_water_2d_1m_5s():
    """A 1 m column (dp 2.5 cm, 40 layers), 5 s: the same checks on a deeper column."""
    check(dim=2, dp=0.025, length=1.0, depth=1.0, t_end=5.0)


@pytest.mark.slow
def test_still_water_3d():
    """3-D: 1 m deep, 0.4 m x 0.2 m tank, walls on all four sides, 25 layers at dp = 4 cm,
    5 s (boundary-heavy: mDBC is most of the cost)."""
    check(dim=3, dp=0.04, length=0.4, depth=1.0, t_end=5.0, width=0.2)
