"""The defaults are converged: doubling N and halving the step move the libration amplitude of
a capture case by less than 1% (the study behind the defaults; README "Convergence").

Oracle: the model itself at twice the resolution (self-convergence).  Case 1 is captured at the
main satellite here: at the sub-satellite the system tumbles (README), and the amplitude of a
tumbling system is always ~180 degrees, which would make this test unable to fail.
"""

import pytest

from conftest import MECHANICS, simulate
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

CASE = MECHANICS + ["capture.node=main"]
DURATION_S = 4000.0  # more than one in-plane libration period (~3240 s)


def test_doubling_elements_and_halving_the_step_changes_the_amplitude_by_under_one_percent():
    default = Simulation(load("case1", CASE))
    _, coarse, _ = simulate("case1", CASE, DURATION_S, sample_s=2.0)
    fine_overrides = CASE + [f"tether.elements={2 * default.scenario.tether.elements}",
                             f"integrator.step_s={default.max_step_s / 2}"]
    _, fine, _ = simulate("case1", fine_overrides, DURATION_S, sample_s=2.0)
    assert coarse.libration_deg_max > 1.0  # a real libration, not a tumble or nothing
    assert coarse.libration_deg_max < 30.0
    assert coarse.libration_deg_max == pytest.approx(fine.libration_deg_max, rel=0.01)
