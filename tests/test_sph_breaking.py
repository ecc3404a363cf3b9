"""A wave breaking at the paddle during a run (stability.BreakingWatch, PaddleWaveBreaking):
the wave-by-wave watch against Miche's limit H = 0.142 tanh(kh) L (Miche 1944) on analytic
records, the overturning column, and a flume whose end wall sends the wave back to the
paddle: a resonant standing wave beyond the limit warns once, a small one does not."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from wectool.domain.waves import RegularWave
from wectool.sph.stability import BreakingWatch, PaddleWaveBreaking, overturned
from wectool.tanks.flume import flume

G = 9.81


def _miche(period: float, depth: float) -> float:
    """Miche's breaking height 0.142 tanh(kh) L, k from omega^2 = g k tanh(kh) by Newton."""
    w2 = (2 * math.pi / period) ** 2
    k = w2 / G / math.sqrt(math.tanh(w2 * depth / G))  # Eckart's start
    for _ in range(50):
        f = G * k * math.tanh(k * depth) - w2
        k -= f / (G * math.tanh(k * depth) + G * k * depth / math.cosh(k * depth) ** 2)
    return 0.142 * math.tanh(k * depth) * 2 * math.pi / k


def _feed(watch, t, eta):
    return [r for r in (watch.update(ti, ei) for ti, ei in zip(t, eta)) if r is not None]


@pytest.mark.parametrize("ratio", [1.2, 0.8])
def test_watch_measures_each_wave_against_miche(ratio):
    """A sinusoid of height H = ratio * Miche's limit at its period (T = 1.3 s, h = 0.5 m),
    sampled 200 times a period: beyond the limit each wave is reported with its height and
    period (to the sampling) and the limit of the formula; below it none is."""
    period, depth = 1.3, 0.5
    limit = _miche(period, depth)
    t = np.arange(0.0, 6.1 * period, period / 200)
    eta = 0.5 * ratio * limit * np.sin(2 * math.pi * t / period)
    waves = _feed(BreakingWatch(depth, 0.005, G), t, eta)
    if ratio < 1:
        assert waves == []
        return
    assert len(waves) == 5  # from the first up-crossing after a trough (t = T) to t = 6T
    for height, t_wave, lim in waves:
        assert height == pytest.approx(ratio * limit, rel=1e-3)
        assert t_wave == pytest.approx(period, rel=1e-6)
        assert lim == pytest.approx(limit, rel=1e-6)


def test_surface_noise_inside_the_band_makes_no_waves():
    """Noise of +-0.4 band flipping sign every sample would be waves of period 2 dt (Miche's
    height there is micrometres): inside the hysteresis band it makes none, and a real
    wave (H = 1.2 Miche, T = 1 s, h = 0.3 m) under it is still found once per wave."""
    band, period, depth = 0.01, 1.0, 0.3
    t = np.arange(0.0, 3.1, 0.002)
    noise = 0.4 * band * np.where(np.arange(len(t)) % 2, 1.0, -1.0)
    assert _feed(BreakingWatch(depth, band, G), t, noise) == []
    limit = _miche(period, depth)
    waves = _feed(BreakingWatch(depth, band, G), t, noise + 0.6 * limit * np.sin(2 * math.pi * t / period))
    assert len(waves) == 2 and all(w[1] == pytest.approx(period, rel=0.01) for w in waves)


def test_overturning_column_is_water_over_air():
    """Kernel sums of a column: water to z = 0, air to 0.05 m, a 0.03 m jet above -> 0.03 m
    of water over air; a plain surface, or a gap or jet thinner than dp (0.01 m), -> 0."""
    z = np.arange(-0.1, 0.1, 0.0025)
    column = np.where(z < 0, 1.0, 0.0) + np.where((z >= 0.05) & (z < 0.08), 0.9, 0.0)
    assert overturned(column, z, 0.01) == pytest.approx(0.03, abs=0.0025)
    assert overturned(np.where(z < 0, 1.0, 0.0), z, 0.01) == 0.0
    thin_gap = np.where((z < 0) | ((z >= 0.005) & (z < 0.04)), 1.0, 0.0)
    thin_jet = np.where((z < 0) | ((z >= 0.05) & (z < 0.055)), 1.0, 0.0)
    assert overturned(thin_gap, z, 0.01) == 0.0 and overturned(thin_jet, z, 0.01) == 0.0


def _up_crossing_heights(t, eta):
    """(start time, crest - trough, period) of each zero up-crossing wave of a record."""
    up = np.flatnonzero((eta[:-1] <= 0) & (eta[1:] > 0))
    tc = t[up] - eta[up] * (t[up + 1] - t[up]) / (eta[up + 1] - eta[up])
    return [(tc[j], eta[up[j]:up[j + 1] + 1].max() - eta[up[j]:up[j + 1] + 1].min(), tc[j + 1] - tc[j])
            for j in range(len(up) - 1)]


def _resonant_flume(fraction: float, duration: float):
    """2-D flume (h = 0.15 m, dp = 0.015 m, about 850 particles), regular wave T = 1 s of
    ``fraction`` of Miche's height (L = 1.09 m, limit 0.108 m; the target check passes),
    ramp 1 s, no absorption, an end wall half a wavelength away: the first sloshing mode,
    the wave comes back and the standing wave grows at the paddle. Runs ``duration`` [s] with an
    elevation probe at the paddle's gauge (0.1 m) sampled every step. Returns the warnings
    of the breaking watch, the probe record's waves and the limit."""
    period, depth = 1.0, 0.15
    limit = _miche(period, depth)
    f = flume(RegularWave(fraction * limit, period, depth=depth), 0.015, end="wall", absorb=False, toe=0.54,
              probe_x=[0.1], ramp=period, paddle_options={"gauge_distance": 0.1})
    sim = f.simulation()
    record = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim.run(duration, progress=False, callback=lambda s: record.append((s.t, s.sample()["wg1"][0])))
    t, eta = np.array(record).T
    found = [w.message for w in caught if isinstance(w.message, PaddleWaveBreaking)]
    return found, _up_crossing_heights(t, eta - eta[0]), limit


def test_wave_beyond_miche_at_the_paddle_warns_once():
    """H = 0.6 Miche's height sent against the end wall: back at the paddle the standing
    wave passes Miche's limit of its period (the probe record's up-crossing waves: two or
    more above it); the watch warns once, naming when, where, the height (that wave's in the
    probe record, to a particle spacing), the limit of its period and what to change."""
    found, waves, limit = _resonant_flume(0.6, 4.0)
    over = [(t0, h, p) for t0, h, p in waves if h > _miche(p, 0.15)]
    assert len(over) >= 2, waves
    assert len(found) == 1, [str(w) for w in found]
    w = found[0]
    assert w.height > w.limit and w.limit == pytest.approx(limit, rel=0.05)
    assert "x = 0.1 m" in w.where and "'piston'" in w.where and 1.0 < w.t <= 4.0
    assert "smaller stroke" in w.advice and "longer period" in w.advice and "deeper water" in w.advice
    measured = max(over, key=lambda wave: -abs(wave[0] + wave[2] - w.t))  # the wave that ended then
    assert w.height == pytest.approx(measured[1], abs=0.015)
    assert f"t = {w.t:.4g} s" in str(w) and f"{w.limit:.4g} m" in str(w)


def test_wave_well_below_miche_at_the_paddle_does_not_warn():
    """H = 0.15 Miche's height in the same flume: the standing wave at the paddle stays
    below half the limit, and nothing is reported."""
    found, waves, limit = _resonant_flume(0.15, 3.0)
    assert waves and max(h for _, h, _ in waves) < 0.5 * limit
    assert found == []
