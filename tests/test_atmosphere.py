"""Drag (environment.atmosphere; core/atmosphere.py).

Oracles: King-Hele's decay of a circular orbit in an exponential, co-rotating atmosphere
(tests/oracles.py, :func:`king_hele_circular_decay_m`); the drag formulas themselves
at a chosen state (-1/2 rho C_D A |v_rel| v_rel on a body; the cross-flow on a cylinder); and
pymsis called directly for the MSIS grid.
"""

import math
from datetime import datetime, timezone

import numpy as np
import pymsis
import pytest

from edt_sim_ros.core import atmosphere as atm
from edt_sim_ros.core.ionosphere import geodetic
from edt_sim_ros.core.simulation import Simulation, build_atmosphere
from edt_sim_ros.scenarios import load
from oracles import king_hele_circular_decay_m

RHO0, H0, SCALE = 1e-9, 450e3, 60e3  # a dense test atmosphere: ~0.5 km of decay per orbit
SPHERE = ["model=dumbbell", "electro.enabled=false", "environment.atmosphere=exponential",
          f"environment.exponential_density_kg_m3={RHO0}", f"environment.exponential_altitude_m={H0}",
          f"environment.exponential_scale_height_m={SCALE}", "tether.drag_coefficient=0",
          "sub.drag_area_m2=0", "main.drag_area_m2=10", "main.drag_coefficient=2.2"]


def _semi_major_axis(sim):
    r, v = sim.center_of_mass()
    return 1.0 / (2.0 / np.linalg.norm(r) - v @ v / sim.scenario.earth.mu_m3_s2)


def test_sphere_decays_as_king_hele():
    sim = Simulation(load("reference", SPHERE))
    scenario = sim.scenario
    mu, omega = scenario.earth.mu_m3_s2, scenario.earth.rotation_rate_rad_s
    mass = scenario.main.mass_kg + scenario.sub.mass_kg
    delta = 2.2 * 10.0 / mass
    a0 = _semi_major_axis(sim)
    rho_a0 = RHO0 * math.exp(-(a0 - scenario.earth.equatorial_radius_m - H0) / SCALE)
    factor = (1.0 - omega * a0 / math.sqrt(mu / a0)) ** 2
    period = sim.orbital_period_s
    for orbit in range(1, 4):
        sim.advance(period)
        t = orbit * period
        closed = king_hele_circular_decay_m(a0, t, mu, rho_a0, SCALE, delta, factor)
        assert _semi_major_axis(sim) - a0 == pytest.approx(closed, rel=3e-3)  # 8.6e-4
    assert a0 - _semi_major_axis(sim) > 1000.0  # the decay the test measures


def _straight_state(direction):
    """Two nodes 10 km apart along ``direction`` from (R_E + 450 km, 0, 0), moving at 7.6 km/s
    along +Y (ECI): returns pos, vel."""
    r0 = np.array([6828137.0, 0.0, 0.0])
    pos = np.array([r0, r0 + 10e3 * np.asarray(direction, float)])
    vel = np.array([[0.0, 7600.0, 0.0], [0.0, 7600.0, 0.0]])
    return pos, vel


@pytest.mark.parametrize("direction, normal_fraction", [([-1, 0, 0], 1.0), ([0, 1, 0], 0.0),
                                                        ([0, 0.6, -0.8], 0.8)])
def test_bodies_and_cross_flow_on_the_tether(direction, normal_fraction):
    scenario = load("reference", SPHERE[:-4] + ["main.drag_area_m2=3", "sub.drag_area_m2=0.5",
                                                "tether.drag_coefficient=2.0"])
    record = build_atmosphere(scenario)
    pos, vel = _straight_state(direction)
    out = np.zeros((2, 3))
    atm.drag_forces(record, pos, vel, 0.0, out)
    omega = scenario.earth.rotation_rate_rad_s

    def relative(k):
        return vel[k] - np.cross([0.0, 0.0, omega], pos[k])

    def rho(point):
        return RHO0 * math.exp(-(np.linalg.norm(point) - 6378137.0 - H0) / SCALE)

    expected = np.zeros((2, 3))
    for k, cda in ((0, 2.2 * 3.0), (1, 2.2 * 0.5)):
        v = relative(k)
        expected[k] = -0.5 * rho(pos[k]) * cda * np.linalg.norm(v) * v
    mid = pos.mean(axis=0)
    v = vel.mean(axis=0) - np.cross([0.0, 0.0, omega], mid)
    t = (pos[1] - pos[0]) / 10e3
    v_n = v - (v @ t) * t
    # the fraction of the flow normal to the tether (to the 1 m/s the co-rotation adds)
    assert np.linalg.norm(v_n) == pytest.approx(normal_fraction * np.linalg.norm(v), abs=1.0)
    tether = -0.5 * rho(mid) * 2.0 * 0.5e-3 * 10e3 * np.linalg.norm(v_n) * v_n
    expected += tether / 2
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-18)


def test_msis_grid_matches_pymsis():
    epoch = datetime(2026, 5, 3, 7, 0, tzinfo=timezone.utc)
    f107, f107a, ap = 130.0, 120.0, 20.0
    scenario = load("reference", ["environment.atmosphere=msis", f"environment.f107_sfu={f107}",
                                  f"environment.f107a_sfu={f107a}", f"environment.ap={ap}",
                                  f"electro.epoch={epoch.isoformat()}", "field.model=igrf14"])
    record = build_atmosphere(scenario)
    rng = np.random.default_rng(4)
    n = 200
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    r_eci = direction * (6378137.0 + rng.uniform(250e3, 1000e3, n))[:, None]
    t_s = rng.uniform(0.0, 86400.0 - 7 * 3600.0, n)  # inside the epoch's day
    ours = np.array([atm.density(record, *r, t) for r, t in zip(r_eci, t_s)])
    reference = []
    for r, t in zip(r_eci, t_s):
        theta = record.gmst_epoch_rad + record.earth_rotation_rad_s * t
        c, s = math.cos(theta), math.sin(theta)
        lat, lon, alt = geodetic(c * r[0] + s * r[1], c * r[1] - s * r[0], r[2])
        when = np.datetime64(epoch.replace(tzinfo=None)) + np.timedelta64(int(t * 1e6), "us")
        reference.append(np.ravel(pymsis.calculate(when, lon, lat, alt, f107s=f107, f107as=f107a,
                                                   aps=[[ap] * 7], version=2.1))[0])
    error = np.abs(ours / np.array(reference) - 1.0)
    print(f"MSIS grid against pymsis, 250-1000 km: max {error.max():.4f}, "
          f"p95 {np.percentile(error, 95):.4f}")
    assert error.max() < 0.05


def test_scenario_names_are_the_kernel_names():
    from edt_sim_ros.core.scenario import ATMOSPHERES

    assert set(ATMOSPHERES) == set(atm.ATMOSPHERES)


def test_the_drag_is_held_for_the_update_period():
    # Oracle: the definition of environment.update_period_s (the drag of the first step of
    # each period is held through it; 0 recomputes it every step).
    sim = Simulation(load("reference", ["electro.enabled=false", "tether.elements=10",
                                        "environment.atmosphere=exponential",
                                        "environment.update_period_s=1.0"]))
    sim.advance(0.1)
    first = sim._stepper.drag_eci.copy()
    sim.advance(0.8)  # t = 0.9 s: still the drag of t = 0
    assert np.array_equal(sim._stepper.drag_eci, first)
    sim.advance(0.2)  # a step starting at t >= 1 s recomputed it
    assert not np.array_equal(sim._stepper.drag_eci, first)
    every = Simulation(load("reference", ["electro.enabled=false", "tether.elements=10",
                                          "environment.atmosphere=exponential",
                                          "environment.update_period_s=0"]))
    every.advance(0.1)
    held = every._stepper.drag_eci.copy()
    every.advance(0.1)
    assert not np.array_equal(every._stepper.drag_eci, held)
