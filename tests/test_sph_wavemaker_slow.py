"""Wavemakers in the 2-D SPH flume (slow, a few minutes each on one thread): second-order
piston generation, active absorption of a wave reflected back to the paddle, and the same
absorbing flume with its still water at z = 0 and at z = 0.4 m.

Flume: h = 0.4 m, T = 1.3 s (kh = 1.16, L = 2.17 m), dp = h/25 = 0.016 m (H/dp = 5 for
H = 0.08 m) for the second-order run, 0.025 m for the others (H = 0.05 m)."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from wectool.domain.waves import RegularWave, group_velocity
from wectool.sph.damping import DampingZone
from wectool.sph.reflection import reflection_regular
from wectool.sph.settings import Settings
from wectool.sph.wavemaker import bound_coefficient
from wectool.tanks.flume import flume

pytestmark = pytest.mark.slow

H, T, DEPTH = 0.08, 1.3, 0.4


@pytest.fixture
def one_thread():
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


def harmonics(t, eta, omega: float):
    """Complex amplitudes of the first and second harmonic (least squares with a mean)."""
    a = np.column_stack([np.cos(omega * t), -np.sin(omega * t), np.cos(2 * omega * t),
                         -np.sin(2 * omega * t), np.ones_like(t)])
    c = np.linalg.lstsq(a, eta, rcond=None)[0]
    return complex(c[0], c[1]), complex(c[2], c[3])


@pytest.mark.parametrize("paddle", ["piston", "flap"])
def test_second_order_harmonics(one_thread, paddle):
    """Second-order generation (Madsen 1971; Schaffer 1996) by a piston and by a flap
    hinged on the floor: half a wavelength from the paddle the first harmonic is the target
    H/2 and the second harmonic the Stokes bound wave k a^2 cosh kh (2 + cosh 2kh)/(4
    sinh^3 kh) of the measured first harmonic, each within 5 % (the flap: a1 0.965 of the
    target, a2 1.036 of the bound wave). At this kh a first-order piston leaves a free
    second harmonic of 47 % of the bound one, the progressive-mode X2 (no evanescent modes
    in the forcing) 34 %, which beat with it along the flume; a first-order flap's second
    harmonic at L/2 is 0.50 of the bound wave."""
    wave = RegularWave(H, T, depth=DEPTH)
    L = wave.length
    # a damping zone in front of an end wall (the run-up tongue of this wave on the 1:2
    # beach goes below the density bound at this dp)
    fl = flume(wave, 0.016, absorb=False, order=2, end="wall", toe=2.5 * L, probe_x=[0.5 * L],
               settings=Settings(dim=2, integrator="verlet"), paddle=paddle)
    fl.damping.append(DampingZone((1.25 * L, 0, 0), (1, 0, 0), 1.25 * L, rate=10.0, factor=(1.0, 0.0, 1.0)))
    t_end = 10.4
    rec = fl.run(t_end, every=0.01)
    sel = rec["t"] >= t_end - 3 * T
    a1, a2 = harmonics(rec["t"][sel], rec["wg1"][sel], wave.omega)
    bound = abs(a1) ** 2 * float(bound_coefficient(wave.k, DEPTH))
    print(f"\nsecond order {paddle}, dp {fl.layout['dp']:.3f} m, x = L/2: a1 = {abs(a1):.5f} m (target {H / 2:.5f}), "
          f"a2 = {abs(a2):.5f} m (bound wave of a1 {bound:.5f}); a1/target {abs(a1) / (H / 2):.4f}, "
          f"a2/bound {abs(a2) / bound:.4f}")
    assert abs(a1) == pytest.approx(H / 2, rel=0.05)
    assert abs(a2) == pytest.approx(bound, rel=0.05)


def _wall_flume(absorb: bool, still_water: float, dp: float = 0.025):
    """Regular wave H = 0.05 m against an end wall 6 m from the paddle; two probes a
    quarter wavelength apart from L/2; AWAS with the linear gain at the wave's frequency
    (gain="peak")."""
    wave = RegularWave(0.05, T, depth=DEPTH)
    L = wave.length
    x = [0.5 * L, 0.75 * L]
    fl = flume(wave, dp, end="wall", toe=6.0, probe_x=x, absorb=absorb, still_water=still_water,
               paddle_options={"gain": "peak"} if absorb else None, settings=Settings(dim=2, integrator="verlet"))
    cg = float(group_velocity(wave.omega, DEPTH))
    ramp = fl.piston.ramp
    x_w = fl.layout["x_toe"]
    early = (ramp + x[1] / cg + T, (2 * x_w - x[1]) / cg)  # developed, before the wall's reflection
    late0 = ramp + (2 * x_w + x[1]) / cg + T  # after the paddle's own re-reflection passed
    return fl, wave, x, early, (late0, late0 + 3 * T)


def _separate(rec, wave, x, window):
    sel = (rec["t"] >= window[0]) & (rec["t"] <= window[1])
    etas = np.array([rec["wg1"][sel], rec["wg2"][sel]])
    return reflection_regular(rec["t"][sel], etas, x, wave.omega, DEPTH)


def paddle_reflection(absorb: bool, still_water: float = 0.0):
    """Paddle reflection coefficient: the incident wave (two-probe separation, Goda &
    Suzuki 1976) after the wall's reflection came back over the paddle, minus the incident
    wave before it, over the reflected wave: |A_I,late - A_I,early|/|A_R,late|."""
    fl, wave, x, early, late = _wall_flume(absorb, still_water)
    assert early[1] - early[0] > 2 * T
    rec = fl.run(late[1], every=0.01)
    e, lt = _separate(rec, wave, x, early), _separate(rec, wave, x, late)
    kr = abs(lt["a_incident"] - e["a_incident"]) / abs(lt["a_reflected"])
    heights = {n: 2 * abs(harmonics(rec["t"][(rec["t"] >= late[0])], rec[n][rec["t"] >= late[0]] , wave.omega)[0])
               for n in ("wg1", "wg2")}
    print(f"\nAWAS={absorb} still water z={still_water}: early incident H {e['height']:.4f} m, "
          f"late incident H {lt['height']:.4f} m, reflected H {2 * lt['reflected']:.4f} m, paddle Kr {kr:.3f}; "
          f"late heights {heights['wg1']:.4f} {heights['wg2']:.4f} m")
    return kr, e, lt, heights


def test_awas_absorbs_regular_wave_at_paddle(one_thread):
    """With AWAS the paddle reflects under 10 % of the regular wave coming back from the
    end wall (0.052 at dp 0.025 m; 0.100 with the default shallow-water gain, 15 % above
    the linear one at this kh); without it, all of it (1.02)."""
    kr, *_ = paddle_reflection(True)
    kr_off, *_ = paddle_reflection(False)
    assert kr < 0.10
    assert kr_off > 0.5


def test_awas_independent_of_still_water_level(one_thread):
    """The absorbing wall flume with its still water at z = 0 and at z = 0.4 m (floor at
    z = 0): the same incident waves and late probe heights within 2 % (0.2 % measured). A
    gauge column left around z = 0 in the second flume reads a constant (the column is all
    water) and drives the paddle with the whole target: incident H 0.085 m for 0.049 m and
    no absorption (Kr 0.96); the wavemaker refuses such a set-up."""
    _, e0, l0, h0 = paddle_reflection(True, 0.0)
    _, e4, l4, h4 = paddle_reflection(True, 0.4)
    assert e4["height"] == pytest.approx(e0["height"], rel=0.02)
    assert l4["height"] == pytest.approx(l0["height"], rel=0.02)
    for n in h0:
        assert h4[n] == pytest.approx(h0[n], rel=0.02)


def test_flap_generates_target_wave(one_thread):
    """A flap hinged on the floor (Dean & Dalrymple 1991, eq. 6.23 stroke) generates the
    target first harmonic within 5 % half a wavelength out, with 1.8 times
    the piston's stroke at this kh (S/H 1.62 against 0.89)."""
    wave = RegularWave(0.05, T, depth=DEPTH)
    L = wave.length
    fl = flume(wave, 0.025, absorb=False, paddle="flap", end="wall", toe=2.5 * L, probe_x=[0.5 * L],
               settings=Settings(dim=2, integrator="verlet"))
    fl.damping.append(DampingZone((1.25 * L, 0, 0), (1, 0, 0), 1.25 * L, rate=10.0, factor=(1.0, 0.0, 1.0)))
    t_end = 10.4
    rec = fl.run(t_end, every=0.01)
    sel = rec["t"] >= t_end - 3 * T
    a1, _ = harmonics(rec["t"][sel], rec["wg1"][sel], wave.omega)
    print(f"\nflap, dp {fl.layout['dp']:.3f} m, x = L/2: a1 = {abs(a1):.5f} m (target {0.025:.5f}), "
          f"ratio {abs(a1) / 0.025:.4f}")
    assert abs(a1) == pytest.approx(0.025, rel=0.05)
