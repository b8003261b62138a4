"""Initial orbits from Keplerian elements (orbit.eccentricity, raan_rad, argument_of_perigee_rad,
true_anomaly_rad; issue 18).

Oracle: the classical elements recovered from the centre of mass's state by the textbook
conversion (Curtis, Orbital Mechanics for Engineering Students, Algorithm 4.2), written here
independently of core/initial_state.py, and the perigee radius p / (1 + e).
"""

import math
import subprocess

import numpy as np
import pytest

from conftest import EDT
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load


def _elements(r, v, mu):
    """(a, e, i, raan, argp, nu) from r (m), v (m/s): Curtis Algorithm 4.2."""
    h = np.cross(r, v)
    node = np.cross([0.0, 0.0, 1.0], h)
    e_vec = ((v @ v - mu / np.linalg.norm(r)) * r - (r @ v) * v) / mu
    e = np.linalg.norm(e_vec)
    inc = math.acos(h[2] / np.linalg.norm(h))
    raan = math.atan2(node[1], node[0]) % (2 * math.pi)
    argp = math.acos(np.clip(node @ e_vec / (np.linalg.norm(node) * e), -1, 1))
    if e_vec[2] < 0:
        argp = 2 * math.pi - argp
    nu = math.acos(np.clip(e_vec @ r / (e * np.linalg.norm(r)), -1, 1))
    if r @ v < 0:
        nu = 2 * math.pi - nu
    a = 1.0 / (2.0 / np.linalg.norm(r) - v @ v / mu)
    return a, e, inc, raan, argp, nu


@pytest.mark.parametrize("model", ["dumbbell", "ancf"])
def test_the_centre_of_mass_starts_on_the_orbit_of_the_keys(model):
    keys = {"eccentricity": 0.02, "inclination_rad": 0.9, "raan_rad": 1.1,
            "argument_of_perigee_rad": 0.7, "true_anomaly_rad": 2.0}
    sim = Simulation(load("reference", [f"model={model}", "tether.elements=10"]
                          + [f"orbit.{k}={v}" for k, v in keys.items()]))
    r_c, v_c = sim.center_of_mass()
    mu = sim.scenario.earth.mu_m3_s2
    a, e, inc, raan, argp, nu = _elements(r_c, v_c, mu)
    assert e == pytest.approx(keys["eccentricity"], abs=1e-9)
    for got, key in [(inc, "inclination_rad"), (raan, "raan_rad"),
                     (argp, "argument_of_perigee_rad"), (nu, "true_anomaly_rad")]:
        assert got == pytest.approx(keys[key], abs=1e-8), key
    assert sim.orbit_rate_rad_s == pytest.approx(math.sqrt(mu / a ** 3), rel=1e-9)
    # the tether hangs along the local vertical and turns with it: no rate relative to LVLH
    assert abs(sim.libration_angles().paper_rad) < 1e-9


def test_a_perigee_below_100_km_is_refused_in_one_line_with_exit_2():
    # nu = pi starts at the apogee, 450 km: r_p = r_a (1 - e) / (1 + e), 52.2 km for e = 0.03
    with pytest.raises(InputError, match=r"perigee altitude 52\.2\d km"):
        load("reference", ["orbit.eccentricity=0.03", f"orbit.true_anomaly_rad={math.pi}"])
    load("reference", ["orbit.eccentricity=0.03"])  # nu = 0: the start is the perigee
    result = subprocess.run([EDT, "simulate", "reference", "--set", "orbit.eccentricity=0.2",
                             "--set", "orbit.true_anomaly_rad=3.14159"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and result.stderr.strip().count("\n") == 0
    assert "below 100 km, the Karman line" in result.stderr
