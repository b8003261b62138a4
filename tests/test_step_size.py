"""The automatic step (oracle: RK4's stability polynomial and its known interval limits)."""

import math

import pytest

from conftest import MECHANICS
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.rk4 import stable_step_kelvin_voigt
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load


def test_undamped_limit_is_rk4s_imaginary_axis_bound():
    # |R(i y)| <= 1 holds for |y| <= 2 sqrt(2)
    assert stable_step_kelvin_voigt(10.0, 0.0, 1.0) == pytest.approx(2 * math.sqrt(2) / 10.0,
                                                                     rel=1e-6)


def test_heavily_damped_limit_is_rk4s_real_axis_bound():
    # overdamped: the fast eigenvalue ~ -alpha omega^2; RK4's real interval is [-2.7853, 0]
    omega, alpha = 1000.0, 1.0
    assert stable_step_kelvin_voigt(omega, alpha, 1.0) == pytest.approx(
        2.785293563 / (alpha * omega ** 2), rel=1e-3)


def test_automatic_step_is_stable_and_a_step_well_beyond_it_is_not():
    sim = Simulation(load("reference", MECHANICS + ["tether.elements=10",
                                                    "integrator.stability_fraction=1"]))
    sim.advance(300.0)
    assert sim.max_step_s == pytest.approx(stable_step_kelvin_voigt(
        math.sqrt(12 * 131e9 / 1450) / 1000.0, 0.01, 1.0))
    assert max(sim.tensions_n()) < 10.0
    unstable = Simulation(load("reference", MECHANICS + ["tether.elements=10",
                                                         f"integrator.step_s={1.5 * sim.max_step_s}",
                                                         "integrator.allow_unstable_step=true",
                                                         # no strain bound: it would stop the
                                                         # blow-up before the NaN (issue 10)
                                                         "integrator.max_strain=inf"]))
    with pytest.raises(SimulationError, match=r"a node (position|velocity) turned non-finite"):
        unstable.advance(300.0)
    assert 0 < unstable.time_s < 300.0  # the state is kept at the last finite one
