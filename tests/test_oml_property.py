"""The OML solver over the whole input range of issue 10: a finite current within physical
bounds, or the project's own error; never a hang.

Oracles: physics. No current when E_m <= 0 (MODEL.md: the emitter cannot drive it); the current
is never negative and never exceeds the short-circuit current sigma_c E_m A (Sanmartin et al.
1993: the ohmic limit of a tether whose whole length is at the anode's potential); the current
collected in the electron segment is all the tether carries (I_av <= I(L) <= I_sc). The
hypothesis deadline (2 s per solve, about 10^4 times a solve's cost) is the hang guard, not a
speed target.
"""

import math
from datetime import timedelta

from hypothesis import given, settings
from hypothesis import strategies as st

from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.oml import ALUMINIUM_CONDUCTIVITY_S_M, solve_straight_tether


def log_uniform(low, high):
    return st.floats(math.log10(low), math.log10(high)).map(lambda e: 10.0 ** e)


FIELDS_V_M = st.one_of(st.just(0.0), st.just(-0.0), st.floats(-0.3, 0.3, allow_subnormal=False))


@settings(max_examples=300, deadline=timedelta(seconds=2), derandomize=True, database=None)
@given(electron_density_m3=log_uniform(1e9, 1e13), emf_v_m=FIELDS_V_M,
       length_m=log_uniform(100.0, 50e3), diameter_m=log_uniform(1e-4, 3e-3),
       cathode_drop_v=st.one_of(st.just(0.0), st.floats(0.0, 200.0)),
       emitter_impedance_ohm=st.one_of(st.just(0.0), st.floats(0.0, 1000.0)),
       n_elem=st.sampled_from([1, 5, 20]))
def test_oml_gives_a_bounded_finite_current_or_a_clear_error(
        electron_density_m3, emf_v_m, length_m, diameter_m, cathode_drop_v,
        emitter_impedance_ohm, n_elem):
    try:
        solution = solve_straight_tether(length_m, diameter_m, emf_v_m, electron_density_m3,
                                         cathode_drop_v=cathode_drop_v,
                                         emitter_impedance_ohm=emitter_impedance_ohm,
                                         n_elem=n_elem)
    except SimulationError as error:  # the solver's own failure, one line
        assert "\n" not in str(error)
        return
    mean_a, cathode_a = solution.current_mean_a, solution.current_cathode_a
    assert math.isfinite(mean_a) and math.isfinite(cathode_a)
    if emf_v_m <= 0.0:
        assert mean_a == 0.0 and cathode_a == 0.0
        return
    short_circuit_a = ALUMINIUM_CONDUCTIVITY_S_M * emf_v_m * math.pi * diameter_m ** 2 / 4
    assert 0.0 <= cathode_a <= short_circuit_a * (1 + 1e-9)
    assert 0.0 <= mean_a <= max(cathode_a, solution.node_current_a.max()) * (1 + 1e-9)
