"""Gravity-gradient tension and the momentum balance of a capture.

Oracles: the static gravity-gradient tension of a vertical tether, 3 n^2 L m_red (MODEL.md
reference figures); the velocities of a perfectly inelastic impact, built in the test from the
consistent mass matrix (ANCF) or the rigid rod's conditions (dumbbell), and the total momentum.
"""

import math

import numpy as np
import pytest

from conftest import MECHANICS
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load


def test_tension_next_to_the_sub_satellite_is_the_gravity_gradient_value():
    sim = Simulation(load("reference", MECHANICS))
    samples = []
    for _ in range(200):
        sim.advance(1.0)
        samples.append(sim.tensions_n()[-1])
    m_main, m_sub = sim.scenario.main.mass_kg, sim.scenario.sub.mass_kg
    expected = 3 * sim.orbit_rate_rad_s ** 2 * sim.scenario.tether.length_m * (
        m_main * m_sub / (m_main + m_sub))
    assert np.mean(samples) == pytest.approx(expected, rel=0.02)


def test_without_prestretch_the_tether_oscillates_axially():
    """The prestretch option is what removes the axial oscillation (it is not a no-op)."""
    sim = Simulation(load("reference", MECHANICS + ["initial.prestretch=false"]))
    samples = []
    for _ in range(60):
        sim.advance(1.0)
        samples.append(sim.tensions_n()[-1])
    assert np.ptp(samples) > 1.0


def _debris_velocity(node_velocity, speed, frame):
    """MODEL.md: along the capturing node's velocity direction; inertial or relative speed."""
    direction = node_velocity / np.linalg.norm(node_velocity)
    return speed * direction if frame == "inertial" else node_velocity + speed * direction


def _ancf_mass_matrix(scenario, point_mass):
    """The consistent mass matrix of one Cartesian component, assembled here from MODEL.md:
    rho A l_e [[1/3, 1/6], [1/6, 1/3]] per element plus the point masses on the diagonal."""
    tether = scenario.tether
    element_mass = tether.density_kg_m3 * math.pi * tether.diameter_m ** 2 / 4 * (
        tether.length_m / tether.elements)
    matrix = np.diag(np.asarray(point_mass, dtype=float))
    for e in range(tether.elements):
        matrix[e:e + 2, e:e + 2] += element_mass * np.array([[1 / 3, 1 / 6], [1 / 6, 1 / 3]])
    return matrix


def _dumbbell_after_capture(pos, vel, masses, node, debris_mass, v_debris):
    """Velocities after a perfectly inelastic capture by a rigid rod's end, built from its two
    conditions: across the rod the ends are free (only the capturing end and the debris share
    momentum); along the rod both ends move together, with the total momentum along it."""
    rod = (pos[1] - pos[0]) / np.linalg.norm(pos[1] - pos[0])
    masses_after = np.array(masses, dtype=float)
    masses_after[node] += debris_mass
    along = (masses @ (vel @ rod) + debris_mass * v_debris @ rod) / masses_after.sum()
    across = vel - np.outer(vel @ rod, rod)
    debris_across = v_debris - (v_debris @ rod) * rod
    across[node] = (masses[node] * across[node] + debris_mass * debris_across) / masses_after[node]
    return across + along * rod


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
@pytest.mark.parametrize("node", ["main", "sub"])
@pytest.mark.parametrize("frame", ["inertial", "relative"])
def test_capture_gives_the_velocities_of_a_perfectly_inelastic_impact(model, node, frame):
    """Oracle: the post-capture velocities built here, independently of core/capture.py.

    ANCF: M' v' = M v + m_d v_d e_k with the consistent mass matrix assembled in this test
    (M' = M + m_d e_k e_k^T); dumbbell: the rod conditions of _dumbbell_after_capture.  Both
    conserve the total momentum, checked too, and the dumbbell's rod keeps its length rate 0.
    """
    speed = 7800.0 if frame == "inertial" else 50.0
    debris_mass = 50.0
    sim = Simulation(load("reference", MECHANICS + [f"model={model}", "capture.enabled=true",
                                        f"capture.node={node}", "capture.time_s=100",
                                        f"capture.mass_kg={debris_mass}",
                                        f"capture.speed_mps={speed}",
                                        f"capture.speed_frame={frame}",
                                        "initial.in_plane_offset_rad=0.1"]))
    sim.advance(99.0)
    assert sim.capture_pending
    k = 0 if node == "main" else sim.pos_eci_m.shape[0] - 1
    pos, vel = sim.pos_eci_m.copy(), sim.vel_eci_m_s.copy()
    masses = np.zeros(pos.shape[0])
    masses[0], masses[-1] = sim.scenario.main.mass_kg, sim.scenario.sub.mass_kg
    v_debris = _debris_velocity(vel[k], speed, frame)
    if frame == "relative":  # 50 m/s faster than the node, along its velocity
        assert np.linalg.norm(v_debris) - np.linalg.norm(vel[k]) == pytest.approx(speed)
    if model == "ancf":
        matrix = _ancf_mass_matrix(sim.scenario, masses)
        momentum = matrix @ vel
        momentum[k] += debris_mass * v_debris
        masses[k] += debris_mass
        expected = np.linalg.solve(_ancf_mass_matrix(sim.scenario, masses), momentum)
        total_before = (matrix @ vel).sum(axis=0) + debris_mass * v_debris
    else:
        expected = _dumbbell_after_capture(pos, vel, masses, k, debris_mass, v_debris)
        total_before = masses @ vel + debris_mass * v_debris
        masses[k] += debris_mass
    sim.apply_capture()
    assert sim.mechanics.point_mass[k] == masses[k]
    np.testing.assert_array_equal(sim.pos_eci_m, pos)  # an impact changes no position
    np.testing.assert_allclose(sim.vel_eci_m_s, expected, rtol=0, atol=1e-9)  # m/s
    np.testing.assert_allclose(sim.linear_momentum(), total_before, rtol=1e-13,
                               atol=1e-13 * np.linalg.norm(total_before))
    if model == "dumbbell":  # the rod stays rigid: no relative velocity along it
        rod = sim.pos_eci_m[1] - sim.pos_eci_m[0]
        assert abs(rod @ (sim.vel_eci_m_s[1] - sim.vel_eci_m_s[0])) < 1e-9 * np.linalg.norm(rod)


def test_capture_happens_at_its_time_during_advance():
    sim = Simulation(load("case1", MECHANICS + ["capture.time_s=30", "model=dumbbell"]))
    sim.advance(29.0)
    assert sim.capture_pending
    sim.advance(2.0)
    assert not sim.capture_pending
    assert sim.mechanics.point_mass[-1] == pytest.approx(100.0)


def test_a_sub_satellite_capture_at_7800_mps_tumbles_the_dumbbell():
    """MODEL.md: ~80 m/s at the sub-satellite, far beyond sqrt(3) n L ~ 19 m/s.

    Oracle: the velocity jump the capture gives the sub-satellite relative to the main
    satellite, measured on the simulation and built here (_dumbbell_after_capture, the debris
    along the sub-satellite's velocity at 7800 m/s); it spins the rod far faster than the
    sqrt(3) n that a dumbbell starting along the vertical survives, and the rod tumbles.
    """
    sim = Simulation(load("case1", MECHANICS + ["model=dumbbell"]))
    assert sim.capture_pending and sim.scenario.capture.time_s == 0.0
    pos, vel = sim.pos_eci_m.copy(), sim.vel_eci_m_s.copy()
    masses = np.array([sim.scenario.main.mass_kg, sim.scenario.sub.mass_kg])
    v_debris = 7800.0 * vel[1] / np.linalg.norm(vel[1])
    expected = _dumbbell_after_capture(pos, vel, masses, 1, 50.0, v_debris)
    sim.apply_capture()
    np.testing.assert_allclose(sim.vel_eci_m_s, expected, rtol=0, atol=1e-9)
    jump = np.linalg.norm((sim.vel_eci_m_s[1] - sim.vel_eci_m_s[0]) - (vel[1] - vel[0]))
    assert 80.0 < jump < 86.0  # m/s: 50 kg at 7800 m/s against 50 kg at about 7634 m/s
    n = sim.orbit_rate_rad_s
    assert jump > 4 * math.sqrt(3) * n * sim.scenario.tether.length_m
    angles = []
    for _ in range(100):
        sim.advance(30.0)
        angles.append(sim.libration_angles().paper_rad)
    assert max(angles) > math.radians(170)
