"""Tests of core/electrodynamics.py (motional field, OML current, nodal Lorentz forces).

Each test names its oracle.  The independent references are numpy (np.cross), pyIGRF 0.3.3
(its geocentric synthesis routine ``igrf12syn`` with ``itype=2``, turned from ECEF to ECI by
scipy's Rotation, as in tests/test_igrf.py) and a continuous solution of the OML equations
with scipy (solve_ivp + brentq) on the straight tether, written from MODEL.md only.

States are built by hand: the main satellite (node 0) at (R_E + 450 km, 0, 0) in ECI, the
tether straight along the local vertical (or tilted), every point moving as a rigid rotation
v = omega x r at omega = sqrt(mu / r^3) of the main satellite about the orbit normal.
"""

import math
import os
import subprocess
import sys
from datetime import datetime, timezone

import numba
import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from oracles import pyigrf_b_eci
from edt_sim_ros.core.electrodynamics import (
    DEFAULT_OML_STEPS, _anode_guess, _remember_anode, applied_force, build_electrodynamics,
    lorentz_state, workspace)
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.frames import OMEGA_EARTH_RAD_S, gmst_rad
from edt_sim_ros.core.mechanics import ANCF, DUMBBELL
from edt_sim_ros.core.oml import (
    ELECTRON_MASS_KG, ELEMENTARY_CHARGE_C, ION_MASS_O_PLUS_KG, OmlStatus)

MU_M3_S2 = 6.673e-11 * 5.979e24  # the paper's G M (MODEL.md, Constants)
R_E_M = 6378137.0  # altitude datum (MODEL.md)
R_MAIN_M = R_E_M + 450e3
LENGTH_M = 10_000.0
DIAMETER_M = 5e-4
MAIN_KG, SUB_KG = 10_000.0, 50.0
EPOCH = datetime(2024, 1, 1, tzinfo=timezone.utc)  # MODEL.md default epoch
N_ELEM = 20


def straight_state(n_nodes, inclination_rad=0.0, tilt_rad=0.0, retrograde=False):
    """Straight tether below the main satellite, rigidly rotating at the main's orbital rate.

    ``tilt_rad`` turns the tether in the orbit plane away from the local vertical (the
    sub-satellite trailing); the orbit plane contains X and is inclined about X.
    """
    radial = np.array([1.0, 0.0, 0.0])
    along = np.array([0.0, math.cos(inclination_rad), math.sin(inclination_rad)])
    normal = np.cross(radial, along)
    down = -math.cos(tilt_rad) * radial - math.sin(tilt_rad) * along
    s = np.linspace(0.0, LENGTH_M, n_nodes)
    pos = R_MAIN_M * radial + s[:, None] * down
    rate = math.sqrt(MU_M3_S2 / R_MAIN_M**3) * (-1.0 if retrograde else 1.0)
    vel = np.cross(rate * normal, pos)
    return pos, vel


def centre_of_mass(pos, vel):
    """Of the two end masses (the 2.8 kg of tether moves it by < 2 m, along the tether)."""
    w = np.array([MAIN_KG, SUB_KG]) / (MAIN_KG + SUB_KG)
    return w @ pos[[0, -1]], w @ vel[[0, -1]]


def theta_at(t_s):
    return gmst_rad(EPOCH) + OMEGA_EARTH_RAD_S * t_s


@pytest.mark.parametrize("kind, n_nodes", [(ANCF, N_ELEM + 1), (DUMBBELL, 2)],
                         ids=["ancf", "dumbbell"])
def test_passive_tether_in_prograde_orbit_is_dragged(kind, n_nodes):
    """Oracle: physics (MODEL.md): eastward motion across the northward equatorial field
    gives E_m > 0 (anode at the top), current flows, and F_l opposes the motion (drag).

    Measured (ANCF): E_m = 0.1653 ... 0.1658 V/m, I_av = 0.513 A, I(L) = 0.821 A,
    |F| = 0.120 N at 174.3 deg from v_G (the dumbbell within 1e-3 of these).
    """
    pos, vel = straight_state(n_nodes)
    state = lorentz_state(build_electrodynamics(kind, DIAMETER_M), pos, vel, 0.0)
    assert state.status is OmlStatus.OK
    assert np.all(state.em_v_m > 0.1) and np.all(state.em_v_m < 0.2)
    assert state.current_mean_a > 0.1 and state.current_cathode_a > state.current_mean_a
    _, v_cm = centre_of_mass(pos, vel)
    force = state.total_force_eci
    cosine = force @ v_cm / (np.linalg.norm(force) * np.linalg.norm(v_cm))
    assert cosine < -0.99
    np.testing.assert_allclose(force, state.force_eci.sum(axis=0), rtol=1e-14, atol=0)
    if kind == DUMBBELL:
        # Oracle: MODEL.md "Dumbbell model": the resultant is I_av L e_t x B (its split over the
        # two ends: test_dumbbell_ends_carry_the_generalised_forces_of_the_current_profile)
        resultant = (state.current_mean_a * state.length_m[0]
                     * np.cross(state.tangent_eci[0], state.b_eci[0]))
        np.testing.assert_allclose(state.total_force_eci, resultant, rtol=1e-14)
        assert state.length_m[0] == pytest.approx(LENGTH_M, rel=1e-14)


@pytest.mark.parametrize("field_model", ["midpoints", "linearised"])
def test_motional_field_matches_numpy_and_pyigrf(field_model):
    """Oracle: numpy (np.cross) with pyIGRF's field at every element midpoint of a bent tether
    in an inclined orbit at t = 1234.5 s: B, v_rel = v - omega_E z x r, e_t, l_e and
    E_m = (v_rel x B) . e_t.

    Measured: midpoints: B and E_m to 2.3e-15 relative (same IGRF table); linearised: 2.8e-6
    in B, 2.5e-6 in E_m.
    """
    rng = np.random.default_rng(7)
    pos, vel = straight_state(N_ELEM + 1, inclination_rad=math.radians(51.6), tilt_rad=0.3)
    pos[1:-1] += rng.normal(scale=30.0, size=(N_ELEM - 1, 3))  # a bent, stretched tether
    vel += rng.normal(scale=2.0, size=vel.shape)
    t_s = 1234.5
    state = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M, field_model=field_model),
                          pos, vel, t_s)
    mid = 0.5 * (pos[:-1] + pos[1:])
    b = pyigrf_b_eci(mid, theta_at(t_s), EPOCH)
    v_rel = 0.5 * (vel[:-1] + vel[1:]) - np.cross([0.0, 0.0, OMEGA_EARTH_RAD_S], mid)
    chord = pos[:-1] - pos[1:]
    lengths = np.linalg.norm(chord, axis=1)
    e_t = chord / lengths[:, None]
    em = np.einsum("ij,ij->i", np.cross(v_rel, b), e_t)
    rel = 1e-12 if field_model == "midpoints" else 1e-5
    np.testing.assert_allclose(state.mid_pos_eci, mid, rtol=1e-15)
    np.testing.assert_allclose(state.v_rel_eci, v_rel, rtol=1e-13)
    np.testing.assert_allclose(state.tangent_eci, e_t, rtol=0, atol=1e-13)
    np.testing.assert_allclose(state.length_m, lengths, rtol=1e-13)
    np.testing.assert_allclose(state.b_eci, b, rtol=0, atol=rel * np.abs(b).max())
    np.testing.assert_allclose(state.em_v_m, em, rtol=0, atol=rel * np.abs(em).max())


def test_linearised_field_matches_igrf_at_every_midpoint():
    """Oracle: the IGRF-13 kernel itself at each midpoint (tested against pyIGRF in
    test_igrf.py), for a straight 10 km tether tilted 0.4 rad in a polar orbit.  The
    linearisation drops (1/2) d2B (r - r_c)^2 ~ 6 |B| (5 km)^2 / r^2 = 3e-6 |B| at the ends.

    Measured: 2.9e-6 of |B| at the end elements, 1e-8 at the centre.
    """
    pos, vel = straight_state(N_ELEM + 1, inclination_rad=math.radians(90.0), tilt_rad=0.4)
    exact = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M, field_model="midpoints"),
                          pos, vel, 500.0)
    linear = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M, field_model="linearised"),
                           pos, vel, 500.0)
    error = np.linalg.norm(linear.b_eci - exact.b_eci, axis=1) / np.linalg.norm(exact.b_eci, axis=1)
    assert error.max() < 5e-6
    assert error[N_ELEM // 2] < 1e-7  # the centre is evaluated exactly (up to the h^1 term)


def _continuous_oracle(pos, vel, t_s, cathode_drop_v, emitter_impedance_ohm, samples=2001):
    """Force and moment of f(s) = I(s) e_t x B(s) on a straight tether, from MODEL.md alone.

    B(s) from pyIGRF on ``samples`` points (cubic spline between them), E_m(s) =
    (v_rel(s) x B(s)) . e_t continuous along s, the OML equations integrated by solve_ivp
    (DOP853, rtol 1e-11) with Phi(0) from brentq, and the integrals by scipy's trapezoid on
    the same points.  Returns (force N, moment about the point masses' centre N m, I_av A).
    """
    s = np.linspace(0.0, LENGTH_M, samples)
    u = (pos[-1] - pos[0]) / LENGTH_M  # d r / d s (straight, unstretched)
    r = pos[0] + s[:, None] * u
    v = vel[0] + s[:, None] * (vel[-1] - vel[0]) / LENGTH_M
    e_t = -u / np.linalg.norm(u)
    b = pyigrf_b_eci(r, theta_at(t_s), EPOCH)
    v_rel = v - np.cross([0.0, 0.0, OMEGA_EARTH_RAD_S], r)
    em = CubicSpline(s, np.cross(v_rel, b) @ e_t)

    k_e = 1e11 * ELEMENTARY_CHARGE_C * DIAMETER_M * math.sqrt(
        2 * ELEMENTARY_CHARGE_C / ELECTRON_MASS_KG)
    k_i = k_e * math.sqrt(ELECTRON_MASS_KG / ION_MASS_O_PLUS_KG)
    resistance_ohm_m = 1.0 / (3.5e7 * math.pi * DIAMETER_M**2 / 4)

    def rhs(x, y):
        rate = k_e * math.sqrt(y[1]) if y[1] > 0 else -k_i * math.sqrt(-y[1])
        return [rate, resistance_ohm_m * y[0] - em(x)]

    def shoot(anode_v, dense=False):
        return solve_ivp(rhs, (0.0, LENGTH_M), [0.0, anode_v], method="DOP853", rtol=1e-11,
                         atol=[1e-12, 1e-9], dense_output=dense)

    def residual(anode_v):
        end = shoot(anode_v).y[:, -1]
        return end[1] + cathode_drop_v + emitter_impedance_ohm * end[0]

    emf_v = float(trapezoid(np.abs(em(s)), s))
    anode_v = brentq(residual, 0.0, 2.0 * emf_v + cathode_drop_v, xtol=1e-9, rtol=1e-13)
    current = shoot(anode_v, dense=True).sol(s)[0]
    f = current[:, None] * np.cross(e_t, b)
    r_g, _ = centre_of_mass(pos, vel)
    force = trapezoid(f, s, axis=0)
    moment = trapezoid(np.cross(r - r_g, f), s, axis=0)
    return force, moment, trapezoid(current, s) / LENGTH_M


@pytest.mark.parametrize("oml_steps, field_model, rel", [
    (160, "midpoints", 5e-6), (DEFAULT_OML_STEPS, "linearised", 5e-5)])
def test_nodal_forces_integrate_the_force_density(oml_steps, field_model, rel):
    """Oracle: the continuous integral of f(s) = I(s) e_t x B(s) (_continuous_oracle: scipy
    solve_ivp + brentq + trapezoid, pyIGRF field), for the sum of the nodal forces and for
    their moment about the centre of mass, Sum (r_k - r_G) x F_k vs Int (r - r_G) x f ds.

    Straight tether tilted 0.25 rad in a 30 deg orbit at t = 3000 s, emitter V_CC = 30 V,
    Z_T = 100 ohm (an ion-collecting segment near the cathode).  The element model differs
    from the continuum by the midpoint rule for E_m and B per element (O(l_e^2), ~1e-7) and
    by the OML resolution.  Measured: 160 steps, exact field: force 6.6e-7, moment 1.2e-7,
    I_av 6.4e-7; 40 steps, linearised field: force 5.6e-6, moment 1.6e-5, I_av 7.7e-6.
    """
    pos, vel = straight_state(N_ELEM + 1, inclination_rad=math.radians(30.0), tilt_rad=0.25)
    t_s = 3000.0
    ed = build_electrodynamics(ANCF, DIAMETER_M, cathode_drop_v=30.0, emitter_impedance_ohm=100.0,
                               oml_steps=oml_steps, field_model=field_model)
    state = lorentz_state(ed, pos, vel, t_s)
    assert state.status is OmlStatus.OK
    assert 0.0 < state.zero_potential_m < LENGTH_M  # the ion-collecting segment exists
    force_ref, moment_ref, mean_ref = _continuous_oracle(pos, vel, t_s, 30.0, 100.0)
    r_g, _ = centre_of_mass(pos, vel)
    moment = np.cross(pos - r_g, state.force_eci).sum(axis=0)
    assert np.linalg.norm(state.total_force_eci - force_ref) < rel * np.linalg.norm(force_ref)
    assert np.linalg.norm(moment - moment_ref) < rel * np.linalg.norm(moment_ref)
    assert state.current_mean_a == pytest.approx(mean_ref, rel=rel)


def _uniform_rod_oracle(pos, vel, t_s, cathode_drop_v, emitter_impedance_ohm):
    """The dumbbell's own model, from MODEL.md alone: one E_m = (v_rel x B) . e_t with v_rel of
    the rod's centre and B (pyIGRF) at its midpoint, I(s) by solve_ivp (DOP853, rtol 1e-11) and
    brentq, and the ends' generalised forces Int (1 - s/L) f ds and Int (s/L) f ds of
    f = I(s) e_t x B by the ODE's own quadrature.  Returns (F_main, F_sub) in N.
    """
    mid = 0.5 * (pos[0] + pos[1])
    e_t = (pos[0] - pos[1]) / np.linalg.norm(pos[0] - pos[1])
    b = pyigrf_b_eci(mid, theta_at(t_s), EPOCH)[0]
    v_rel = 0.5 * (vel[0] + vel[1]) - np.cross([0.0, 0.0, OMEGA_EARTH_RAD_S], mid)
    em = float(np.cross(v_rel, b) @ e_t)
    k_e = 1e11 * ELEMENTARY_CHARGE_C * DIAMETER_M * math.sqrt(
        2 * ELEMENTARY_CHARGE_C / ELECTRON_MASS_KG)
    k_i = k_e * math.sqrt(ELECTRON_MASS_KG / ION_MASS_O_PLUS_KG)
    resistance_ohm_m = 1.0 / (3.5e7 * math.pi * DIAMETER_M**2 / 4)

    def rhs(x, y):  # I, Phi, Int (1 - s/L) I ds, Int (s/L) I ds
        rate = k_e * math.sqrt(y[1]) if y[1] > 0 else -k_i * math.sqrt(-y[1])
        return [rate, resistance_ohm_m * y[0] - em, (1 - x / LENGTH_M) * y[0], x / LENGTH_M * y[0]]

    def shoot(anode_v):
        return solve_ivp(rhs, (0.0, LENGTH_M), [0.0, anode_v, 0.0, 0.0], method="DOP853",
                         rtol=1e-11, atol=[1e-12, 1e-9, 1e-9, 1e-9]).y[:, -1]

    def residual(anode_v):
        end = shoot(anode_v)
        return end[1] + cathode_drop_v + emitter_impedance_ohm * end[0]

    anode_v = brentq(residual, 0.0, 2.0 * em * LENGTH_M + cathode_drop_v, xtol=1e-9, rtol=1e-13)
    end = shoot(anode_v)
    return end[2] * np.cross(e_t, b), end[3] * np.cross(e_t, b)


@pytest.mark.parametrize("cathode_drop_v, emitter_impedance_ohm", [(0.0, 0.0), (30.0, 100.0)],
                         ids=["ideal", "non_ideal"])
def test_dumbbell_ends_carry_the_generalised_forces_of_the_current_profile(
        cathode_drop_v, emitter_impedance_ohm):
    """Oracle: _uniform_rod_oracle (scipy, MODEL.md "Dumbbell model"): the ends get
    Int (1 - s/L) f ds and Int (s/L) f ds, so the force AND the moment of the distributed load
    are exact; and the continuous load of the real tether (_continuous_oracle, E_m and B
    varying along s): the rod's moment about the centre of mass agrees with it to the variation
    of E_m along 10 km.

    Mutation caught: half of the resultant on each end (the earlier model) gives a moment 21 %
    too small (its moment is 20-21 % off the continuous load's) and fails both checks.
    Measured: ends within 3e-7 (ideal) and 5e-5 (non-ideal, 40 OML steps) of the oracle, in
    units of the resultant; moment within 1.3e-3 and 1.4e-3 of the continuous load's.  The
    load's centroid sits at 0.633 L (ideal) and 0.622 L from the anode.
    """
    pos, vel = straight_state(2, inclination_rad=math.radians(30.0), tilt_rad=0.25)
    t_s = 3000.0
    ed = build_electrodynamics(DUMBBELL, DIAMETER_M, cathode_drop_v=cathode_drop_v,
                               emitter_impedance_ohm=emitter_impedance_ohm)
    state = lorentz_state(ed, pos, vel, t_s)
    assert state.status is OmlStatus.OK
    f_main, f_sub = _uniform_rod_oracle(pos, vel, t_s, cathode_drop_v, emitter_impedance_ohm)
    scale = np.linalg.norm(f_main + f_sub)
    assert np.linalg.norm(state.force_eci[0] - f_main) < 2e-4 * scale
    assert np.linalg.norm(state.force_eci[1] - f_sub) < 2e-4 * scale
    _, moment_ref, _ = _continuous_oracle(pos, vel, t_s, cathode_drop_v, emitter_impedance_ohm)
    r_g, _ = centre_of_mass(pos, vel)
    moment = np.cross(pos - r_g, state.force_eci).sum(axis=0)
    assert np.linalg.norm(moment - moment_ref) < 1e-2 * np.linalg.norm(moment_ref)


def test_dumbbell_uniform_load_option_splits_the_resultant_in_half():
    """Oracle: the definition of dumbbell_load="uniform" (the comparison option of
    core/electrodynamics.py): I_av L e_t x B, half on each end; the resultant is the exact one."""
    pos, vel = straight_state(2)
    exact = lorentz_state(build_electrodynamics(DUMBBELL, DIAMETER_M), pos, vel, 0.0)
    uniform = lorentz_state(build_electrodynamics(DUMBBELL, DIAMETER_M, dumbbell_load="uniform"),
                            pos, vel, 0.0)
    resultant = (uniform.current_mean_a * uniform.length_m[0]
                 * np.cross(uniform.tangent_eci[0], uniform.b_eci[0]))
    np.testing.assert_allclose(uniform.force_eci, [resultant / 2, resultant / 2], rtol=1e-14)
    np.testing.assert_allclose(uniform.total_force_eci, exact.total_force_eci, rtol=1e-14)
    with pytest.raises(InputError, match="dumbbell_load = 'middle': must be one of exact, "
                                         "uniform"):
        build_electrodynamics(DUMBBELL, DIAMETER_M, dumbbell_load="middle")


def test_ancf_and_dumbbell_lorentz_moments_agree():
    """Oracle: physics: on the same straight state the ANCF tether and the dumbbell carry the
    same distributed load up to the variation of E_m along the tether (0.29 % end to end), so
    their moments about the centre of mass agree to a fraction of a percent.

    Mutation caught: the dumbbell's half-and-half split makes the ANCF moment 1.27 times the
    dumbbell's.  Measured: 1.4e-3.
    """
    pos, vel = straight_state(N_ELEM + 1)
    r_g, _ = centre_of_mass(pos, vel)
    ancf = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M), pos, vel, 0.0)
    rod_pos, rod_vel = straight_state(2)
    rod = lorentz_state(build_electrodynamics(DUMBBELL, DIAMETER_M), rod_pos, rod_vel, 0.0)
    moment_ancf = np.cross(pos - r_g, ancf.force_eci).sum(axis=0)
    moment_rod = np.cross(rod_pos - r_g, rod.force_eci).sum(axis=0)
    assert np.linalg.norm(moment_ancf - moment_rod) < 3e-3 * np.linalg.norm(moment_rod)


def test_ancf_and_dumbbell_currents_agree():
    """Oracle: physics: for the same straight state the two models differ only by the variation
    of E_m along the tether (0.29 % end to end here), so I_av, I(L) and F_l agree to a
    fraction of a percent.

    Measured: I_av 3.0e-4, I(L) 5.2e-4, F 9.1e-4 (vector difference over |F|).
    """
    ancf = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M), *straight_state(N_ELEM + 1), 0.0)
    rod = lorentz_state(build_electrodynamics(DUMBBELL, DIAMETER_M), *straight_state(2), 0.0)
    assert ancf.current_mean_a == pytest.approx(rod.current_mean_a, rel=3e-3)
    assert ancf.current_cathode_a == pytest.approx(rod.current_cathode_a, rel=3e-3)
    assert (np.linalg.norm(ancf.total_force_eci - rod.total_force_eci)
            < 3e-3 * np.linalg.norm(rod.total_force_eci))
    # the rod's single E_m is its midpoint value, bracketed by the elements' values
    assert ancf.em_v_m.min() < rod.em_v_m[0] < ancf.em_v_m.max()


@pytest.mark.parametrize("cathode_drop_v, emitter_impedance_ohm", [(0.0, 0.0), (50.0, 100.0)],
                         ids=["ideal", "non_ideal"])
def test_oml_steps_of_the_simulator_are_converged(cathode_drop_v, emitter_impedance_ohm):
    """Oracle: self-convergence: the defaults (DEFAULT_OML_STEPS = 40, linearised field)
    against 2560 steps and the exact field, reference straight state, d = 0.5 mm.

    Measured: ideal: I_av 5.3e-7, I(L) 1.4e-4, F 1.6e-6; non-ideal: I_av 1.4e-5, I(L) 1.3e-4,
    F 1.3e-5 (at d = 1.5 mm: <= 1.7e-5, 1.6e-4, 1.8e-5).
    """
    pos, vel = straight_state(N_ELEM + 1)
    common = dict(cathode_drop_v=cathode_drop_v, emitter_impedance_ohm=emitter_impedance_ohm)
    fine = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M, oml_steps=2560,
                                               field_model="midpoints", **common), pos, vel, 0.0)
    fast = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M, **common), pos, vel, 0.0)
    assert fast.current_mean_a == pytest.approx(fine.current_mean_a, rel=3e-5)
    assert fast.current_cathode_a == pytest.approx(fine.current_cathode_a, rel=3e-4)
    assert (np.linalg.norm(fast.total_force_eci - fine.total_force_eci)
            < 3e-5 * np.linalg.norm(fine.total_force_eci))


def test_warm_start_extrapolates_and_gives_the_cold_solution():
    """Oracle: the cold solve of each state.  A rigidly rotating tether sampled every 0.034 s
    (the ANCF step): the warm-started solutions equal the cold ones within the OML tolerance
    (1e-9 EMF in Phi(0)), and the stored potentials follow the latest two solves.
    """
    ed = build_electrodynamics(ANCF, DIAMETER_M)
    pos0, _ = straight_state(N_ELEM + 1)
    rate = math.sqrt(MU_M3_S2 / R_MAIN_M**3)
    warm = workspace(N_ELEM + 1)
    for step in range(6):
        t_s = 0.034 * step
        turn = Rotation.from_euler("z", rate * t_s)
        pos = turn.apply(pos0)
        vel = np.cross([0.0, 0.0, rate], pos)
        hot = lorentz_state(ed, pos, vel, t_s, warm)
        cold = lorentz_state(ed, pos, vel, t_s)
        emf_v = np.sum(cold.em_v_m * cold.length_m)
        assert hot.anode_potential_v == pytest.approx(cold.anode_potential_v, abs=2e-9 * emf_v)
        assert hot.current_mean_a == pytest.approx(cold.current_mean_a, rel=1e-8)
        assert warm.warm_start[0] == t_s and warm.warm_start[1] == hot.anode_potential_v
    assert warm.warm_start[2] == pytest.approx(0.034 * 4)
    assert warm.warm_start[4] == pytest.approx(0.034 * 3)
    # time going back (a new run in the same workspace) forgets the older solves
    lorentz_state(ed, pos0, np.cross([0.0, 0.0, rate], pos0), 0.0, warm)
    assert warm.warm_start[0] == 0.0
    assert math.isnan(warm.warm_start[3]) and math.isnan(warm.warm_start[5])


def test_anode_guess_extrapolates_a_quadratic_exactly():
    """Oracle: Lagrange interpolation is exact for a polynomial of its degree.  Phi(0)(t) =
    500 - 3 t + 0.2 t^2 V at unequal times 10, 10.5, 11.7 s is extrapolated to 12.7 s (and
    12.2 s) exactly; with two solves only, linearly; a time before the last solve, or more
    than 4 intervals after it, gives the last value."""
    def phi(t_s):
        return 500.0 - 3.0 * t_s + 0.2 * t_s * t_s

    warm = np.full(6, math.nan)
    for t_s in (10.0, 10.5):
        _remember_anode(warm, t_s, phi(t_s))
    assert _anode_guess(warm, 11.0) == pytest.approx(2.0 * phi(10.5) - phi(10.0), rel=1e-14)
    _remember_anode(warm, 11.7, phi(11.7))
    for t_s in (12.7, 12.2):
        assert _anode_guess(warm, t_s) == pytest.approx(phi(t_s), rel=1e-13)
    assert _anode_guess(warm, 11.0) == phi(11.7)
    assert _anode_guess(warm, 11.7 + 4.1 * 1.2) == phi(11.7)
    _remember_anode(warm, 11.7, phi(11.7) + 1.0)  # a second solve at the same time replaces it
    assert warm[1] == phi(11.7) + 1.0 and warm[2] == 10.5 and warm[4] == 10.0


def test_no_current_in_a_retrograde_orbit():
    """Oracle: MODEL.md: E_m <= 0 along the tether means the emitter cannot drive current:
    I = 0, zero force, status OK, and the warm start falls back to a cold start."""
    pos, vel = straight_state(N_ELEM + 1, retrograde=True)
    work = workspace(N_ELEM + 1)
    state = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M), pos, vel, 0.0, work)
    assert state.status is OmlStatus.OK
    assert np.all(state.em_v_m < 0.0)
    assert state.current_mean_a == 0.0 and state.current_cathode_a == 0.0
    assert not state.force_eci.any() and not state.total_force_eci.any()
    assert math.isnan(work.warm_start[1])


def test_switch_helper():
    """Oracle: MODEL.md: switch open, I = 0 (no force); closed, I = I_t (the closed force)."""
    pos, vel = straight_state(N_ELEM + 1)
    closed = lorentz_state(build_electrodynamics(ANCF, DIAMETER_M), pos, vel, 0.0).force_eci
    applied = np.full_like(closed, np.nan)
    applied_force(closed, False, applied)
    assert not applied.any()
    applied_force(closed, True, applied)
    np.testing.assert_array_equal(applied, closed)
    in_place = closed.copy()
    applied_force(in_place, False, in_place)
    assert not in_place.any()


def test_bad_input_is_named():
    with pytest.raises(InputError, match=r"plasma\.electron_density_m3 = -1\.0"):
        build_electrodynamics(ANCF, DIAMETER_M, electron_density_m3=-1.0, where="plasma")
    with pytest.raises(InputError, match=r"electrodynamics\.field_model = 'dipole'"):
        build_electrodynamics(ANCF, DIAMETER_M, field_model="dipole")
    with pytest.raises(InputError, match=r"1900\.0 to 2025\.0 inclusive"):
        build_electrodynamics(ANCF, DIAMETER_M, epoch="2026-01-01T00:00:00Z")
    with pytest.raises(InputError, match="exactly 2 nodes"):
        lorentz_state(build_electrodynamics(DUMBBELL, DIAMETER_M), *straight_state(3), 0.0)
    with pytest.raises(InputError, match="n_nodes = 1"):
        workspace(1)


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="counts allocations of compiled kernels")
def test_kernel_allocates_nothing_per_call_or_per_element():
    """Oracle: numba's runtime allocation counter (NUMBA_NRT_STATS=1, in a fresh process).

    A call from Python only wraps its array arguments (25, some inside the two records; issue
    18 added the workspace's plasma density per element, IRI scratch and IRI clock, and the
    record's IRI grid and axes, then the OML warm start's slope, then its shot counter); any
    scratch array inside the kernels would add allocations per call or per element.  Counted
    for 20 and 200 elements, both field models, and for 1 and 50 calls.
    """
    script = """
import numpy as np
from numba.core.runtime import rtsys
from edt_sim_ros.core.electrodynamics import build_electrodynamics, closed_circuit_force, workspace
from edt_sim_ros.core.mechanics import ANCF
counts = []
for field_model in ("linearised", "midpoints"):
    ed = build_electrodynamics(ANCF, 5e-4, field_model=field_model)
    for n in (21, 201):
        s = np.linspace(0.0, 1e4, n)
        pos = np.zeros((n, 3)); pos[:, 0] = 6828137.0 - s
        vel = np.zeros((n, 3)); vel[:, 1] = 1.1195e-3 * pos[:, 0]
        work = workspace(n); force = np.zeros_like(pos); total = np.zeros(3)
        closed_circuit_force(ed, pos, vel, 0.0, work, force, total)
        for calls in (1, 50):
            before = rtsys.get_allocation_stats().alloc
            for i in range(calls):
                closed_circuit_force(ed, pos, vel, 0.034 * i, work, force, total)
            counts.append((rtsys.get_allocation_stats().alloc - before) / calls)
print(*counts)
"""
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                          check=True, timeout=300)
    counts = [float(word) for word in done.stdout.split()]
    assert len(set(counts)) == 1 and counts[0] <= 25
