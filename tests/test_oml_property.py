"""The OML solver over the whole input range of issue 10: a finite current within physical
bounds, or the project's own error; never a hang.

Oracles: physics (MODEL.md, Section 2). No current when E_m <= 0 (the emitter cannot drive
it). Otherwise, along the tether:

- I(0) = 0 at the anode, and 0 <= I(s) <= I_sc = sigma_c E_m A at every node (Sanmartin et al.
  1993: the ohmic limit of a tether whose whole length is at the anode's potential);
- Phi falls along s (dPhi/ds = I/(sigma_c A) - E_m < 0 while I < I_sc), so Phi(0) is its
  largest value and the collection rate dI/ds = k sqrt(Phi), k = e N_e d sqrt(2 e / m_e), is at
  most c = k sqrt(Phi(0)): I(s) <= min(I_sc, c s), hence
  I_av = (1/L) Int I ds <= (1/L) Int_0^L min(I_sc, c s) ds;
- I is concave on the electron-collecting segment (dI/ds falls with Phi) and falls slowly on
  the ion-collecting one, so I_av >= I(L) / 2.

The deadline (2 s per solve, about 10^4 times a solve's warm cost) is the hang guard, not a
speed target: the kernels are compiled (or loaded from numba's cache) before the first
example, so that a cold cache does not count.
"""

import math
from datetime import timedelta

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.oml import (ALUMINIUM_CONDUCTIVITY_S_M, ELECTRON_MASS_KG,
                                  ELEMENTARY_CHARGE_C, solve_straight_tether)

RELATIVE_SLACK = 2e-5  # RK4 along s overshoots I_sc by up to 5e-6 where I saturates


def log_uniform(low, high):
    return st.floats(math.log10(low), math.log10(high)).map(lambda e: 10.0 ** e)


@pytest.fixture(scope="module", autouse=True)
def compiled():
    """One solve before the first example: compilation is not part of the deadline."""
    solve_straight_tether(10e3, 5e-4, 0.1, 1e11)


def hang_guard(examples):
    return settings(max_examples=examples, deadline=timedelta(seconds=2), derandomize=True,
                    database=None)


def solve_or_one_line_error(*args, **kwargs):
    """The solution, or None after the solver's own one-line SimulationError."""
    try:
        return solve_straight_tether(*args, **kwargs)
    except SimulationError as error:
        assert "\n" not in str(error)
        return None


def collection_bound_a(length_m, short_circuit_a, slope_a_m):
    """(1/L) Int_0^L min(I_sc, c s) ds, A."""
    saturation_m = short_circuit_a / slope_a_m if slope_a_m > 0 else math.inf
    if saturation_m >= length_m:
        return slope_a_m * length_m / 2
    return short_circuit_a * (1 - saturation_m / (2 * length_m))


def test_oml_gives_a_bounded_finite_current_or_a_clear_error():
    """300 examples of a driving field; the bounds are checked, not skipped: at least 90 % of
    them must solve."""
    solved = []

    @hang_guard(300)
    @given(electron_density_m3=log_uniform(1e9, 1e13), emf_v_m=log_uniform(1e-4, 0.3),
           length_m=log_uniform(100.0, 50e3), diameter_m=log_uniform(1e-4, 3e-3),
           cathode_drop_v=st.one_of(st.just(0.0), st.floats(0.0, 200.0)),
           emitter_impedance_ohm=st.one_of(st.just(0.0), st.floats(0.0, 1000.0)),
           n_elem=st.sampled_from([1, 5, 20]))
    def check(electron_density_m3, emf_v_m, length_m, diameter_m, cathode_drop_v,
              emitter_impedance_ohm, n_elem):
        solution = solve_or_one_line_error(length_m, diameter_m, emf_v_m, electron_density_m3,
                                           cathode_drop_v=cathode_drop_v,
                                           emitter_impedance_ohm=emitter_impedance_ohm,
                                           n_elem=n_elem)
        solved.append(solution is not None)
        if solution is not None:
            assert_within_physical_bounds(solution, electron_density_m3, emf_v_m, length_m,
                                          diameter_m)
    check()
    assert sum(solved) >= 0.9 * len(solved)


def assert_within_physical_bounds(solution, electron_density_m3, emf_v_m, length_m,
                                  diameter_m):
    """The bounds of the module docstring, for the default conductivity."""
    mean_a, cathode_a = solution.current_mean_a, solution.current_cathode_a
    nodes_a = solution.node_current_a
    assert math.isfinite(mean_a) and math.isfinite(cathode_a)
    short_circuit_a = ALUMINIUM_CONDUCTIVITY_S_M * emf_v_m * math.pi * diameter_m ** 2 / 4
    slope_a_m = electron_density_m3 * ELEMENTARY_CHARGE_C * diameter_m * math.sqrt(
        2 * ELEMENTARY_CHARGE_C * max(solution.anode_potential_v, 0.0) / ELECTRON_MASS_KG)
    upper_a = [min(short_circuit_a, slope_a_m * s) * (1 + RELATIVE_SLACK)
               for s in solution.node_s_m]
    assert nodes_a[0] == 0.0
    assert all(0.0 <= node <= upper for node, upper in zip(nodes_a, upper_a)), (nodes_a, upper_a)
    assert cathode_a == pytest.approx(nodes_a[-1], rel=1e-12, abs=0.0)
    bound_a = collection_bound_a(length_m, short_circuit_a, slope_a_m)
    assert cathode_a / 2 * (1 - RELATIVE_SLACK) <= mean_a <= bound_a * (1 + RELATIVE_SLACK)


@hang_guard(50)
@given(electron_density_m3=log_uniform(1e9, 1e13),
       emf_v_m=st.one_of(st.just(0.0), st.just(-0.0), st.floats(-0.3, 0.0)),
       length_m=log_uniform(100.0, 50e3), diameter_m=log_uniform(1e-4, 3e-3))
def test_no_current_without_a_driving_field(electron_density_m3, emf_v_m, length_m,
                                            diameter_m):
    solution = solve_or_one_line_error(length_m, diameter_m, emf_v_m, electron_density_m3)
    assert solution is not None
    assert solution.current_mean_a == 0.0 and solution.current_cathode_a == 0.0
    assert not solution.node_current_a.any()
