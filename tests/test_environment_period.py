"""What holding the environment costs in accuracy (environment.update_period_s; issue 18).

Oracle: the every-step refresh (``environment.update_period_s = 0``: IRI at every OML solve,
the drag at every step), against which a held environment is an approximation.  Over one orbit
of ``deorbit2027`` (IRI + MSIS + J2, the ANCF with generalized-alpha at 1 s, capture off) a
period of 10 s changes the orbit's mean current by 1.05e-3, the Lorentz work by 1.8e-3 and the
drag work by 1.1e-4 (measured 2026-12-18): the held densities lag by half a period.  The bound
below, 3e-3, is a hundredth of what the models themselves are uncertain by: IRI's electron
density in the topside by tens of percent (Bilitza et al., Rev. Geophys. 60 (2022)
e2022RG000792), NRLMSIS 2.0's mass density by ~10-15 % at these heights (Emmert et al., Earth
Space Sci. 8 (2021) e2020EA001321).
"""

import pytest

from edt_sim_ros.core.orbit_record import OrbitAverager
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

ANCF_GA = ["integrator.method=generalized_alpha", "capture.enabled=false"]
BOUND = 3e-3  # relative, over one orbit (module docstring)


def _orbit(period_s):
    sim = Simulation(load("deorbit2027", ANCF_GA + [f"environment.update_period_s={period_s}"]))
    averager = OrbitAverager(sim)
    while not averager.records:
        sim.advance(10.0)
        averager.add(sim)
    return averager.records[0]


def test_a_10_s_hold_stays_within_3e_3_of_the_every_step_refresh_over_an_orbit():
    every, held = _orbit(0.0), _orbit(10.0)
    assert every.current_mean_a > 1.0  # the current flows: the comparison means something
    for name in ("current_mean_a", "lorentz_work_j", "drag_work_j"):
        assert getattr(held, name) == pytest.approx(getattr(every, name), rel=BOUND), name
    assert held.current_mean_a != every.current_mean_a  # the hold is in effect
