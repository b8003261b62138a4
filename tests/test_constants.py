"""The physical constants and the reference orbit they give (oracle: MODEL.md's numbers).

Every physics test compares the code with a law that takes G, M and R_E from the code itself,
so a wrong constant would pass them all.  These pin the defaults to MODEL.md's literal values
("Constants", "Frames and time") and the reference orbit to MODEL.md's "Reference figures":
n ~ 1.1195e-3 rad/s, T ~ 5612.5 s (MODEL.md rounds it to ~5612 s), the centre of mass about
50 m below the main satellite.  A 0.1 % change of G or M moves n by 5.6e-7 rad/s and T by
2.8 s; of R_E, n by 1.6e-6 rad/s and T by 7.9 s: the tolerances below (5e-8 rad/s, the
rounding of MODEL.md's n, and 0.5 s) break on any of them.
"""

import math

import numpy as np
import pytest

from conftest import MECHANICS
from edt_sim_ros.core.scenario import Earth
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load


def test_earth_defaults_are_model_md_literal_values():
    earth = Earth()
    assert earth.gravitational_constant_m3_kg_s2 == 6.673e-11  # G, the paper's
    assert earth.mass_kg == 5.979e24  # M, the paper's
    assert earth.equatorial_radius_m == 6378.137e3  # R_E, WGS-84 (MODEL.md's choice)
    assert earth.rotation_rate_rad_s == 7.2921159e-5  # omega_E
    assert earth.mu_m3_s2 == 6.673e-11 * 5.979e24
    assert load("reference").earth == earth  # the shipped reference uses them


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
def test_reference_orbit_has_model_md_mean_motion_and_period(model):
    sim = Simulation(load("reference", MECHANICS + [f"model={model}"]))
    assert sim.orbit_rate_rad_s == pytest.approx(1.1195e-3, abs=5e-8)  # measured 1.11951e-3
    assert sim.orbital_period_s == pytest.approx(5612.5, abs=0.5)  # measured 5612.46
    # the main satellite at 450 km above R_E, on the ascending node (+X)
    np.testing.assert_allclose(sim.pos_eci_m[0], [6378.137e3 + 450e3, 0.0, 0.0], rtol=0, atol=1e-6)
    r_c, _ = sim.center_of_mass()
    assert np.linalg.norm(sim.pos_eci_m[0]) - np.linalg.norm(r_c) == pytest.approx(50.0, abs=2.0)
    # Kepler with MODEL.md's literal constants at the centre of mass's radius
    assert sim.orbit_rate_rad_s == pytest.approx(
        math.sqrt(6.673e-11 * 5.979e24 / np.linalg.norm(r_c) ** 3), rel=1e-12)
