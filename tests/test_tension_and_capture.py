"""Gravity-gradient tension and the momentum balance of a capture.

Oracles: the static gravity-gradient tension of a vertical tether, 3 n^2 L m_red (MODEL.md
reference figures); conservation of total linear momentum in a perfectly inelastic impact.
"""

import math

import numpy as np
import pytest

from conftest import MECHANICS
from edt_sim_ros.core.capture import debris_velocity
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


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
@pytest.mark.parametrize("node", ["main", "sub"])
@pytest.mark.parametrize("frame", ["inertial", "relative"])
def test_capture_conserves_linear_momentum(model, node, frame):
    speed = 7800.0 if frame == "inertial" else 50.0
    sim = Simulation(load("reference", MECHANICS + [f"model={model}", "capture.enabled=true",
                                        f"capture.node={node}", "capture.time_s=100",
                                        "capture.mass_kg=50", f"capture.speed_mps={speed}",
                                        f"capture.speed_frame={frame}",
                                        "initial.in_plane_offset_rad=0.1"]))
    sim.advance(99.0)
    assert sim.capture_pending
    k = sim.capture_node
    v_debris = debris_velocity(sim.vel_eci[k], speed, frame)
    before = sim.linear_momentum() + 50.0 * v_debris
    sim.apply_capture()
    after = sim.linear_momentum()
    np.testing.assert_allclose(after, before, rtol=1e-13, atol=1e-13 * np.linalg.norm(before))
    assert sim.mechanics.point_mass[k] == pytest.approx(
        (10_000.0 if node == "main" else 50.0) + 50.0)
    if model == "dumbbell":  # the rod stays rigid: no relative velocity along it
        rod = sim.pos_eci[1] - sim.pos_eci[0]
        assert abs(rod @ (sim.vel_eci[1] - sim.vel_eci[0])) < 1e-9 * np.linalg.norm(rod)


def test_capture_happens_at_its_time_during_advance():
    sim = Simulation(load("case1", MECHANICS + ["capture.time_s=30", "model=dumbbell"]))
    sim.advance(29.0)
    assert sim.capture_pending
    sim.advance(2.0)
    assert not sim.capture_pending
    assert sim.mechanics.point_mass[-1] == pytest.approx(100.0)


def test_a_sub_satellite_capture_at_7800_mps_tumbles_the_dumbbell():
    """MODEL.md: ~80 m/s at the sub-satellite, far beyond sqrt(3) n L ~ 19 m/s."""
    sim = Simulation(load("case1", MECHANICS + ["model=dumbbell"]))
    v_before = np.linalg.norm(sim.vel_eci[-1])
    sim.advance(1.0)
    n = sim.orbit_rate_rad_s
    assert 50 * (7800 - v_before) / 100 == pytest.approx(83.0, abs=2.0)
    assert math.sqrt(3) * n * 10_000 == pytest.approx(19.4, abs=0.2)
    angles = []
    for _ in range(100):
        sim.advance(30.0)
        angles.append(sim.libration_angles()[0])
    assert max(angles) > math.radians(170)
