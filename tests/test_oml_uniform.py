"""Tests of the closed-form OML solution of a one-element tether with an ideal emitter
(core/oml_uniform.py); each names its oracle."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from edt_sim_ros.core.oml import (ELECTRON_MASS_KG, ELEMENTARY_CHARGE_C, ION_MASS_O_PLUS_KG,
                                  OmlStatus, solve_oml_profile)
from edt_sim_ros.core.oml_uniform import SATURATION_LENGTH, solve_uniform_ideal

DIAMETER_M = 1e-3  # the deorbit's Case 1 tether
LENGTH_M = 10_000.0
RESISTANCE_OHM_M = 4.0 / (3.5e7 * math.pi * DIAMETER_M ** 2)
K_PER_DENSITY = ELEMENTARY_CHARGE_C * DIAMETER_M * math.sqrt(2.0 * ELEMENTARY_CHARGE_C
                                                             / ELECTRON_MASS_KG)
# Sanmartin, Martinez-Sanchez and Ahedo (1993), ideal emitter, uniform E_m: i_av = I_av / I_sc
# against l = L / L*_S, L*_S = [9 pi^2 m_e sigma_c^2 E_m R^2 / (128 e^3 N_e^2)]^(1/3);
# 1 - 1/l for l >= 4 (tests/test_oml.py has the same table)
PUBLISHED_AVERAGE_CURRENT = {0.5: 0.09927, 1.0: 0.24907, 2.0: 0.51237, 3.0: 0.66680,
                             4.0: 0.75, 8.0: 0.875}


def closed_form(field_v_m, density_m3, length_m=LENGTH_M):
    """solve_uniform_ideal on the test tether: (status, Phi(0), I(L), s_B, I_av, i_first)."""
    arrays = (np.empty(1), np.empty(1), np.empty(2), np.empty(2))
    result = solve_uniform_ideal(np.array([field_v_m]), np.array([length_m]),
                                 np.array([density_m3]), DIAMETER_M, RESISTANCE_OHM_M, *arrays)
    assert arrays[0][0] == result[4] and arrays[2][1] == result[2]
    assert arrays[3][0] == result[1] and arrays[2][0] == 0.0 and arrays[3][1] == 0.0
    return (*result, arrays[1][0])


def sanmartin_scale_m(field_v_m, density_m3):
    """L*_S of Sanmartin et al. (1993) for the test tether (sigma_c = 3.5e7 S/m)."""
    radius_m = DIAMETER_M / 2.0
    return (9.0 * math.pi ** 2 * ELECTRON_MASS_KG * 3.5e7 ** 2 * field_v_m * radius_m ** 2
            / (128.0 * ELEMENTARY_CHARGE_C ** 3 * density_m3 ** 2)) ** (1.0 / 3.0)


def scipy_solution(field_v_m, density_m3, length_m=LENGTH_M):
    """Independent oracle, from MODEL.md's equations with scipy: solve_ivp (DOP853) from the
    anode with two terminal events, Phi = 0 (the shot falls short) and I = I_sc with Phi > 0
    (it overshoots, Phi rising after), Phi(0) bisected between the two 60 times; the answer is
    the shot that falls short last, reaching Phi = 0 at s_B, then Phi = 0 and I = I(s_B) to L
    (on a tether shorter than the saturation length s_B is L).  Returns Phi(0), I(L), s_B,
    I_av and the first moment (1/L) Int I s/L ds."""
    k_e = density_m3 * K_PER_DENSITY
    short_circuit_a = field_v_m / RESISTANCE_OHM_M

    def rhs(s, y):  # I, Phi, Int I ds, Int I s ds
        return [k_e * math.sqrt(max(y[1], 0.0)), RESISTANCE_OHM_M * y[0] - field_v_m, y[0],
                y[0] * s]

    def zero_potential(s, y):
        return y[1]
    zero_potential.terminal = True
    zero_potential.direction = -1

    def saturated(s, y):
        return y[0] - short_circuit_a
    saturated.terminal = True
    saturated.direction = 1

    def shoot(anode_v):
        sol = solve_ivp(rhs, (0.0, length_m), [0.0, anode_v, 0.0, 0.0], method="DOP853",
                        rtol=1e-12, atol=[1e-14, 1e-11, 1e-11, 1e-8],
                        events=(zero_potential, saturated))
        short = sol.t_events[0].size > 0 or (sol.t_events[1].size == 0 and sol.y[1, -1] <= 0.0)
        return short, sol

    low, high = 0.0, field_v_m * length_m  # Phi(0) = 0 falls short; EMF overshoots
    for _ in range(60):
        middle = 0.5 * (low + high)
        if shoot(middle)[0]:
            low = middle
        else:
            high = middle
    _, sol = shoot(low)
    s_b = sol.t[-1]
    current, _, charge, moment = sol.y[:, -1]
    charge += current * (length_m - s_b)
    moment += current * 0.5 * (length_m ** 2 - s_b ** 2)
    return low, current, s_b, charge / length_m, moment / length_m ** 2


@pytest.mark.parametrize("published_l", sorted(PUBLISHED_AVERAGE_CURRENT))
def test_mean_current_equals_the_published_normalised_solution(published_l):
    """Oracle: Sanmartin et al. (1993), i_av(l) to the 5 digits published (and 1 - 1/l at and
    beyond l = 4, their saturation length, exactly)."""
    field_v_m, density_m3 = 0.15, 1e11
    length_m = published_l * sanmartin_scale_m(field_v_m, density_m3)
    status, _, _, _, mean_a, _ = closed_form(field_v_m, density_m3, length_m)
    assert status == OmlStatus.OK
    i_av = mean_a / (field_v_m / RESISTANCE_OHM_M)
    tolerance = 1e-12 if published_l >= 4.0 else 5e-6
    assert i_av == pytest.approx(PUBLISHED_AVERAGE_CURRENT[published_l], abs=tolerance)


def test_saturation_length_is_sanmartins_four():
    """Oracle: Sanmartin et al. (1993): the segment saturates beyond l = 4 in their scale, whose
    L*_S is (4/3)^(2/3) times the module's (their i' = (3/4) sqrt(phi))."""
    assert SATURATION_LENGTH * (4.0 / 3.0) ** (2.0 / 3.0) == pytest.approx(4.0, rel=1e-14)


@pytest.mark.parametrize("field_v_m, density_m3", [
    (0.15, 1e11), (0.1, 1e10), (0.2, 3e11), (0.05, 4e11),  # l < l_c
    (0.0441, 8.86e11), (0.0154, 8.8e11), (0.2, 2e12),  # saturated (a spinning dumbbell's)
])
def test_solution_equals_scipy_integration(field_v_m, density_m3):
    """Oracle: scipy's DOP853 integration of MODEL.md's equations, its anode potential bisected
    to the solution (scipy_solution): Phi(0), I(L), s_B, the mean current and the first moment
    within 2e-7; s_B within 1 % on a saturated tether (the oracle's is where its last shot falls
    short, which approaches the tangency, where Phi and Phi' vanish together, slowly)."""
    status, anode_v, cathode_a, zero_m, mean_a, first_a = closed_form(field_v_m, density_m3)
    assert status == OmlStatus.OK
    ref_anode_v, ref_cathode_a, ref_zero_m, ref_mean_a, ref_first_a = scipy_solution(
        field_v_m, density_m3)
    assert anode_v == pytest.approx(ref_anode_v, rel=2e-7)
    assert cathode_a == pytest.approx(ref_cathode_a, rel=2e-7)
    assert mean_a == pytest.approx(ref_mean_a, rel=2e-7)
    assert first_a == pytest.approx(ref_first_a, rel=2e-7)
    assert zero_m == pytest.approx(ref_zero_m, rel=1e-2 if zero_m < LENGTH_M else 1e-12)


def test_unsaturated_solution_equals_a_fine_shooting():
    """Oracle: the shooting solver (core/oml.py) at 20480 steps, an independent discretisation,
    over 200 random unsaturated states (l from 0.01 to 0.99 l_c): Phi(0) within 1e-8, the mean
    current and the first moment within 1e-7, I(L) within 1e-6 (measured 9e-10, 1e-8, 1.5e-8
    and 3.5e-7: the shooting's own error, largest at the cathode near saturation, where
    sqrt(Phi) is singular)."""
    rng = np.random.default_rng(18)
    checked = 0
    for _ in range(200):
        field_v_m = rng.uniform(0.01, 0.3)
        density_m3 = 10.0 ** rng.uniform(9.0, 12.3)
        length_m = rng.uniform(1e3, 2e4)
        scale_m = field_v_m ** (1.0 / 3.0) / (density_m3 * K_PER_DENSITY
                                              * RESISTANCE_OHM_M) ** (2.0 / 3.0)
        if not 0.01 < length_m / scale_m < 0.99 * SATURATION_LENGTH:
            continue
        status, anode_v, cathode_a, zero_m, mean_a, first_a = closed_form(field_v_m, density_m3,
                                                                          length_m)
        arrays = (np.empty(1), np.empty(1), np.empty(2), np.empty(2))
        ref = solve_oml_profile(np.array([field_v_m]), np.array([length_m]),
                                np.array([density_m3]), DIAMETER_M, RESISTANCE_OHM_M,
                                ION_MASS_O_PLUS_KG, 0.0, 0.0, 20480, math.nan, *arrays)
        assert status == ref[0] == OmlStatus.OK
        for value, expected, rel in ((anode_v, ref[1], 1e-8), (cathode_a, ref[2], 1e-6),
                                     (mean_a, ref[4], 1e-7), (first_a, arrays[1][0], 1e-7)):
            assert value == pytest.approx(expected, rel=rel)
        assert zero_m == length_m
        checked += 1
    assert checked > 100


def test_no_current_where_the_field_does_not_drive_it():
    """Oracle: MODEL.md (the emitter cannot drive current): E_m <= 0 gives zeros, status OK;
    a non-finite input gives NON_FINITE."""
    assert closed_form(-0.1, 1e11) == (OmlStatus.OK, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert closed_form(0.0, 1e11)[4] == 0.0
    assert closed_form(math.nan, 1e11)[0] == OmlStatus.NON_FINITE


@pytest.mark.parametrize("scaled_length", [1e-9, 1e-6, 1e-4])
def test_short_tether_limit(scaled_length):
    """Oracle: the short-tether limit (ohmic drop negligible, Phi = E_m (L - s)):
    I = (2/3) I_sc (l^(3/2) - (l - xi)^(3/2)), so I_av = (2/5) l^(3/2) I_sc and the first moment
    (1/L) Int I s/L ds = (9/35) l^(3/2) I_sc, to O(l^(3/2)) relative."""
    field_v_m, density_m3 = 0.15, 1e11
    scale_m = field_v_m ** (1.0 / 3.0) / (density_m3 * K_PER_DENSITY
                                          * RESISTANCE_OHM_M) ** (2.0 / 3.0)
    status, _, _, _, mean_a, first_a = closed_form(field_v_m, density_m3,
                                                   scaled_length * scale_m)
    short_circuit_a = field_v_m / RESISTANCE_OHM_M
    assert status == OmlStatus.OK
    rel = 2.0 * scaled_length ** 1.5 + 1e-12
    assert mean_a == pytest.approx(0.4 * scaled_length ** 1.5 * short_circuit_a, rel=rel)
    assert first_a == pytest.approx(9.0 / 35.0 * scaled_length ** 1.5 * short_circuit_a,
                                    rel=rel)


def test_bounded_monotone_and_continuous_over_all_lengths():
    """Oracle: the OML properties (MODEL.md): 0 <= first moment <= I_av <= I(L) <= I_sc, I_av
    growing with the length, over l = 1e-9 ... 1e4 (4000 lengths); and no jump where the
    kernel changes its formula (l = 0.3, the series; l_c, the saturation): 1e-12."""
    field_v_m, density_m3 = 0.15, 1e11
    scale_m = field_v_m ** (1.0 / 3.0) / (density_m3 * K_PER_DENSITY
                                          * RESISTANCE_OHM_M) ** (2.0 / 3.0)
    short_circuit_a = field_v_m / RESISTANCE_OHM_M
    previous = 0.0
    for scaled in np.logspace(-9.0, 4.0, 4000):
        status, _, cathode_a, _, mean_a, first_a = closed_form(field_v_m, density_m3,
                                                               scaled * scale_m)
        assert status == OmlStatus.OK
        assert 0.0 <= first_a <= mean_a <= cathode_a <= short_circuit_a * (1.0 + 1e-15)
        assert mean_a >= previous
        previous = mean_a
    for edge in (0.3, SATURATION_LENGTH):
        below = closed_form(field_v_m, density_m3, edge * (1.0 - 1e-15) * scale_m)
        above = closed_form(field_v_m, density_m3, edge * (1.0 + 1e-15) * scale_m)
        for low, high in zip(below[1:], above[1:]):
            assert high == pytest.approx(low, rel=1e-12)
