"""Axisymmetric (r-z) SPH mode: the axis at rest, Archimedes, mass, and the mode choice.

References: hydrostatics (a fixed float in still water feels rho*g*V_submerged, V from the
hull's exact frustum integrals; the fluid stays at rest), the ring masses' conservation,
and the scene rules (axisymmetric only for a hull of revolution heaving in calm water).
"""

import math

import numpy as np
import pytest

from wectool.device import wavebot
from wectool.errors import SceneError
from wectool.scene import scene_from_dict
from wectool.sph import wec
from wectool.sph.axisymmetric import ring_masses
from wectool.sph.bodies import RigidBody, hull_shape
from wectool.sph.settings import Settings
from wectool.sph.tank import calm_tank

DP = 0.06
DEPTH = 1.5


def _fixed_float(dp=DP):
    dev = wavebot()
    s = Settings(dim=2, dp=dp, axisymmetric=True, coefsound=10.0, coefh=1.0, h_water=DEPTH)
    body = RigidBody.from_device(dev, "body", dofs=())
    tank = calm_tank(s, DEPTH, 3.6, body_shape=hull_shape(dev.hull), body=body)
    return dev, tank.simulation()


@pytest.fixture(scope="module")
def still_run():
    """A fixed WaveBot in the axisymmetric calm tank: 0.5 s settling, then 2 s recorded."""
    dev, sim = _fixed_float()
    mass0 = ring_masses(sim.particles).sum()
    sim.settle(0.5)
    p = sim.particles
    near_axis, everywhere, force = [], [], []
    while sim.t < 2.0:
        sim.step()
        if sim.steps % 20 == 0:
            speed = np.sqrt((p.vel[:, p.nb:] ** 2).sum(axis=0))
            near_axis.append(speed[p.pos[0, p.nb:] < 2 * sim.settings.h].max())
            everywhere.append(speed.max())
            force.append(sim.forces["body"][2])
    return dev, sim, mass0, np.array(near_axis), np.array(everywhere), np.array(force)


def test_axis_stays_at_rest(still_run):
    """No spurious jet or void at r = 0: near the axis (r < 2h) the fluid stays below 1 %
    of sqrt(g*h), and so does the whole tank."""
    _, _, _, near_axis, everywhere, _ = still_run
    limit = 0.01 * math.sqrt(9.81 * DEPTH)
    assert near_axis.max() < limit, f"near-axis speed {near_axis.max():.4f} m/s >= {limit:.4f}"
    assert everywhere.max() < limit, f"fluid speed {everywhere.max():.4f} m/s >= {limit:.4f}"


def test_archimedes(still_run):
    """The ring-summed pressure force on the fixed float is its buoyancy rho*g*V (2.5 %)."""
    dev, sim, _, _, _, force = still_run
    buoyancy = sim.settings.rho0 * 9.81 * dev.hydrostatics().volume
    assert abs(force.mean() / buoyancy - 1.0) < 0.025, (force.mean(), buoyancy)


def test_ring_mass_conserved(still_run):
    _, sim, mass0, _, _, _ = still_run
    assert ring_masses(sim.particles).sum() == mass0


def _scene(**extra):
    raw = {"scene": {"name": "t", "test": "forced_radiation", "method": "sph"},
           "device": {"preset": "wavebot"},
           "force": {"signal": "monochromatic", "amplitude": 800.0, "frequency": 0.6},
           "tank": {"depth": 1.5}, "run": {"duration": 2.0, "dt": 0.01}}
    for table, values in extra.items():
        raw.setdefault(table, {}).update(values)
    return scene_from_dict(raw)


def test_mode_is_chosen_from_the_scene():
    opts = wec.options(_scene())
    assert opts.axisymmetric and opts.settings(1.5).dim == 2 and opts.coefh == 1.0
    assert not wec.options(_scene(sph={"mode": "3d"})).axisymmetric
    assert not wec.options(_waves()).axisymmetric
    with pytest.raises(SceneError, match="sph.mode: 'axisymmetric' is not possible: .*waves"):
        wec.options(_waves(sph={"mode": "axisymmetric"}))


def _waves(**extra):
    raw = {"scene": {"name": "w", "test": "fixed_body_waves", "method": "sph"},
           "device": {"preset": "wavebot"}, "tank": {"depth": 2.0},
           "waves": {"type": "regular", "height": 0.09, "period": 1.54},
           "run": {"duration": 2.0, "dt": 0.01}, **extra}
    return scene_from_dict(raw)


def test_bad_mode_is_refused():
    with pytest.raises(SceneError, match="sph.mode: 'wedge' is not allowed"):
        wec.options(_scene(sph={"mode": "wedge"}))
    with pytest.raises(SceneError, match="sph.axisymmetric"):
        Settings(dim=3, axisymmetric=True)
