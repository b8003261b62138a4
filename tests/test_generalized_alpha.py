"""Generalized-alpha for the ANCF tether (issue 9): the scheme, its tangent, its accuracy.

Oracles: Chung & Hulbert's defining property (spectral radius rho_inf at infinite frequency,
the trapezoidal rule at rho_inf = 1); finite differences of the force kernel (itself tested
against the energy, tests/test_conservation.py) for the analytic tangent; numpy's dense solve
for the block-tridiagonal one; the order (error / 4 when h halves) against a fine RK4
solution; energy conservation with alpha = 0; the analytic small-libration periods; and RK4 at
its automatic step (the paper's integrator, tested on its own) for the issue's accuracy
targets.
"""

import math
import re

import numpy as np
import pytest
import scipy.linalg

from conftest import MECHANICS, crossing_times, simulate
from edt_sim_ros.core.block_tridiagonal import factor, solve
from edt_sim_ros.core.errors import InputError, SimulationError
from edt_sim_ros.core.generalized_alpha import amplification, parameters
from edt_sim_ros.core.mechanics import ancf_forces
from edt_sim_ros.core.scenario import INTEGRATOR_METHODS
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.core.stepping import METHODS
from edt_sim_ros.core.tangent import newton_matrix
from edt_sim_ros.scenarios import load

GA = ["integrator.method=generalized_alpha"]
TILT_5_DEG = [f"initial.in_plane_offset_rad={math.radians(5.0)!r}"]


def spectral_radius(omega_h, rho_inf):
    return np.max(np.abs(np.linalg.eigvals(amplification(omega_h, rho_inf))))


def test_the_method_names_are_the_kernels():
    assert tuple(METHODS) == INTEGRATOR_METHODS


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 0.8, 1.0])
def test_parameters_give_chung_hulberts_spectral_radius(rho_inf):
    """Chung & Hulbert (1993): the amplitude factor per step tends to rho_inf as omega h grows
    (for rho_inf = 0 a double root at 0, approached slowly), is close to 1 for well-resolved
    modes, and never exceeds 1 (unconditional stability)."""
    assert spectral_radius(1e8, rho_inf) == pytest.approx(rho_inf, abs=1e-4)
    assert spectral_radius(1e-2, rho_inf) == pytest.approx(1.0, abs=1e-6)
    for omega_h in np.logspace(-2, 4, 25):
        assert spectral_radius(omega_h, rho_inf) <= 1.0 + 1e-12


def test_rho_inf_one_is_the_trapezoidal_rule():
    """The trapezoidal rule (average acceleration, Newmark gamma = 1/2, beta = 1/4) maps an
    undamped oscillator's phase by 2 atan(omega h / 2) per step with modulus 1."""
    alpha_m, alpha_f, gamma, beta = parameters(1.0)
    assert (alpha_m, alpha_f, gamma, beta) == (0.5, 0.5, 0.5, 0.25)
    omega_h = 0.7
    eigen = np.linalg.eigvals(amplification(omega_h, 1.0))
    principal = eigen[np.argmax(eigen.imag)]  # the oscillation's root (the others are real)
    assert abs(principal) == pytest.approx(1.0, abs=1e-12)
    assert abs(np.angle(principal)) == pytest.approx(2 * math.atan(omega_h / 2), rel=1e-12)


def _dense(diag, lower, upper):
    n = diag.shape[0]
    dense = np.zeros((3 * n, 3 * n))
    for k in range(n):
        dense[3 * k:3 * k + 3, 3 * k:3 * k + 3] = diag[k]
        if k > 0:
            dense[3 * k:3 * k + 3, 3 * k - 3:3 * k] = lower[k]
        if k < n - 1:
            dense[3 * k:3 * k + 3, 3 * k + 3:3 * k + 6] = upper[k]
    return dense


def test_block_tridiagonal_solve_matches_numpy():
    rng = np.random.default_rng(4)
    n = 7
    diag = rng.normal(size=(n, 3, 3)) + 8 * np.eye(3)
    lower = rng.normal(size=(n, 3, 3))
    upper = rng.normal(size=(n, 3, 3))
    rhs = rng.normal(size=(n, 3))
    expected = np.linalg.solve(_dense(diag, lower, upper), rhs.ravel()).reshape(n, 3)
    inv_pivot, multiplier, out = np.zeros_like(diag), np.zeros_like(diag), np.zeros_like(rhs)
    assert factor(diag, lower, upper, inv_pivot, multiplier)
    solve(inv_pivot, multiplier, upper, rhs, out)
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12)
    solve(inv_pivot, multiplier, upper, rhs, rhs)  # in place
    np.testing.assert_allclose(rhs, expected, rtol=1e-12, atol=1e-12)


def _tangent_state(slack_element):
    """A strained, moving, off-axis tether of 5 elements; optionally one element compressed."""
    sim = Simulation(load("reference", MECHANICS + ["tether.elements=5", "tether.gauss_points=3",
                                                    "initial.in_plane_offset_rad=0.3"]))
    rng = np.random.default_rng(2)
    pos = sim.pos_eci_m + rng.normal(scale=0.5, size=sim.pos_eci_m.shape)
    vel = sim.vel_eci_m_s + rng.normal(scale=0.01, size=sim.vel_eci_m_s.shape)
    if slack_element is not None:  # move node e + 1 toward node e by 1 m: eps ~ -2e-3
        e = slack_element
        pos[e + 1] -= (pos[e + 1] - pos[e]) / np.linalg.norm(pos[e + 1] - pos[e])
    return sim.mechanics, pos, vel


@pytest.mark.parametrize("slack_element", [None, 2])
def test_newton_matrix_is_the_finite_difference_tangent_of_the_forces(slack_element):
    """S = M + c_v C + c_q K with K = -dF/dq, C = -dF/dv, against central differences of
    ancf_forces (Hooke, Kelvin-Voigt, distributed and point-mass gravity; with a compressed
    element under the slack clip, whose stiffness and damping must drop out)."""
    mech, pos, vel = _tangent_state(slack_element)
    n = pos.shape[0]
    blocks = [np.zeros((n, 3, 3)) for _ in range(3)]
    zeros = np.zeros_like(pos)

    def assembled(c_v, c_q):
        newton_matrix(mech, pos, vel, c_v, c_q, *blocks)
        return _dense(*blocks)

    mass = assembled(0.0, 0.0)
    stiffness = assembled(0.0, 1.0) - mass
    damping = assembled(1.0, 0.0) - mass

    def jacobian(of_velocity, step):
        jac = np.zeros((3 * n, 3 * n))
        for k in range(n):
            for j in range(3):
                plus, minus = [(pos.copy(), vel.copy()) for _ in range(2)]
                target = 1 if of_velocity else 0
                plus[target][k, j] += step
                minus[target][k, j] -= step
                f_plus, f_minus = np.zeros_like(pos), np.zeros_like(pos)
                ancf_forces(mech, *plus, zeros, f_plus)
                ancf_forces(mech, *minus, zeros, f_minus)
                delta = plus[target][k, j] - minus[target][k, j]
                jac[:, 3 * k + j] = -(f_plus - f_minus).ravel() / delta
        return jac

    fd_stiffness = jacobian(False, 1e-3)
    fd_damping = jacobian(True, 1e-3)
    assert np.max(np.abs(stiffness)) > 10.0  # E A / l_e ~ 13 N/m: the axial part is there
    np.testing.assert_allclose(stiffness, fd_stiffness, atol=2e-6 * np.max(np.abs(stiffness)))
    np.testing.assert_allclose(damping, fd_damping, atol=1e-6 * np.max(np.abs(damping)))
    np.testing.assert_allclose(assembled(0.3, 0.7), mass + 0.3 * damping + 0.7 * stiffness,
                               rtol=1e-12, atol=1e-9)
    if slack_element is not None:  # the slack element's axial blocks are absent
        e = slack_element
        coupling = stiffness[3 * e:3 * e + 3, 3 * e + 3:3 * e + 6]
        assert np.max(np.abs(coupling)) < 1e-3  # gravity gradient only (~1e-6 N/m)
        assert np.max(np.abs(damping[3 * e:3 * e + 3, 3 * e + 3:3 * e + 6])) == 0.0


def _final_state(overrides, step, duration):
    sim = Simulation(load("reference", overrides + [f"integrator.step_s={step}"]))
    sim.advance(duration)
    return np.concatenate([(sim.pos_eci_m - sim.pos_eci_m[0]).ravel(),
                           (sim.vel_eci_m_s - sim.vel_eci_m_s[0]).ravel()])


def test_generalized_alpha_is_second_order():
    """The error against a fine RK4 solution falls about four-fold when h halves."""
    overrides = MECHANICS + ["tether.elements=4", "tether.slack=false",
                             "initial.in_plane_offset_rad=0.2"]
    reference = _final_state(overrides + ["integrator.method=rk4"], 0.01, 1000.0)
    coarse = np.linalg.norm(_final_state(overrides + GA, 4.0, 1000.0) - reference)
    fine = np.linalg.norm(_final_state(overrides + GA, 2.0, 1000.0) - reference)
    assert coarse / fine == pytest.approx(4.0, rel=0.15)


@pytest.mark.parametrize("rho_inf, low, high", [(0.0, -5e-8, -5e-9), (0.8, -1e-10, -8e-12),
                                                 (1.0, -1e-13, 1e-13)])
def test_energy_drift_without_damping_over_one_orbit(rho_inf, low, high):
    """Conservation law: alpha = 0, no Lorentz force.  The issue's bound is 1e-6.  The scheme's
    own dissipation, O((omega h)^3) per period at the orbit's and the libration's frequencies,
    only removes energy, and less as rho_inf grows: measured (2026-12-18) -1.76e-8 at the
    default rho_inf = 0, -2.42e-11 at 0.8 and -1.0e-15 at rho_inf = 1 (the trapezoidal rule).
    The bounds are about three times these on either side, so a stepper that ignores rho_inf
    (dissipating as the trapezoidal rule does) fails the lower ones."""
    sim = Simulation(load("reference", MECHANICS + GA + [
        "tether.damping_s=0", f"integrator.spectral_radius={rho_inf}",
        "initial.in_plane_offset_rad=0.05", "initial.out_of_plane_offset_rad=0.02"]))
    energy0 = sim.energy_j()
    sim.advance(sim.orbital_period_s)
    assert low < (sim.energy_j() - energy0) / abs(energy0) < high


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 1.0])
def test_an_unresolved_axial_mode_is_damped_as_chung_hulbert_amplify_it(rho_inf):
    """Oracle: the amplification of Chung & Hulbert's scheme (:func:`amplification`, tested
    above against their spectral radius and the trapezoidal rule) for the mode's omega h.

    One element, undamped and without the slack clip, so stiff (E = 1e15 Pa) that its axial mode
    has omega h ~ 20 at the automatic 1 s step: the two end masses and the consistent element
    mass on a spring of E A / L, omega from scipy's generalized eigenproblem.  The sub-satellite
    is pulled 1 mm along the line; the stretch, minus that of the same run unpulled (the
    gravity-gradient stretch and the orbit cancel), is the mode's displacement, and each step
    must map (q, h v, h^2 a, h^2 abar) by the amplification matrix (the scheme starts with
    abar = a: the pull leaves the velocity zero)."""
    youngs_pa, pull_m, steps = 1e15, 1e-3, 12
    scenario = load("reference", MECHANICS + GA + [
        "tether.elements=1", "tether.damping_s=0", "tether.slack=false",
        f"tether.youngs_modulus_pa={youngs_pa!r}", f"integrator.spectral_radius={rho_inf}",
        "integrator.newton_tolerance_m=1e-8"])

    def stretches(pull):
        sim = Simulation(scenario)
        line = sim.pos_eci_m[-1] - sim.pos_eci_m[0]
        sim.pos_eci_m[-1] += pull * line / np.linalg.norm(line)
        lengths = []
        for _ in range(steps):
            lengths.append(np.linalg.norm(sim.pos_eci_m[-1] - sim.pos_eci_m[0]))
            sim.advance(sim.max_step_s)
        return np.array(lengths), sim.max_step_s

    pulled, step = stretches(pull_m)
    measured = pulled - stretches(0.0)[0]
    tether = scenario.tether
    area = math.pi * tether.diameter_m ** 2 / 4
    element_kg = tether.density_kg_m3 * area * tether.length_m
    mass = np.array([[scenario.main.mass_kg + element_kg / 3, element_kg / 6],
                     [element_kg / 6, scenario.sub.mass_kg + element_kg / 3]])
    stiffness = youngs_pa * area / tether.length_m * np.array([[1.0, -1.0], [-1.0, 1.0]])
    omega = math.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)[1])
    assert omega * step > 10.0  # unresolved: the scheme's damping is rho_inf's
    matrix = amplification(omega * step, rho_inf)
    state = np.array([pull_m, 0.0, -(omega * step) ** 2 * pull_m, -(omega * step) ** 2 * pull_m])
    expected = []
    for _ in range(steps):
        expected.append(state[0])
        state = matrix @ state
    np.testing.assert_allclose(measured, expected, rtol=0, atol=1e-4 * pull_m)


@pytest.mark.parametrize("axis, offset_key, column, rate_factor", [
    ("in-plane", "in_plane_offset_rad", 2, math.sqrt(3)),
    ("out-of-plane", "out_of_plane_offset_rad", 3, 2.0)])
def test_small_libration_periods(axis, offset_key, column, rate_factor):
    """The linearised libration along the local vertical: sqrt(3) n in-plane, 2 n out of it."""
    sim, _, rows = simulate("reference", MECHANICS + GA + [
        f"initial.{offset_key}={math.radians(2.0)!r}"], duration_s=8000.0, sample_s=2.0)
    crossings = crossing_times(rows[:, 0], rows[:, column])
    assert len(crossings) >= 2
    period = np.mean(np.diff(crossings))
    assert period == pytest.approx(2 * math.pi / (rate_factor * sim.orbit_rate_rad_s), rel=0.01)


ELECTRO_5_DEG = TILT_5_DEG + ["electro.enabled=true"]


def _reference_orbit(overrides):
    """The reference system with 5 deg tilt and electrodynamics over one orbit, sampled every
    10 s: (summary, rows)."""
    period = Simulation(load("reference", ELECTRO_5_DEG)).orbital_period_s
    _, summary, rows = simulate("reference", ELECTRO_5_DEG + overrides, duration_s=period,
                                sample_s=10.0)
    return summary, rows


@pytest.fixture(scope="module")
def rk4_reference_orbit():
    """RK4 at its automatic step (the issue's oracle for generalized_alpha)."""
    return _reference_orbit([])


def test_reference_orbit_with_electrodynamics_follows_rk4(rk4_reference_orbit):
    """The issue's first accuracy target (0.5 % of the amplitude, 0.1 % of the current): 5 deg
    in-plane tilt, one orbit, Lorentz force on, the defaults (rho_inf, the step, where the
    force is evaluated).  Measured (2026-12-18) with the force at the predicted end of each
    step, the default: the in-plane libration sampled every 10 s within 0.0095 % of the
    amplitude of RK4's, the mean current within 3.3e-4 % of RK4's; the bounds are two to three times
    these (with the force at the step's start: 0.052 % and 4.0e-4 %)."""
    rk4, rk4_rows = rk4_reference_orbit
    ga, ga_rows = _reference_orbit(GA)
    assert rk4.integrator_method == "rk4" and ga.integrator_method == "generalized_alpha"
    amplitude = np.max(np.abs(rk4_rows[:, 2]))
    assert amplitude > math.radians(4.0)
    assert np.max(np.abs(ga_rows[:, 2] - rk4_rows[:, 2])) < 2e-4 * amplitude
    assert ga.current_mean_a == pytest.approx(rk4.current_mean_a, rel=1e-5)


@pytest.mark.parametrize("force_at, low, high", [("predicted_end", 3.0, 5.0),
                                                 ("step_start", 1.7, 2.4),
                                                 (None, 3.0, 5.0)])  # the default
def test_the_order_of_the_coupled_run_depends_on_where_the_lorentz_force_is_evaluated(
        rk4_reference_orbit, force_at, low, high):
    """Against RK4 (the oracle; its own error here is 6e-4 % of the amplitude, against RK4 at
    0.01 s), the libration error of the coupled run falls about four-fold when h halves from
    2 to 1 s with the force held over each step evaluated at the scheme's predicted end of
    the step (second order; measured 3.6), two-fold with it at the step's start (a lag of h:
    first order; measured 2.06).  rho_inf = 0.8 keeps the scheme's own damping of the
    libration (at rho_inf = 0: 0.003 % at 1 s) below the coupling error.  ``force_at`` None
    leaves the scenario's default, which must be the second-order one."""
    _, rk4_rows = rk4_reference_orbit
    amplitude = np.max(np.abs(rk4_rows[:, 2]))
    where = [] if force_at is None else [
        f"integrator.generalized_alpha_lorentz_force_at={force_at}"]
    errors = []
    for step in (2.0, 1.0):
        _, rows = _reference_orbit(GA + where + [
            f"integrator.step_s={step}", "integrator.spectral_radius=0.8"])
        errors.append(np.max(np.abs(rows[:, 2] - rk4_rows[:, 2])) / amplitude)
    assert low < errors[0] / errors[1] < high


def _amplitude_per_orbit(rows, period, orbits):
    t = rows[:, 0]
    return [np.max(rows[(t >= k * period) & (t <= (k + 1) * period), 1]) for k in range(orbits)]


@pytest.mark.slow
def test_case1_captured_at_the_main_satellite_librates_like_rk4_for_three_orbits():
    """The capture is an impulse at a step boundary (the scheme restarts there); the paper
    angle's largest value in each orbit within 0.03 % of RK4's (measured 2026-12-18 at the
    defaults: 8.8e-5 at most; with the Lorentz force at the step's start 6.5e-4)."""
    overrides = ["capture.node=main"]
    period = Simulation(load("case1", overrides)).orbital_period_s
    _, _, rk4_rows = simulate("case1", overrides, duration_s=3 * period, sample_s=5.0)
    _, _, ga_rows = simulate("case1", overrides + GA, duration_s=3 * period, sample_s=5.0)
    rk4 = _amplitude_per_orbit(rk4_rows, period, 3)
    assert min(rk4) > math.radians(1.0)
    np.testing.assert_allclose(_amplitude_per_orbit(ga_rows, period, 3), rk4, rtol=3e-4)


def test_a_tether_going_slack_converges_and_follows_rk4_as_the_step_falls():
    """The slack clip makes the force non-smooth: the sub-satellite pushed toward the main
    satellite at 0.3 m/s makes elements slack and snap taut again (as in
    tests/test_conservation.py).  Newton converges through it, the clip holds (tensions never
    negative) and the nodes approach RK4's as the step falls (measured at 100 s: 0.12 m at
    h = 0.25 s, 0.055 m at 0.1 s; 6.8 m at the automatic 1 s, README "when to prefer RK4")."""
    overrides = MECHANICS + ["tether.slack=true", "tether.elements=10"]

    def run(extra):
        sim = Simulation(load("reference", overrides + extra))
        line = sim.pos_eci_m[-1] - sim.pos_eci_m[0]
        sim.vel_eci_m_s[-1] -= 0.3 * line / np.linalg.norm(line)
        slack = 0
        for _ in range(100):
            sim.advance(1.0)
            tensions = sim.tensions_n()
            assert tensions.min() >= 0.0
            slack += bool((tensions == 0.0).any())
        return sim, slack

    rk4, _ = run([])
    errors = []
    for step in (0.25, 0.1):
        ga, slack_samples = run(GA + [f"integrator.step_s={step}"])
        assert slack_samples >= 10
        errors.append(np.max(np.linalg.norm(ga.pos_eci_m - rk4.pos_eci_m, axis=1)))
    assert errors[1] < 0.6 * errors[0]
    assert errors[1] < 0.1


def test_a_newton_failure_stops_the_run_with_the_time_and_the_reason():
    sim = Simulation(load("reference", MECHANICS + GA + [
        "integrator.max_newton_iterations=2", "integrator.newton_tolerance_m=1e-8"]))
    sim.advance(10.0)  # smooth: converges
    sim.vel_eci_m_s[-1] += 5.0  # a 5 m/s kick: the first iterations cannot reach 1e-8 m
    before = sim.pos_eci_m.copy()
    with pytest.raises(SimulationError, match=r"Newton iteration did not converge in the step "
                                              r"after t = 10 s, even in pieces of 1/64 of it: 2 "
                                              r"iterations, last position increment"):
        sim.advance(10.0)
    assert sim.time_s == 10.0
    np.testing.assert_array_equal(sim.pos_eci_m, before)


@pytest.mark.parametrize("method", ["rk4", "generalized_alpha"])
def test_a_strain_beyond_the_bound_stops_the_run_at_the_last_good_step(method):
    """Issue 10: a huge force (300 N on the sub-satellite, over 100 times the tension the
    tether carries; static strain 0.0117) stretches the tether past integrator.max_strain =
    0.01 within seconds; the run stops there, names the most strained element and its strain,
    and keeps the last state whose strain is within the bound."""
    sim = Simulation(load("reference", MECHANICS + [f"integrator.method={method}",
                                                    "integrator.max_strain=0.01"]))
    line = sim.pos_eci_m[-1] - sim.pos_eci_m[0]
    sim.nodal_force_eci_n[-1] = 300.0 * line / np.linalg.norm(line)
    with pytest.raises(SimulationError) as error:
        sim.advance(100.0)
    found = re.fullmatch(r"the strain of element (\d+) \(0 = at the main satellite\) reached "
                         r"([0-9.]+), beyond integrator\.max_strain = 0\.01, in the step after "
                         r"t = ([0-9.]+) s \(step \d+, dt = [0-9.e-]+ s\); the state is kept at "
                         r"t = ([0-9.]+) s", str(error.value))
    assert found, str(error.value)
    element, strain, after, kept = found.groups()
    assert float(strain) > 0.01 and int(element) in range(20)
    assert float(after) == float(kept) == pytest.approx(sim.time_s, rel=1e-5)
    assert 0.0 < sim.time_s < 100.0
    length = sim.scenario.tether.length_m / sim.scenario.tether.elements
    strains = 0.5 * (np.sum(np.diff(sim.pos_eci_m, axis=0) ** 2, axis=1) / length ** 2 - 1)
    assert 0.005 < strains.max() <= 0.01


def test_a_tether_stretched_by_hand_stops_at_the_first_step():
    sim = Simulation(load("reference", MECHANICS + GA))
    line = sim.pos_eci_m[-1] - sim.pos_eci_m[0]
    sim.pos_eci_m[-1] += 100.0 * line / np.linalg.norm(line)  # the last element 20 % long
    with pytest.raises(SimulationError, match=r"the strain of element \d+ .* reached 0\.[0-9]+, "
                                              r"beyond integrator\.max_strain = 0\.05, in the "
                                              r"step after t = 0 s"):
        sim.advance(1.0)
    assert sim.time_s == 0.0


def test_the_dumbbell_falls_back_to_rk4_and_generalized_alpha_ignores_rk4s_limit():
    _, dumbbell, _ = simulate("reference", MECHANICS + GA + ["model=dumbbell"], duration_s=10.0)
    assert dumbbell.integrator_method == "rk4"
    scenario = load("reference", GA + ["tether.elements=80", "integrator.step_s=2"])
    assert Simulation(scenario).max_step_s == 2.0
    assert Simulation(load("reference", GA)).max_step_s == 1.0  # the automatic step


@pytest.mark.parametrize("override, message", [
    ("integrator.method=rk2", "--set integrator.method=rk2: integrator.method = 'rk2': must be "
                              "one of rk4, generalized_alpha"),
    ("integrator.spectral_radius=1.5", "--set integrator.spectral_radius=1.5: integrator."
                                       "spectral_radius = 1.5: must be in [0, 1]"),
    ("integrator.newton_tolerance_m=1e-12", "--set integrator.newton_tolerance_m=1e-12: "
     "integrator.newton_tolerance_m = 1e-12: must be in [1e-08, 1]"),
    ("integrator.generalized_alpha_lorentz_force_at=middle",
     "--set integrator.generalized_alpha_lorentz_force_at=middle: integrator."
     "generalized_alpha_lorentz_force_at = 'middle': must be one of predicted_end, step_start"),
    ("integrator.max_newton_iterations=1", "--set integrator.max_newton_iterations=1: "
     "integrator.max_newton_iterations = 1: must be in [2, 1000]"),
    ("integrator.max_strain=0", "--set integrator.max_strain=0: integrator.max_strain = 0.0: "
                                "must be >= 1e-06 (inf turns the bound off)"),
    ("integrator.step_s=100", "--set integrator.step_s=100: integrator.step_s = 100 s exceeds "
     "0.01 of the orbital period (56.13 s) for generalized_alpha: the step must resolve the "
     "orbit"),
])
def test_bad_integrator_keys_are_one_line(override, message):
    with pytest.raises(InputError) as error:
        load("reference", GA + [override])
    assert str(error.value) == message
