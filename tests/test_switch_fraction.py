"""A modulated current: ``Simulation.switch_fraction`` u in [0, 1] as PWM of the switch.

Oracles: the closed form of pulse-width modulation (the mean current over an interval of length
T closed for u T is u times the closed circuit's current, held through the interval); the
impulse of the Lorentz force (linear momentum: the change under u is u times the change under
a closed switch, relative to an open one, to the variation of gravity between the runs).
"""

import math

import numpy as np
import pytest

from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

PERIOD_S = 10.0  # one interval; the force is recomputed once per interval (held through it)


def sim_of(model="dumbbell"):
    return Simulation(load("reference", [f"model={model}", f"electro.update_period_s={PERIOD_S}"]))


@pytest.mark.parametrize("model", ["dumbbell", "ancf"])
@pytest.mark.parametrize("u", [0.0, 0.05, 0.3, 0.999, 1.0])
def test_mean_current_of_an_interval_is_u_times_the_closed_current(model, u):
    """Oracle: PWM's closed form, Int I dt = u T I_closed (the current is held over T)."""
    sim = sim_of(model)
    sim.advance(PERIOD_S)  # past the start
    before = sim.electro_integrals()
    sim.switch_fraction = u
    assert sim.current_a == pytest.approx(u * sim.current_available_a, rel=1e-15)
    sim.advance(PERIOD_S)
    after = sim.electro_integrals()
    assert after["time_s"] - before["time_s"] == pytest.approx(PERIOD_S, rel=1e-12)
    charge = after["current_as"] - before["current_as"]
    available = after["current_available_as"] - before["current_available_as"]
    assert available == pytest.approx(PERIOD_S * sim.current_available_a, rel=1e-12)
    assert charge == pytest.approx(u * available, rel=1e-12, abs=1e-15)
    assert sim.time_s == pytest.approx(2 * PERIOD_S, abs=1e-9)


def test_the_impulse_on_the_centre_of_mass_is_u_times_the_closed_one():
    """Oracle: momentum balance; p(u) - p(0) = u (p(1) - p(0)) for the held force."""
    momenta = {}
    for u in (0.0, 0.4, 1.0):
        sim = sim_of()
        sim.switch_fraction = u
        sim.advance(PERIOD_S)
        momenta[u] = sim.linear_momentum()
    closed = momenta[1.0] - momenta[0.0]
    assert np.linalg.norm(closed) > 1.0  # N s: a force of ~0.15 N for 10 s
    np.testing.assert_allclose(momenta[0.4] - momenta[0.0], 0.4 * closed,
                               rtol=0, atol=1e-4 * np.linalg.norm(closed))


def test_switch_closed_follows_the_fraction_and_sets_it():
    sim = sim_of()
    sim.switch_fraction = 0.25
    assert sim.switch_closed and sim.switch_fraction == 0.25
    sim.switch_fraction = 0.0
    assert not sim.switch_closed and not sim.applied_force_eci.any()
    sim.switch_closed = True
    assert sim.switch_fraction == 1.0
    np.testing.assert_array_equal(sim.applied_force_eci, sim.closed_force_eci)
    sim.switch_closed = False
    assert sim.switch_fraction == 0.0


@pytest.mark.parametrize("bad", [-0.1, 1.5, math.nan, math.inf])
def test_a_fraction_outside_0_1_is_refused(bad):
    sim = sim_of()
    with pytest.raises(ValueError, match=r"switch_fraction must be in \[0, 1\]"):
        sim.switch_fraction = bad
    assert sim.switch_fraction == 1.0  # unchanged (the reference scenario's switch is closed)
