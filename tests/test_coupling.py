"""Electrodynamics coupled into the motion (issue 3): the Lorentz force inside the RK4 loop.

Oracles, named per test: the mechanics-only orbit (switch open must give it bit for bit); the
external-force hook of the mechanics (electrodynamics must add on top of it, not replace it);
the closed-circuit kernel evaluated independently from Python (electrodynamics.lorentz_state)
at the state a step starts from; the schedule of update_period_s counted.
"""

import math
import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from edt_sim_ros.core.electrodynamics import lorentz_state
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.oml import OmlStatus
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

ON = ["electro.enabled=true"]
OFF = ["electro.enabled=false"]  # the mechanics alone (the shipped files turn it on)
MODELS = ["ancf", "dumbbell"]


def sim_of(model, *overrides):
    return Simulation(load("reference", [f"model={model}", *overrides]))


@pytest.mark.parametrize("model", MODELS)
def test_open_switch_gives_the_mechanics_only_orbit_exactly(model):
    """Oracle: the electrodynamics-off simulation; an open switch applies exactly zero."""
    mechanics = sim_of(model, *OFF)
    open_switch = sim_of(model, *ON, "electro.switch=false")
    for sim in (mechanics, open_switch):
        sim.advance(60.0)
    assert np.array_equal(open_switch.pos_eci_m, mechanics.pos_eci_m)
    assert np.array_equal(open_switch.vel_eci_m_s, mechanics.vel_eci_m_s)
    assert not open_switch.applied_force_eci_n.any()
    assert open_switch.current_a == 0.0
    # the closed-circuit force is still computed (a controller needs it) ...
    assert np.linalg.norm(open_switch.closed_total_force_eci_n) > 0.01
    assert open_switch.current_available_a > 0.1
    # ... and closing the switch would have moved the orbit
    closed = sim_of(model, *ON)
    closed.advance(60.0)
    assert np.abs(closed.pos_eci_m - mechanics.pos_eci_m).max() > 1e-3


@pytest.mark.parametrize("model", MODELS)
def test_force_is_the_closed_circuit_force_of_the_step_start_state(model):
    """Oracle: lorentz_state (the kernel called from Python, cold start) at the state and time
    the last step started from, held through the step."""
    sim = sim_of(model, *ON)
    sim.advance(20.0)
    dt = sim.max_step_s
    pos, vel, t = sim.pos_eci_m.copy(), sim.vel_eci_m_s.copy(), sim.time_s
    sim.advance(dt)  # one step
    expected = lorentz_state(sim.electrodynamics, pos, vel, t)
    assert expected.status is OmlStatus.OK
    np.testing.assert_allclose(sim.closed_force_eci_n, expected.force_eci, rtol=1e-6,
                               atol=1e-9 * np.abs(expected.force_eci).max())
    np.testing.assert_allclose(sim.applied_force_eci_n, sim.closed_force_eci_n, rtol=0, atol=0)
    assert sim.current_a == pytest.approx(expected.current_mean_a, rel=1e-6)
    # every step recomputes: one solve per step plus the one at t = 0
    assert sim.electro_integrals()["updates"] == sim.steps + 1


def test_switch_is_settable_between_steps_and_only_gates_the_applied_force():
    sim = sim_of("dumbbell", *ON)
    sim.advance(10.0)
    assert sim.switch_closed and np.array_equal(sim.applied_force_eci_n, sim.closed_force_eci_n)
    sim.switch_closed = False
    assert not sim.applied_force_eci_n.any() and sim.closed_force_eci_n.any()
    sim.advance(10.0)
    integrals = sim.electro_integrals()
    # 10 s closed then 10 s open: half the available charge flowed
    assert integrals["current_as"] == pytest.approx(
        integrals["current_available_as"] / 2, rel=0.01)
    sim.switch_closed = True
    assert np.array_equal(sim.applied_force_eci_n, sim.closed_force_eci_n)


def test_external_hook_is_added_on_top_of_the_lorentz_force():
    """Oracle: the mechanics alone with the same hook force; with the switch open the
    electrodynamic simulation must follow it exactly, with the switch closed it must not."""
    push = np.zeros((2, 3))
    push[:, 2] = 0.5  # N on each end, out of plane
    runs = {}
    for name, extra in (("mechanics", OFF), ("open", ON + ["electro.switch=false"]),
                        ("closed", ON)):
        sim = sim_of("dumbbell", *extra)
        sim.nodal_force_eci_n[:] = push
        sim.advance(50.0)
        runs[name] = sim
    assert np.array_equal(runs["open"].pos_eci_m, runs["mechanics"].pos_eci_m)
    assert np.abs(runs["closed"].pos_eci_m - runs["mechanics"].pos_eci_m).max() > 1e-3
    # the hook acted in the closed run too: it left the equatorial plane like the others
    assert runs["closed"].pos_eci_m[:, 2].mean() == pytest.approx(
        runs["mechanics"].pos_eci_m[:, 2].mean(), rel=0.05)
    assert runs["mechanics"].pos_eci_m[:, 2].mean() > 1.0


@pytest.mark.parametrize("model", MODELS)
def test_update_period_holds_the_force_and_stays_close_to_every_step(model):
    """Oracle: counting the schedule (one solve per started period, plus t = 0); the held
    force changes the mean current by far less than the issue's 1 % over 300 s."""
    every = sim_of(model, *ON)
    held = sim_of(model, *ON, "electro.update_period_s=1.0")
    for sim in (every, held):
        sim.advance(300.0)
    assert held.electro_integrals()["updates"] == 300 + 1
    mean = {name: s.electro_integrals()["current_as"] / 300.0
            for name, s in (("every", every), ("held", held))}
    assert mean["held"] == pytest.approx(mean["every"], rel=1e-3)
    if model == "ancf":
        assert every.electro_integrals()["updates"] == every.steps + 1 > 300 * 20


def test_oml_failure_stops_the_run_and_names_the_time():
    sim = sim_of("ancf", *ON, "tether.elements=4")
    sim.advance(5.0)
    sim.vel_eci_m_s[2, 0] = math.nan  # a non-finite input of the OML solve at the next step
    with pytest.raises(SimulationError, match=r"t = 5 s .*OML current solution failed "
                                              r"\(NON_FINITE\)"):
        sim.advance(1.0)
    assert sim.time_s == pytest.approx(5.0)


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="counts allocations of compiled kernels")
def test_coupled_loop_allocates_nothing_per_step():
    """Oracle: numba's runtime allocation counter (NUMBA_NRT_STATS=1, in a fresh process): a
    call of the coupled loop allocates the same for 1 step as for 300 (only its arguments)."""
    script = """
from numba.core.runtime import rtsys
from edt_sim_ros.core.scenario_loader import load_scenario
from edt_sim_ros.core.simulation import Simulation
sim = Simulation(load_scenario(None, ["electro.enabled=true"]))
dt = sim.max_step_s
sim.advance(dt)
counts = []
for steps in (1, 300, 1, 300):
    before = rtsys.get_allocation_stats().alloc
    sim.advance(steps * dt)
    counts.append(rtsys.get_allocation_stats().alloc - before)
print(*counts)
"""
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                          check=True, timeout=300)
    counts = [int(word) for word in done.stdout.split()]
    assert len(set(counts)) == 1, counts
