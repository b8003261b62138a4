"""Tests of the OML bare-tether solver (core/oml.py) and of ``edt oml``; each names its oracle."""

import argparse
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from edt_sim_ros.cli import oml as oml_cli
from edt_sim_ros.core.errors import InputError, SimulationError
from bench.oml import solve_sequence
from edt_sim_ros.core.oml import (
    DEFAULT_STEPS, ELECTRON_MASS_KG, ELEMENTARY_CHARGE_C, ION_MASS_O_PLUS_KG, OmlStatus, _shoot,
    raise_for_status, solve_oml, solve_oml_profile, solve_straight_tether)

# Reference system of MODEL.md with a typical LEO motional field.
DIAMETER_M = 5e-4
SIGMA_S_M = 3.5e7
DENSITY_M3 = 1e11
FIELD_V_M = 0.15
LENGTH_M = 10_000.0
N_ELEM = 20

E_C = ELEMENTARY_CHARGE_C
M_E = ELECTRON_MASS_KG


def short_circuit_current_a(field_v_m=FIELD_V_M):
    """I_sc = sigma_c E_m A (Sanmartin et al. 1993, MODEL.md)."""
    return SIGMA_S_M * field_v_m * math.pi * DIAMETER_M**2 / 4.0


def characteristic_length_m(field_v_m=FIELD_V_M):
    """L* = [9 pi^2 m_e sigma_c^2 E_m R^2 / (128 e^3 N_e^2)]^(1/3) (Sanmartin et al. 1993)."""
    radius_m = DIAMETER_M / 2.0
    return (9.0 * math.pi**2 * M_E * SIGMA_S_M**2 * field_v_m * radius_m**2
            / (128.0 * E_C**3 * DENSITY_M3**2)) ** (1.0 / 3.0)


def kernel_solve(em_v_m, length_m, cathode_drop_v, emitter_impedance_ohm,
                 steps=DEFAULT_STEPS, guess_v=math.nan, ion_mass_kg=ION_MASS_O_PLUS_KG):
    """Call solve_oml on the reference tether; return (scalars tuple, element and node arrays)."""
    n = len(em_v_m)
    arrays = {"i_mean": np.empty(n), "i_first": np.empty(n), "i_node": np.empty(n + 1),
              "phi_node": np.empty(n + 1)}
    result = solve_oml(np.asarray(em_v_m, float), np.asarray(length_m, float), DIAMETER_M,
                       SIGMA_S_M, DENSITY_M3, ion_mass_kg, cathode_drop_v, emitter_impedance_ohm,
                       steps, guess_v, *arrays.values())
    return result, arrays


def scipy_oml(em_v_m, length_m, cathode_drop_v, emitter_impedance_ohm):
    """Independent oracle: solve_ivp (DOP853, rtol 1e-11) per element + brentq on Phi(0).

    Written from MODEL.md's equations only.  Returns Phi(0), I(L), s_B, the node currents and
    potentials, and the element moments (1/l) Int I ds, (1/l) Int I (s - s_e)/l ds.
    """
    k_e = DENSITY_M3 * E_C * DIAMETER_M * math.sqrt(2.0 * E_C / M_E)
    k_i = k_e * math.sqrt(M_E / ION_MASS_O_PLUS_KG)
    resistance_ohm_m = 1.0 / (SIGMA_S_M * math.pi * DIAMETER_M**2 / 4.0)

    def shoot(anode_v):
        current, phi, s_start, s_b = 0.0, anode_v, 0.0, None
        nodes, moments = [(current, phi)], []
        for field, length in zip(em_v_m, length_m):
            def rhs(x, y):
                rate = k_e * math.sqrt(y[1]) if y[1] > 0 else -k_i * math.sqrt(-y[1])
                return [rate, resistance_ohm_m * y[0] - field, y[0], y[0] * x / length]

            def crossing(x, y):
                return y[1]
            crossing.direction = -1
            sol = solve_ivp(rhs, (0.0, length), [current, phi, 0.0, 0.0], method="DOP853",
                            rtol=1e-11, atol=[1e-13, 1e-10, 1e-10, 1e-10], events=crossing)
            if s_b is None and sol.t_events[0].size:
                s_b = s_start + sol.t_events[0][0]
            current, phi = sol.y[0, -1], sol.y[1, -1]
            nodes.append((current, phi))
            moments.append((sol.y[2, -1] / length, sol.y[3, -1] / length))
            s_start += length
        return np.array(nodes), np.array(moments), s_b

    def residual(anode_v):
        nodes = shoot(anode_v)[0]
        return nodes[-1, 1] + cathode_drop_v + emitter_impedance_ohm * nodes[-1, 0]

    emf_v = float(np.sum(np.abs(em_v_m) * length_m))
    anode_v = brentq(residual, -2.0 * emf_v, 2.0 * emf_v, xtol=1e-10, rtol=1e-13)
    nodes, moments, s_b = shoot(anode_v)
    return anode_v, nodes[-1, 0], s_b, nodes, moments


# Sanmartin, Martinez-Sanchez and Ahedo (1993), ideal emitter, uniform E_m: i_av(l); l = 4 and
# l > 4 from i_av = 1 - 1/l (MODEL.md).
PUBLISHED_AVERAGE_CURRENT = {0.5: 0.09927, 1.0: 0.24907, 2.0: 0.51237, 3.0: 0.66680,
                             4.0: 0.75, 8.0: 0.875}


@pytest.mark.parametrize("ion_mass_kg", [ION_MASS_O_PLUS_KG, math.inf], ids=["O+", "no_ions"])
@pytest.mark.parametrize("l_norm", sorted(PUBLISHED_AVERAGE_CURRENT))
def test_normalised_average_current(l_norm, ion_mass_kg):
    """Oracle: Sanmartin et al. (1993) i_av = I_av/I_sc at l = L/L*, ideal emitter, uniform E_m.

    The published values hold both with ion collection (O+, mu_i = sqrt(m_e/m_i)) and without
    it: with V_CC = Z_T = 0 the potential is convex while positive and ends at Phi(L) = 0, so
    Phi >= 0 on the whole tether and no ion is collected (checked for l < 4; for l >= 4 the
    exact solution has Phi = 0 from about 4 L* on, and the solver's branch dips below it by
    <= 7e-5 E_m L, see solve_oml).  The brief allows 0.5 %; measured errors are <= 8e-5 (the
    largest at l = 8 with O+), and the published values carry 5 digits, so 3e-4 it is.
    """
    length_m = l_norm * characteristic_length_m()
    solution = solve_straight_tether(length_m, DIAMETER_M, FIELD_V_M, DENSITY_M3,
                                     conductivity_s_m=SIGMA_S_M, ion_mass_kg=ion_mass_kg)
    i_av = solution.current_mean_a / short_circuit_current_a()
    assert i_av == pytest.approx(PUBLISHED_AVERAGE_CURRENT[l_norm], rel=3e-4)
    if l_norm < 4.0:
        assert solution.node_potential_v.min() > -1e-9 * FIELD_V_M * length_m


def test_infinite_conductivity_closed_form():
    """Oracle: sigma_c -> inf gives Phi = E_m (L - s), I(s) = k sqrt(E_m) (2/3)(L^1.5 - (L-s)^1.5).

    k = e N_e d sqrt(2 e/m_e) (MODEL.md).  Checks I(L), Phi(0) = E_m L and the element moments
    against scipy.integrate.quad of the closed-form I(s).  Measured errors: I(L) 2.1e-5 (RK4
    at the sqrt singularity Phi(L) = 0, converging as h^1.5), mean current 2e-8, moments 5e-7.
    """
    from scipy.integrate import quad

    k = E_C * DENSITY_M3 * DIAMETER_M * math.sqrt(2.0 * E_C * FIELD_V_M / M_E)

    def current_a(s):
        return k * (2.0 / 3.0) * (LENGTH_M**1.5 - (LENGTH_M - s) ** 1.5)

    huge_sigma = 1e20
    arrays = [np.empty(N_ELEM), np.empty(N_ELEM), np.empty(N_ELEM + 1), np.empty(N_ELEM + 1)]
    status, anode_v, cathode_a, _, mean_a = solve_oml(
        np.full(N_ELEM, FIELD_V_M), np.full(N_ELEM, LENGTH_M / N_ELEM), DIAMETER_M, huge_sigma,
        DENSITY_M3, ION_MASS_O_PLUS_KG, 0.0, 0.0, DEFAULT_STEPS, math.nan, *arrays)
    i_mean, i_first = arrays[0], arrays[1]
    assert status == OmlStatus.OK
    assert cathode_a == pytest.approx(current_a(LENGTH_M), rel=1e-4)
    assert mean_a == pytest.approx(0.4 * k * math.sqrt(LENGTH_M) * LENGTH_M, rel=1e-6)
    assert anode_v == pytest.approx(FIELD_V_M * LENGTH_M, rel=1e-8)
    l_e = LENGTH_M / N_ELEM
    for e in range(N_ELEM):
        s_e = e * l_e
        mean_ref = quad(current_a, s_e, s_e + l_e)[0] / l_e
        first_ref = quad(lambda s: current_a(s) * (s - s_e) / l_e, s_e, s_e + l_e)[0] / l_e
        assert i_mean[e] == pytest.approx(mean_ref, rel=5e-6)
        assert i_first[e] == pytest.approx(first_ref, rel=5e-6)


@pytest.mark.parametrize("profile, cathode_drop_v, emitter_impedance_ohm, rel", [
    # uniform E_m, non-ideal emitter: measured error 1.6e-5
    (np.full(N_ELEM, FIELD_V_M), 50.0, 100.0, 2e-4),
    # E_m falling from 0.25 to -0.1 V/m towards the cathode: measured 1.8e-4
    (np.linspace(0.25, -0.1, N_ELEM), 10.0, 50.0, 1e-3),
    # E_m negative near the anode (sine from -0.6 to 2.6 rad): measured 2.1e-5
    (0.15 * np.sin(np.linspace(-0.6, 2.6, N_ELEM)), 20.0, 100.0, 2e-4),
], ids=["uniform", "falling_through_zero", "negative_at_anode"])
def test_against_scipy(profile, cathode_drop_v, emitter_impedance_ohm, rel):
    """Oracle: scipy solve_ivp + brentq shooting (scipy_oml) with ion collection (O+).

    Compares Phi(0), I(L), the mean current, s_B, the node currents and potentials, and the
    element moments the Lorentz-force assembly uses.
    """
    lengths = np.full(N_ELEM, LENGTH_M / N_ELEM)
    (status, anode_v, cathode_a, zero_m, mean_a), arrays = kernel_solve(
        profile, lengths, cathode_drop_v, emitter_impedance_ohm)
    ref_anode_v, ref_cathode_a, ref_zero_m, ref_nodes, ref_moments = scipy_oml(
        profile, lengths, cathode_drop_v, emitter_impedance_ohm)
    assert status == OmlStatus.OK
    assert anode_v == pytest.approx(ref_anode_v, rel=rel)
    assert cathode_a == pytest.approx(ref_cathode_a, rel=rel)
    assert mean_a == pytest.approx(np.sum(ref_moments[:, 0] * lengths) / LENGTH_M, rel=rel)
    assert zero_m == pytest.approx(ref_zero_m, abs=1.0)
    current_scale = np.abs(ref_nodes[:, 0]).max()
    np.testing.assert_allclose(arrays["i_node"], ref_nodes[:, 0], rtol=0, atol=rel * current_scale)
    np.testing.assert_allclose(arrays["phi_node"], ref_nodes[:, 1], rtol=0,
                               atol=rel * np.abs(ref_nodes[:, 1]).max())
    np.testing.assert_allclose(arrays["i_mean"], ref_moments[:, 0], rtol=0, atol=rel * current_scale)
    np.testing.assert_allclose(arrays["i_first"], ref_moments[:, 1], rtol=0,
                               atol=rel * current_scale)


def test_resolution_converges():
    """Oracle: self-convergence.  Doubling the RK4 steps from DEFAULT_STEPS changes the results
    by less than the bounds below (measured: mean 1.7e-6, I(L) 1.3e-5, Phi(0) 2.5e-6; at 20
    steps the same change is 5e-5, 3e-4, 7e-5)."""
    lengths = np.full(N_ELEM, LENGTH_M / N_ELEM)
    field = np.full(N_ELEM, FIELD_V_M)
    coarse = np.array(kernel_solve(field, lengths, 50.0, 100.0, DEFAULT_STEPS)[0][1:])
    fine = np.array(kernel_solve(field, lengths, 50.0, 100.0, 2 * DEFAULT_STEPS)[0][1:])
    change = np.abs(coarse / fine - 1.0)  # anode potential, I(L), s_B, mean current
    assert change[3] < 1e-5
    assert change[1] < 1e-4
    assert change[0] < 2e-5


@pytest.mark.parametrize("profile, cathode_drop_v", [
    (np.zeros(N_ELEM), 0.0),
    (np.full(N_ELEM, -FIELD_V_M), 0.0),
    (np.linspace(-0.2, 0.0, N_ELEM), 0.0),
    (np.full(N_ELEM, FIELD_V_M), 2.0 * FIELD_V_M * LENGTH_M),  # V_CC above the whole EMF
], ids=["zero", "negative", "non_positive", "cathode_drop_above_emf"])
def test_no_current_when_the_emitter_cannot_drive_it(profile, cathode_drop_v):
    """Oracle: MODEL.md, "When E_m <= 0 along the tether the emitter cannot drive current:
    I = 0, no error"; the same when the solution would need I(L) <= 0 (an emitter absorbing
    electrons)."""
    (status, anode_v, cathode_a, zero_m, mean_a), arrays = kernel_solve(
        profile, np.full(N_ELEM, LENGTH_M / N_ELEM), cathode_drop_v, 0.0)
    assert status == OmlStatus.OK
    assert (anode_v, cathode_a, zero_m, mean_a) == (0.0, 0.0, 0.0, 0.0)
    for values in arrays.values():
        assert not values.any()


@pytest.mark.parametrize("guess_factor", [1.0 + 1e-6, 1.06, 0.5, -10.0, 100.0])
def test_warm_start_gives_the_cold_solution(guess_factor):
    """Oracle: the cold-start solution; a warm start (good, stale or absurd guess) must reach
    the same root within the solver tolerance (1e-9 of the EMF on Phi(0))."""
    lengths = np.full(N_ELEM, LENGTH_M / N_ELEM)
    field = np.full(N_ELEM, FIELD_V_M)
    cold, cold_arrays = kernel_solve(field, lengths, 50.0, 100.0)
    warm, warm_arrays = kernel_solve(field, lengths, 50.0, 100.0, guess_v=guess_factor * cold[1])
    assert warm[0] == OmlStatus.OK
    np.testing.assert_allclose(warm[1:], cold[1:], rtol=1e-7)
    np.testing.assert_allclose(warm_arrays["i_node"], cold_arrays["i_node"], rtol=1e-7)


@pytest.mark.parametrize("density_m3, cathode_drop_v, emitter_impedance_ohm", [
    (DENSITY_M3, 50.0, 100.0),  # smooth F, dF/dPhi(0) of order 1
    (20.0 * DENSITY_M3, 0.0, 0.0),  # ideal emitter, l = L/L* ~ 18: F jumps at the root
], ids=["smooth", "jump"])
@pytest.mark.parametrize("slope", [math.nan, 0.0, 1.0, 12.0, 1e9])
@pytest.mark.parametrize("error_v", [math.nan, 0.0, 1e-6, 1e3])
@pytest.mark.parametrize("guess_factor", [1.0 + 1e-6, 1.06, 0.5])
def test_warm_start_slope_memory_gives_the_cold_solution(density_m3, cathode_drop_v,
                                                          emitter_impedance_ohm, slope,
                                                          error_v, guess_factor):
    """Oracle: the cold-start solution without the memory; whatever slope and guess error the
    memory holds (none, below the bound dF/dPhi(0) >= 1, right, far too large; no error,
    zero, tiny, huge), the warm solve must reach the same root within the solver tolerance,
    and leave a positive finite slope and this guess's error.

    Where F jumps at the root, the ends of the final bracket differ by an ion-collecting
    tail (solve_oml's Notes: the mean current low by up to 7e-4 at l = 16), so which end a
    solve keeps moves the currents by up to that much and s_B by tens of metres, with or
    without the memory: there Phi(0) is compared at the solver's tolerance and the currents
    at 1e-3, s_B not at all."""
    lengths = np.full(N_ELEM, LENGTH_M / N_ELEM)
    field = np.full(N_ELEM, FIELD_V_M)
    density = np.full(N_ELEM, density_m3)
    resistance = 4.0 / (SIGMA_S_M * math.pi * DIAMETER_M ** 2)

    def solve(guess_v, memory=None):
        arrays = [np.empty(N_ELEM), np.empty(N_ELEM), np.empty(N_ELEM + 1), np.empty(N_ELEM + 1)]
        result = solve_oml_profile(field, lengths, density, DIAMETER_M, resistance,
                                   ION_MASS_O_PLUS_KG, cathode_drop_v, emitter_impedance_ohm,
                                   DEFAULT_STEPS, guess_v, *arrays, memory)
        return result, arrays[2]

    cold, cold_nodes = solve(math.nan)
    memory = np.array([slope, error_v])
    warm, warm_nodes = solve(guess_factor * cold[1], memory)
    assert warm[0] == OmlStatus.OK
    emf_v = FIELD_V_M * LENGTH_M
    assert warm[1] == pytest.approx(cold[1], abs=2e-9 * emf_v)
    rtol = 1e-7 if emitter_impedance_ohm else 1e-3
    np.testing.assert_allclose([warm[2], warm[4]], [cold[2], cold[4]], rtol=rtol)
    np.testing.assert_allclose(warm_nodes, cold_nodes, rtol=rtol)
    if emitter_impedance_ohm:
        assert warm[3] == pytest.approx(cold[3], rel=1e-7)
    assert 0.0 < memory[0] < math.inf
    assert memory[1] == abs(warm[1] - guess_factor * cold[1])


def test_saturated_tether_reaches_the_short_circuit_current():
    """Oracle: Sanmartin et al. (1993): for l > 4 and an ideal emitter the current saturates at
    I_sc from about 4 L* on (Phi ~ 0 there), so I(L) = I_sc."""
    solution = solve_straight_tether(8.0 * characteristic_length_m(), DIAMETER_M, FIELD_V_M,
                                     DENSITY_M3, conductivity_s_m=SIGMA_S_M)
    assert solution.current_cathode_a == pytest.approx(short_circuit_current_a(), rel=1e-3)
    assert solution.node_current_a.max() <= short_circuit_current_a() * (1.0 + 1e-3)


def test_non_finite_input_is_a_status_and_a_simulation_error():
    """Oracle: the contract: a NaN field returns NON_FINITE (no hang, no exception in the kernel)
    and raise_for_status turns it into a SimulationError naming the status and the place."""
    field = np.full(N_ELEM, FIELD_V_M)
    field[3] = math.nan
    (status, *_), _ = kernel_solve(field, np.full(N_ELEM, LENGTH_M / N_ELEM), 0.0, 0.0)
    assert status == OmlStatus.NON_FINITE
    with pytest.raises(SimulationError, match=r"t = 1\.5 s.*NON_FINITE"):
        raise_for_status(status, "t = 1.5 s")
    for failure in (OmlStatus.NO_BRACKET, OmlStatus.NOT_CONVERGED):
        with pytest.raises(SimulationError, match=failure.name):
            raise_for_status(failure, "here")
    raise_for_status(OmlStatus.OK, "here")


@pytest.mark.parametrize("name, value", [
    ("length_m", 0.0), ("diameter_m", -1e-3), ("electron_density_m3", math.nan),
    ("conductivity_s_m", math.inf), ("cathode_drop_v", -1.0), ("emitter_impedance_ohm", -5.0),
    ("emf_v_m", math.inf), ("ion_mass_kg", 0.0), ("n_elem", 0), ("steps", 2.5),
])
def test_straight_tether_rejects_bad_input(name, value):
    """Oracle: the API contract: InputError naming the argument."""
    arguments = {"length_m": LENGTH_M, "diameter_m": DIAMETER_M, "emf_v_m": FIELD_V_M,
                 "electron_density_m3": DENSITY_M3, name: value}
    with pytest.raises(InputError, match=name):
        solve_straight_tether(**arguments)


def cli_args(*argv):
    parser = argparse.ArgumentParser()
    oml_cli.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_cli_json_matches_the_normalised_solution(capsys):
    """Oracle: Sanmartin et al. (1993) i_av(l = 2) = 0.51237 through ``edt oml --json``."""
    length_m = 2.0 * characteristic_length_m()
    args = cli_args("--length-m", repr(length_m), "--diameter-m", repr(DIAMETER_M),
                    "--emf-v-m", repr(FIELD_V_M), "--electron-density-m3", repr(DENSITY_M3),
                    "--json")
    assert oml_cli.run(args) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1
    summary = json.loads(lines[0])
    assert set(summary) == {"current_mean_a", "current_cathode_a", "anode_potential_v",
                            "zero_potential_m"}
    assert summary["current_mean_a"] / short_circuit_current_a() == pytest.approx(0.51237,
                                                                                  rel=3e-4)
    assert summary["zero_potential_m"] == pytest.approx(length_m, rel=1e-6)


@pytest.mark.parametrize("option, value", [
    ("--length-m", "-10"), ("--diameter-m", "0"), ("--electron-density-m3", "-1e11"),
    ("--conductivity-s-m", "0"), ("--cathode-drop-v", "-1"), ("--emitter-impedance-ohm", "-1"),
])
def test_cli_rejects_non_positive_values(option, value):
    """Oracle: the CLI contract: InputError naming the option."""
    argv = {"--length-m": "1e4", "--diameter-m": "5e-4", "--emf-v-m": "0.15",
            "--electron-density-m3": "1e11", option: value}
    args = cli_args(*[f"{key}={item}" for key, item in argv.items()])
    with pytest.raises(InputError, match=option):
        oml_cli.run(args)


def brentq_anode_potential(field, lengths, density, resistance, ion_mass_kg, cathode_drop_v,
                           emitter_impedance_ohm, steps):
    """Oracle: scipy's brentq, tightly, on the residual of the kernel's own shot (_shoot)."""
    arrays = [np.empty(field.size), np.empty(field.size), np.empty(field.size + 1),
              np.empty(field.size + 1)]
    ion_ratio = math.sqrt(M_E / ion_mass_kg)
    total_m = 0.0
    for length_m in lengths:  # summed in the kernel's order: ceil(steps l_e / L) must agree
        total_m += length_m

    def residual(phi_a):
        cur, phi, _ = _shoot(phi_a, field, lengths, steps / total_m, density, DIAMETER_M,
                             ion_ratio, resistance, *arrays)
        return phi + cathode_drop_v + emitter_impedance_ohm * cur

    emf_v = np.sum(np.maximum(field, 0.0) * lengths)
    low, high = -2.0 * emf_v - cathode_drop_v, 2.0 * emf_v
    return brentq(residual, low, high, xtol=1e-14 * emf_v, rtol=1e-15, maxiter=500), emf_v


def test_secant_solve_equals_brentq_at_random_states():
    """Oracle: scipy.optimize.brentq over the same shot, converged to 1e-14 EMF+.  At 200
    random states (E_m profiles, N_e 1e9-2e12 m^-3 log-uniform, 1-20 km, 1-20 elements, the
    emitter ideal or not, ions on or off), the dense and the ideal emitter with l = L/L* > 4
    among them (F jumps at the root), solved cold and warm (a guess off by up to 1e-2 of
    the root, with a slope memory right or wrong): Phi(0) within the solver's tolerance
    1e-9 EMF+ of brentq's root (2e-9: the tolerance of either end of the final bracket)."""
    rng = np.random.default_rng(20261218)
    resistance = 4.0 / (SIGMA_S_M * math.pi * DIAMETER_M ** 2)
    checked = 0
    for _ in range(200):
        n_elem = int(rng.integers(1, 21))
        lengths = np.full(n_elem, rng.uniform(1e3, 2e4) / n_elem)
        field = rng.uniform(0.05, 0.25) + rng.uniform(-0.05, 0.05) * np.linspace(-1, 1, n_elem)
        density = 10.0 ** rng.uniform(9.0, math.log10(2e12)) * rng.uniform(0.8, 1.2, n_elem)
        ideal = rng.random() < 0.5
        cathode_drop_v, impedance = ((0.0, 0.0) if ideal
                                     else (rng.uniform(0.0, 50.0), rng.uniform(0.0, 200.0)))
        ion_mass = ION_MASS_O_PLUS_KG if rng.random() < 0.7 else math.inf
        root, emf_v = brentq_anode_potential(field, lengths, density, resistance, ion_mass,
                                             cathode_drop_v, impedance, 40)
        for guess, slope, error in (
                (math.nan, math.nan, math.nan),
                (root * (1.0 + rng.uniform(-1e-2, 1e-2)), math.nan, math.nan),
                (root * (1.0 + rng.uniform(-1e-5, 1e-5)), 10.0 ** rng.uniform(0, 5),
                 10.0 ** rng.uniform(-9, -2) * emf_v)):
            arrays = [np.empty(n_elem), np.empty(n_elem), np.empty(n_elem + 1),
                      np.empty(n_elem + 1)]
            status, anode_v, cathode_a, _, _ = solve_oml_profile(
                field, lengths, density, DIAMETER_M, resistance, ion_mass, cathode_drop_v,
                impedance, 40, guess, *arrays, np.array([slope, error]))
            assert status == OmlStatus.OK
            if cathode_a > 0.0:
                assert abs(anode_v - root) <= 2e-9 * emf_v, (anode_v, root, emf_v)
                checked += 1
    assert checked > 500


@pytest.mark.parametrize("n_elem, density_m3, most_shots", [
    (1, 3e11, 2.0), (20, 3e11, 2.0), (1, 1e12, 4.8), (20, 1e12, 4.25),
], ids=["dumbbell", "ancf", "dumbbell_dense", "ancf_dense"])
def test_shots_per_solve_along_a_smooth_sequence(n_elem, density_m3, most_shots):
    """Oracle: a count (deterministic).  Warm-started as the simulator does
    (electrodynamics._anode_guess, _remember_anode, the solve's memory), the solves of
    bench/oml.py's smoothly varying sequence on the deorbit's Case 1 tether (10 km, d = 1 mm,
    ideal emitter, 40 steps; every solve must succeed) take at most ``most_shots`` shots on
    average.  Measured 2026-12-18: 1.76 and 1.70 (the target is 3), and where the plasma is
    denser and F jumps at the root (l > 4) 4.54 and 4.06; with the linear guess and the
    bracketing steps that came before, 2.47, 2.42, 5.92 and 5.58."""
    shots, solves = solve_sequence(n_elem, density_m3)
    assert shots / solves <= most_shots
