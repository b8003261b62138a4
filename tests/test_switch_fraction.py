"""A modulated current: ``Simulation.switch_fraction`` u in [0, 1] as PWM of the switch.

Oracles: the closed form of the PWM on the step grid (after K intervals of m steps of dt at a
constant u, the switch was closed floor(K u m) steps: the charge is floor(K u m) dt I_closed
with the closed circuit's current held); the impulse of the Lorentz force (linear momentum: the
change under u is u times the change under a closed switch, relative to an open one, to the
variation of gravity between the runs).
"""

import math

import numpy as np
import pytest

from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

PERIOD_S = 10.0  # one interval (a control period)
HELD = "electro.update_period_s=1e9"  # the closed-circuit force of t = 0, held through the run


def sim_of(model="dumbbell"):
    return Simulation(load("reference", [f"model={model}", HELD]))


@pytest.mark.parametrize("model", ["dumbbell", "ancf"])
@pytest.mark.parametrize("u", [0.0, 0.05, 0.3, 0.999, 1.0])
def test_closed_time_and_charge_are_the_step_grid_pwm_closed_form(model, u):
    """Oracle: K intervals of m steps at a constant u close floor(K u m) steps."""
    sim = sim_of(model)
    intervals = 7
    steps = math.ceil(PERIOD_S / sim.max_step_s - 1e-9)
    dt = PERIOD_S / steps
    sim.switch_fraction = u
    assert sim.current_a == pytest.approx(u * sim.current_available_a, rel=1e-15)
    for _ in range(intervals):
        sim.advance(PERIOD_S)
    integrals = sim.electro_integrals()
    closed_steps = math.floor(intervals * u * steps)
    assert integrals["time_s"] == pytest.approx(intervals * PERIOD_S, rel=1e-12)
    assert integrals["current_as"] == pytest.approx(
        closed_steps * dt * sim.current_available_a, rel=1e-9, abs=1e-15)
    # the constructor's solve and the first step's, both at t = 0: the current was held
    assert integrals["updates"] == 2
    assert sim.time_s == pytest.approx(intervals * PERIOD_S, abs=1e-9)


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
    assert not sim.switch_closed and not sim.applied_force_eci_n.any()
    sim.switch_closed = True
    assert sim.switch_fraction == 1.0
    np.testing.assert_array_equal(sim.applied_force_eci_n, sim.closed_force_eci_n)
    sim.switch_closed = False
    assert sim.switch_fraction == 0.0


@pytest.mark.parametrize("bad", [-0.1, 1.5, math.nan, math.inf])
def test_a_fraction_outside_0_1_is_refused(bad):
    sim = sim_of()
    with pytest.raises(ValueError, match=r"switch_fraction must be in \[0, 1\]"):
        sim.switch_fraction = bad
    assert sim.switch_fraction == 1.0  # unchanged (the reference scenario's switch is closed)
