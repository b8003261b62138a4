"""The modulated damping law ``libration_modulator``: u = clip(u0 - k sigma / (n |tau_perp|), 0, 1).

Oracles: the law's formula on states of a rigidly rotating straight tether whose rate and moment
are known in closed form; and, on the simulation, the libration Hamiltonian H about the local
vertical (MODEL.md "Libration energy") computed here from the recorded end-node positions and
velocities, H = 1/2 |de/dt|_LVLH^2 + 1/2 n^2 e_h^2 + 3/2 n^2 (1 - e_r^2) (e the unit chord: the
same H written without angles), independently of the law's estimate (which uses the mean
rotation of all nodes from positions only).
"""

import math

import numpy as np
import pytest

from edt_controller_ros.laws import LAWS, LibrationModulatorLaw
from edt_controller_ros.state import ControllerState
from edt_sim_ros.analysis.orbits import orbit_windows
from edt_sim_ros.reproduce.driver import run_law
from edt_sim_ros.scenarios import load

R_M = 6.828e6
N_RAD_S = 1.1195e-3
L_M = 10_000.0


def tether_state(t_s, pitch_rad, moment_h_nm):
    """A straight tether in the orbit plane at a pitch, G on a circular orbit at angle n t."""
    angle = N_RAD_S * t_s
    r_hat = np.array([math.cos(angle), math.sin(angle), 0.0])
    a_hat = np.array([-math.sin(angle), math.cos(angle), 0.0])
    r_com = R_M * r_hat
    e = -math.cos(pitch_rad) * r_hat + math.sin(pitch_rad) * a_hat
    nodes = r_com + np.outer(np.linspace(-0.5, 0.5, 5), L_M * e)
    return ControllerState(round(t_s * 1e9), t_s, nodes, r_com, R_M * N_RAD_S * a_hat,
                           np.zeros(3), np.array([0.0, 0.0, moment_h_nm]), pitch_rad, 0.0,
                           abs(pitch_rad))


def command_at(law, pitch_rate_rad_s, moment_h_nm, dt_s=1.0):
    law.command(tether_state(100.0, 0.01, moment_h_nm))
    return law.command(tether_state(100.0 + dt_s, 0.01 + pitch_rate_rad_s * dt_s, moment_h_nm))


@pytest.mark.parametrize("gain, base, rate_in_n, expected", [
    (5.0, 0.0, -0.05, 0.25),  # sigma < 0: u = k |s|
    (5.0, 0.0, 0.05, 0.0),  # sigma > 0: clipped at 0
    (5.0, 0.1, -0.01, 0.15),  # u0 - k s, s = -0.01
    (5.0, 0.1, 0.01, 0.05),  # u0 - k s, s = +0.01: less than u0 while the moment pumps
    (30.0, 0.0, -0.05, 1.0),  # clipped at 1
    (0.0, 0.3, 0.05, 0.3),  # no gain: the base fraction
])
def test_fraction_is_the_clipped_linear_law(gain, base, rate_in_n, expected):
    """Oracle: the formula. For phi = 0, e = -cos(theta) r_hat + sin(theta) a_hat and
    b_theta = e x de/dtheta = -h_hat, so the moment tau = -|tau| h_hat has Q_theta = +|tau|
    and s = Q_theta theta_dot / (n |tau|) = theta_dot / n."""
    law = LibrationModulatorLaw(gain=gain, base_fraction=base, sigma_delta=False)
    u = command_at(law, rate_in_n * N_RAD_S, -2000.0)
    # the rate is a 1 s difference of a rotation: exact to (da)^2 / 12
    assert u == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_first_state_and_no_moment_give_no_current():
    law = LibrationModulatorLaw(gain=5.0)
    assert law.command(tether_state(0.0, 0.01, -2000.0)) is False
    assert law.last_power is None
    assert command_at(LibrationModulatorLaw(gain=5.0, sigma_delta=False), 0.05 * N_RAD_S,
                      0.0) == 0.0


def test_sigma_delta_closes_the_fraction_of_periods_it_owes():
    """Oracle: first-order sigma-delta; at a constant u = 0.25 (k |s| = 5 x 0.05) it closes
    every fourth period, the fourth first (0.25, 0.5, 0.75, 1.0 owed)."""
    law = LibrationModulatorLaw(gain=5.0)
    answers = [law.command(tether_state(100.0 + k, 0.01 - 0.05 * N_RAD_S * k, -2000.0))
               for k in range(13)]
    assert answers[0] is False  # the first state: no rate
    assert answers[1:] == [False, False, False, True] * 3
    assert law.last_fraction == pytest.approx(0.25, rel=1e-6)


@pytest.mark.parametrize("kwargs", [{"gain": -1.0}, {"base_fraction": 1.5},
                                    {"roll_weight": math.nan}])
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ValueError):
        LibrationModulatorLaw(**kwargs)


def test_registered_with_typed_parameters():
    from edt_controller_ros.parameters import law_parameters
    assert LAWS["libration_modulator"] is LibrationModulatorLaw
    params = {p.name: p for p in law_parameters(LibrationModulatorLaw)}
    assert set(params) == {"gain", "base_fraction", "roll_weight", "sigma_delta"}
    assert all(params[name].type is float and params[name].bound == (">=", 0.0)
               for name in ("gain", "base_fraction", "roll_weight"))
    assert params["sigma_delta"].type is bool and params["sigma_delta"].default is True


def test_sigma_delta_law_and_switch_fraction_give_the_same_run():
    """Oracle: the definitions coincide on a grid of one step per control period (the
    dumbbell's 1 s): the run with the law's bools equals the run with its floats bit for bit."""
    scenario = load("case1", ["model=dumbbell", "capture.node=main", "electro.update_period_s=1"])
    settings = {"gain": 5.0, "base_fraction": 0.1, "roll_weight": 10.0}
    runs = [run_law(scenario, LibrationModulatorLaw(**settings, sigma_delta=flag), 1500.0)
            for flag in (True, False)]
    assert 0.05 < runs[0].duty[1:].mean() < 0.5  # it modulates
    np.testing.assert_array_equal(runs[0].r_ends_eci_m, runs[1].r_ends_eci_m)
    # the commanded mean (floats) and the closed time (bools) differ by the owed rounding only
    assert runs[0].duty[1:].mean() == pytest.approx(runs[1].duty[1:].mean(), abs=1 / 1500)


def chord_energy(run):
    """H per sample from the end nodes (module docstring), 1/s^2."""
    d = run.r_ends_eci_m[:, 1] - run.r_ends_eci_m[:, 0]
    d_dot = run.v_ends_eci_mps[:, 1] - run.v_ends_eci_mps[:, 0]
    length = np.linalg.norm(d, axis=1)[:, None]
    e = d / length
    r, v = run.r_com_eci_m, run.v_com_eci_mps
    h = np.cross(r, v)
    frame_rate = h / np.sum(r * r, axis=1)[:, None]
    e_dot = (d_dot - e * np.sum(e * d_dot, axis=1)[:, None]) / length - np.cross(frame_rate, e)
    n2 = np.sum(frame_rate * frame_rate, axis=1)
    e_r = np.sum(e * r, axis=1) / np.linalg.norm(r, axis=1)
    e_h = np.sum(e * h, axis=1) / np.linalg.norm(h, axis=1)
    return 0.5 * np.sum(e_dot * e_dot, axis=1) + 0.5 * n2 * e_h ** 2 + 1.5 * n2 * (1 - e_r ** 2)


@pytest.mark.slow  # two runs of five orbits
@pytest.mark.parametrize("model", ["dumbbell", "ancf"])
def test_h_falls_from_each_orbit_to_the_next_after_the_capture(model):
    """Case 1 captured at the main satellite, five orbits: the orbit-mean H falls every orbit
    (and by more than half over the run), while always-on's does not."""
    scenario = load("case1", [f"model={model}", "capture.node=main", "electro.update_period_s=1",
                              "integrator.method=generalized_alpha"])
    duration = 5.2 * 2 * math.pi / N_RAD_S
    per_orbit = {}
    for name, law in (("modulator", LibrationModulatorLaw(gain=1.0)),
                      ("always_on", LAWS["always_on"]())):
        run = run_law(scenario, law, duration)
        assert run.error == ""
        energy = chord_energy(run)
        np.testing.assert_allclose(run.energy_s2, energy, rtol=1e-9, atol=1e-20)
        windows = orbit_windows(run.t_s, run.r_com_eci_m, run.v_com_eci_mps)
        per_orbit[name] = [energy[m].mean() for m in windows.masks(run.t_s)]
    h = per_orbit["modulator"]
    assert len(h) == 5
    assert all(b < a for a, b in zip(h, h[1:])), h
    assert h[-1] < 0.5 * h[0]
    assert not all(b < a for a, b in zip(per_orbit["always_on"], per_orbit["always_on"][1:]))
