"""The J2 term (gravity.j2; issue 18), in RK4's force and in generalized-alpha's residual.

Oracles: the secular rates of first-order theory (Vallado, Fundamentals of Astrodynamics and
Applications, 4th ed., eqs. 9-41 and 9-42; Curtis eqs. 4.52, 4.53) measured from runs,

    dOmega/dt = -3/2 n J2 (R_E/p)^2 cos i,
    domega/dt = +3/4 n J2 (R_E/p)^2 (5 cos^2 i - 1)   (the longitude of perigee of an
                equatorial orbit turns at dOmega/dt + domega/dt = +3/2 n J2 (R_E/p)^2),

and, since J2's field is static in ECI, the conservation of the total energy with J2's
potential (whose gradient the forces must be, quadrature included).  The rates are taken at
the same phase each revolution (the ascending node; the perigee), where the short-period terms
repeat, and compared through a least-squares slope.
"""

import math

import numpy as np
import pytest

from conftest import MECHANICS
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

J2_ON = ["gravity.j2=true", "electro.enabled=false", "model=dumbbell"]
ORBITS = 4


def _theory_factor(sim, a, e):
    """n J2 (R_E/p)^2 of the scenario, rad/s."""
    mu = sim.scenario.earth.mu_m3_s2
    p = a * (1 - e * e)
    return (math.sqrt(mu / a ** 3) * sim.scenario.gravity.j2_coefficient
            * (sim.scenario.earth.equatorial_radius_m / p) ** 2)


def _samples(sim, step_s, duration_s):
    """Times (s) and the centre of mass's (r, v), every step_s over duration_s."""
    times, states = [0.0], [sim.center_of_mass()]
    while sim.time_s < duration_s:
        sim.advance(step_s)
        times.append(sim.time_s)
        states.append(sim.center_of_mass())
    return np.array(times), states


def _mean_a(sim, states):
    mu = sim.scenario.earth.mu_m3_s2
    return np.mean([1.0 / (2.0 / np.linalg.norm(r) - v @ v / mu) for r, v in states])


def test_nodal_regression_matches_first_order_theory():
    inclination = math.radians(51.6)
    sim = Simulation(load("reference", J2_ON + [f"orbit.inclination_rad={inclination}"]))
    times, states = _samples(sim, 5.0, ORBITS * sim.orbital_period_s + 60.0)
    node_times, raan = [], []
    for k in range(1, len(states)):
        z0, z1 = states[k - 1][0][2], states[k][0][2]
        if z0 < 0.0 <= z1:  # ascending node between the samples: interpolate the RAAN there
            w = -z0 / (z1 - z0)
            angles = [math.atan2(h[0], -h[1]) for h in
                      (np.cross(*states[k - 1]), np.cross(*states[k]))]
            raan.append((1 - w) * angles[0] + w * np.unwrap(angles)[1])
            node_times.append((1 - w) * times[k - 1] + w * times[k])
    assert len(raan) >= ORBITS
    measured = np.polyfit(node_times, np.unwrap(raan), 1)[0]
    theory = -1.5 * _theory_factor(sim, _mean_a(sim, states), 0.0) * math.cos(inclination)
    assert measured == pytest.approx(theory, rel=5e-3)


def test_apsidal_rotation_matches_first_order_theory():
    e = 0.05
    sim = Simulation(load("reference", J2_ON + [f"orbit.eccentricity={e}"]))
    mu = sim.scenario.earth.mu_m3_s2
    times, states = _samples(sim, 5.0, ORBITS * sim.orbital_period_s + 60.0)

    def perigee_longitude(r, v):
        e_vec = ((v @ v - mu / np.linalg.norm(r)) * r - (r @ v) * v) / mu
        return math.atan2(e_vec[1], e_vec[0])

    passes, longitude = [], []
    for k in range(1, len(states)):
        rv0, rv1 = states[k - 1][0] @ states[k - 1][1], states[k][0] @ states[k][1]
        if rv0 < 0.0 <= rv1:  # the perigee (r . v = 0, r falling then rising)
            w = -rv0 / (rv1 - rv0)
            angles = np.unwrap([perigee_longitude(*states[k - 1]), perigee_longitude(*states[k])])
            longitude.append((1 - w) * angles[0] + w * angles[1])
            passes.append((1 - w) * times[k - 1] + w * times[k])
    assert len(passes) >= ORBITS
    measured = np.polyfit(passes, np.unwrap(longitude), 1)[0]
    theory = 1.5 * _theory_factor(sim, _mean_a(sim, states), e)
    assert measured == pytest.approx(theory, rel=1e-2)


@pytest.mark.parametrize("method", ["rk4", "generalized_alpha"])
def test_energy_with_j2_potential_is_conserved(method):
    # Inclined, so that J2's force has every component; no damping, no slack clip.
    overrides = MECHANICS + ["gravity.j2=true", "orbit.inclination_rad=0.9", "tether.damping_s=0",
                             "tether.slack=false", "initial.in_plane_offset_rad=0.05",
                             f"integrator.method={method}", "integrator.spectral_radius=1"]
    sim = Simulation(load("reference", overrides))
    off = Simulation(load("reference", [o for o in overrides if o != "gravity.j2=true"]))
    energy0 = sim.energy_j()
    assert energy0 != off.energy_j()  # the potential includes J2
    sim.advance(600.0)
    off.advance(600.0)
    assert abs(sim.energy_j() - energy0) / abs(energy0) < (1e-10 if method == "rk4" else 1e-8)
    assert np.abs(sim.pos_eci_m - off.pos_eci_m).max() > 10.0  # J2 moved the tether
