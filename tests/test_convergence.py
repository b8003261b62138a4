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


@pytest.mark.slow
def test_doubling_elements_and_halving_the_step_changes_the_amplitude_by_under_one_percent():
    default = Simulation(load("case1", CASE))
    _, coarse, _ = simulate("case1", CASE, DURATION_S, sample_s=2.0)
    fine_overrides = CASE + [f"tether.elements={2 * default.scenario.tether.elements}",
                             f"integrator.step_s={default.max_step_s / 2}"]
    _, fine, _ = simulate("case1", fine_overrides, DURATION_S, sample_s=2.0)
    assert coarse.libration_deg_max > 1.0  # a real libration, not a tumble or nothing
    assert coarse.libration_deg_max < 30.0
    assert coarse.libration_deg_max == pytest.approx(fine.libration_deg_max, rel=0.01)


COUPLED = ["electro.enabled=true", "electro.switch=true", "capture.node=main"]
FINEST = ["tether.elements=40", "electro.oml_steps=160", "electro.field_model=midpoints",
          "electro.update_period_s=0"]


@pytest.mark.slow
def test_coupled_defaults_are_converged_against_the_finest_settings():
    """With the Lorentz force on (switch closed), the default numerical settings (N = 20, 40 OML
    steps, the field linearised about the tether's centre, the force every step) against all of
    them at their finest (N = 40 with its step, 160 OML steps, IGRF at every midpoint): the
    libration amplitude and the mean current of Case 1 over 4000 s agree within 1 %.

    Oracle: the model at a finer resolution (self-convergence; bench/convergence.py prints the
    study one setting at a time).  Mutation caught: a default update period of 300 s moves the
    amplitude by 4.2 %.  Measured: amplitude 14.1689 against 14.1711 deg (0.016 %), mean current
    1.315390 A both; the study shows every setting converged well inside 1 % (README).
    """
    _, coarse, _ = simulate("case1", COUPLED, DURATION_S, sample_s=2.0)
    _, fine, _ = simulate("case1", COUPLED + FINEST, DURATION_S, sample_s=2.0)
    assert coarse.libration_deg_max > 1.0
    assert coarse.current_mean_a > 0.1  # the force really acts
    assert coarse.libration_deg_max == pytest.approx(fine.libration_deg_max, rel=0.01)
    assert coarse.current_mean_a == pytest.approx(fine.current_mean_a, rel=0.01)
