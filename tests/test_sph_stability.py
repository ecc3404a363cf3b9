"""Where SPH fails it must say so: a time step over the CFL limit, a blow-up, particles
leaving the domain, a collapsing time step -> InstabilityError with advice, never NaN."""

import numpy as np
import pytest
from sph_cases import dambreak_case, tank_case

from wectool import sph
from wectool.domain.errors import InstabilityError
from wectool.sph.stability import check_step


def test_fixed_dt_above_cfl_is_refused():
    case, s, domain = dambreak_case(0.1)
    s.dt = 10 * 0.2 * s.h / s.sound_speed(2.0)
    sim = sph.Simulation(case, s, domain=domain)
    with pytest.raises(InstabilityError, match="CFL limit") as e:
        sim.step()
    assert e.value.cause == "cfl" and "dt <=" in str(e.value)


def test_blow_up_is_detected_not_written():
    case, s, domain = dambreak_case(0.1)
    s.dt, s.strict_cfl = 6 * 0.2 * s.h / s.sound_speed(2.0), False
    sim = sph.Simulation(case, s, domain=domain)
    with pytest.raises(InstabilityError) as e:
        sim.run(1.0, progress=False)
    assert e.value.cause in ("nan", "density", "velocity", "domain")
    assert "time step" in str(e.value) and sim.t < 1.0


def test_particles_leaving_domain():
    case, s = tank_case(2, 0.05, 0.4, 0.2)
    pts, _, surf = case.fluid[0]
    case.fluid[0] = (pts, np.tile([0.0, 0.0, 2.0], (len(pts), 1)), surf)  # thrown upwards
    sim = sph.Simulation(case, s, domain=((-0.3, 0, -0.3), (0.7, 0, 0.3)))
    with pytest.raises(InstabilityError, match="left the domain") as e:
        sim.run(1.0, progress=False)
    assert e.value.cause == "domain"


def test_dt_collapse():
    case, s = tank_case(2, 0.05, 0.4, 0.2)
    sim = sph.Simulation(case, s)
    sim.step()
    sim.dt = 1e-4 * sim.dt_first
    with pytest.raises(InstabilityError, match="collapsed") as e:
        check_step(sim)
    assert e.value.cause == "dt"
