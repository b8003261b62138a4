"""Error-controlled generalized-alpha steps (issue 18, "Mission-length runs").

Oracles: the exact circular orbit (a tether in its relative equilibrium turns rigidly at the
orbit rate, so one step's true local error is its distance from the rotated state) for the
local error estimate; RK4 at its automatic step (the paper's integrator, tested on its own)
through the sub-satellite capture, where the fixed 1 s step breaks the strain bound; the closed
form of the PWM on the step grid (tests/test_switch_fraction.py) for the loop's contract.
"""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import MECHANICS
from edt_sim_ros.core import generalized_alpha as ga
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.guards import FINITE, INFO_SIZE
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

GA = ["integrator.method=generalized_alpha"]
ADAPTIVE = GA + ["integrator.step_control=adaptive"]


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 1.0])
def test_the_error_estimate_is_the_true_one_step_error_on_the_circular_orbit(rho_inf):
    """Oracle: the relative equilibrium.  The reference tether, taut and prestretched along the
    local vertical of a circular orbit, turns rigidly about the orbit normal at the orbit rate n;
    after one step of h from that state the exact nodes are the start rotated by n h.  The
    estimate |C| h^2 max |a_(n+1) - a_n| must be that distance (measured 2026-12-18: within
    5e-5 of it up to h = 16 s for rho_inf = 0) and both grow as h^3."""
    sim = Simulation(load("reference", MECHANICS + GA + ["tether.slack=false"]))
    r_com, v_com = sim.center_of_mass()
    normal = np.cross(r_com, v_com) / np.linalg.norm(np.cross(r_com, v_com))
    errors = []
    for h in (2.0, 4.0, 8.0):
        work = ga.workspace(sim.pos_eci_m.shape[0], rho_inf, 1e-10, 50)
        pos, vel = sim.pos_eci_m.copy(), sim.vel_eci_m_s.copy()
        status = ga.solve_step(work, sim.mechanics, pos, vel, np.zeros_like(pos), h,
                               np.zeros(INFO_SIZE))
        assert status == FINITE
        exact = Rotation.from_rotvec(normal * sim.orbit_rate_rad_s * h).apply(sim.pos_eci_m)
        true_error = np.max(np.linalg.norm(work.trial_pos - exact, axis=1))
        assert ga.local_error_m(work, h) == pytest.approx(true_error, rel=1e-3)
        errors.append(true_error)
    assert errors[1] / errors[0] == pytest.approx(8.0, rel=0.01)
    assert errors[2] / errors[1] == pytest.approx(8.0, rel=0.01)


def test_the_error_constant_of_the_trapezoidal_rule():
    """rho_inf = 1 is the trapezoidal rule (tests/test_generalized_alpha.py), whose position
    error per step on a constant jerk j is j h^3 (beta - 1/6) = j h^3 / 12 (Newmark, beta = 1/4)."""
    assert ga.error_constant(1.0) == pytest.approx(1.0 / 12.0, rel=1e-14)


def _sub_satellite_track(overrides, duration_s=160.0, sample_s=5.0):
    """Case 1 (50 kg captured at the sub-satellite at t = 0): the sub-satellite's position and
    the paper angle every ``sample_s`` s."""
    sim = Simulation(load("case1", overrides))
    rows = []
    while sim.time_s < duration_s - 1e-9:
        sim.advance(sample_s)
        rows.append([*sim.pos_eci_m[-1], sim.libration_angles().paper_rad])
    return sim, np.array(rows)


def test_the_fixed_1_s_step_breaks_the_strain_bound_through_the_capture_and_control_does_not():
    """Issue 18: generalized-alpha at a fixed 1 s exceeds integrator.max_strain after Case 1's
    capture at the sub-satellite (measured 2026-12-18: element 13 at 0.108, t = 164 s); with
    error control the same 300 s run through, every element within the bound."""
    with pytest.raises(SimulationError, match=r"beyond integrator\.max_strain = 0\.05"):
        _sub_satellite_track(GA, duration_s=300.0)
    sim, _ = _sub_satellite_track(ADAPTIVE, duration_s=300.0)
    assert sim.time_s == pytest.approx(300.0, abs=1e-9)
    length = sim.scenario.tether.length_m / sim.scenario.tether.elements
    strains = 0.5 * (np.sum(np.diff(sim.pos_eci_m, axis=0) ** 2, axis=1) / length ** 2 - 1)
    assert strains.max() <= sim.scenario.integrator.max_strain
    statistics = sim.newton_statistics()
    assert statistics["steps"] > 300 and statistics["rejections"] > 0  # it did resize


def test_through_the_capture_the_controlled_step_follows_rk4_and_converges_with_the_tolerance():
    """Oracle: RK4 at its automatic step (0.034 s; halving it moves the sub-satellite by 8 mm
    over these 160 s), the mechanics alone.  The sub-satellite's largest distance from RK4's,
    sampled every 5 s through the capture transient (the tether snapping taut and slack), must
    fall as the tolerance does: measured 2026-12-18 0.83 m at 1e-2 m, 0.16 m at 1e-3, 0.020 m
    at 1e-4 (then RK4's own error: 0.0094 m at 1e-5), about tol^(2/3) as a second-order local
    error h^3 ~ tol implies.  Stated bounds: 0.9 m at 1e-2 m and 0.18 m at 1e-3 m, at least 3
    times less per decade of tolerance (without rescaling abar to a new step: 1.02 and 0.21 m).
    (With the Lorentz force, held over the whole 1 s step as at a fixed step, the distance
    levels off near 0.1 m: 1.1, 0.29, 0.11, 0.057 m.)"""
    _, reference = _sub_satellite_track(MECHANICS)
    errors = []
    for tolerance in (1e-2, 1e-3, 1e-4):
        _, track = _sub_satellite_track(
            MECHANICS + ADAPTIVE + [f"integrator.step_tolerance_m={tolerance}"])
        errors.append(np.max(np.linalg.norm(track[:, :3] - reference[:, :3], axis=1)))
    assert errors[0] < 0.9 and errors[1] < 0.18
    assert errors[0] / errors[1] > 3.0
    assert errors[1] / errors[2] > 3.0


def test_after_the_impact_the_step_grows_back_to_the_whole_step():
    """Case 1 captured at the main satellite (a smooth orbit after the impulse): the controller
    shrinks the steps through the impact and then takes the whole 1 s step, so over 600 s it
    takes at most 5 % more steps than the fixed 1 s run (measured 2026-12-18: 5626 steps over
    the 5612 s of an orbit of the deorbit scenario)."""
    sim = Simulation(load("case1", ADAPTIVE + ["capture.node=main"]))
    sim.advance(600.0)
    statistics = sim.newton_statistics()
    assert 600 < statistics["steps"] <= 630
    assert sim._stepper.ga.state[ga.NEXT_STEP_S] >= 1.0


def test_advance_ends_on_time_and_the_pwm_closes_the_integral_of_u_through_the_capture():
    """The loop's contract with a variable step (core/simulation.py): the PWM's pulses fall on
    the grid of the whole step (max_step_s), which the controlled steps subdivide, so K
    intervals of m whole steps at a constant u close floor(K u m) of them: the charge is
    floor(K u m) dt I_closed with the current held (tests/test_switch_fraction.py's closed
    form), and every advance ends at exactly its time, through the capture's small steps."""
    sim = Simulation(load("case1", ADAPTIVE + ["electro.update_period_s=1e9"]))
    u, intervals, period = 0.3, 7, 10.0
    steps = math.ceil(period / sim.max_step_s - 1e-9)
    sim.switch_fraction = u
    for k in range(intervals):
        sim.advance(period)
        assert sim.time_s == pytest.approx((k + 1) * period, abs=1e-9)
    integrals = sim.electro_integrals()
    assert integrals["time_s"] == pytest.approx(intervals * period, rel=1e-12)
    assert integrals["current_as"] == pytest.approx(
        math.floor(intervals * u * steps) * period / steps * sim.current_available_a, rel=1e-9)
    assert sim.newton_statistics()["steps"] > intervals * steps  # the steps were subdivided


@pytest.mark.parametrize("override, message", [
    ("integrator.step_control=variable", "--set integrator.step_control=variable: integrator."
     "step_control = 'variable': must be one of fixed, adaptive"),
    ("integrator.step_tolerance_m=0", "--set integrator.step_tolerance_m=0: integrator."
     "step_tolerance_m = 0.0: must be in [1e-08, 100]"),
    ("integrator.min_step_s=2", "--set integrator.min_step_s=2: integrator.min_step_s = 2.0: "
     "must be in [1e-06, 1]"),
])
def test_bad_step_control_keys_are_one_line(override, message):
    with pytest.raises(InputError) as error:
        load("case1", ADAPTIVE + [override])
    assert str(error.value) == message


@pytest.mark.parametrize("override", ["model=dumbbell", "integrator.method=rk4"])
def test_rk4_ignores_the_step_control_as_it_ignores_the_other_generalized_alpha_keys(override):
    """As integrator.spectral_radius and newton_tolerance_m: the key belongs to generalized_alpha;
    the run is RK4's at its automatic step, bit for bit."""
    sims = [Simulation(load("case1", MECHANICS + extra + [override])) for extra in ([], ADAPTIVE)]
    for sim in sims:
        sim.advance(10.0)
    assert sims[1].integrator_method == "rk4" and sims[1].newton_statistics()["steps"] == 0
    np.testing.assert_array_equal(sims[1].pos_eci_m, sims[0].pos_eci_m)
