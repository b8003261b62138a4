"""The orbit-averaged deorbit model (analysis/averaged_deorbit.py) and the simulator's decay.

Oracles:

* King-Hele's closed-form decay of a circular orbit in an exponential atmosphere
  (tests/oracles.py) for the averaged model with drag alone;
* Gauss's variational equation for the osculating semi-major axis, da/dt = 2 a^2 / mu v . f
  (Vallado, 4th ed., eq. 9-24; exact for any perturbing acceleration f), integrated here with
  the run's own applied Lorentz force and Newton's point-mass gravity on each end minus the
  Kepler term at the centre of mass (the tidal force on an extended body), against the
  simulator's osculating a of a Case 1 dumbbell, always-on;
* the same run's orbit-mean decay against the averaged model at that altitude, within the
  libration's cos^2 (the averaged model's tether is vertical).
"""

import math

import numpy as np
import pytest

from edt_sim_ros.analysis import averaged_deorbit as ad
from edt_sim_ros.analysis.orbits import orbit_windows
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load
from oracles import king_hele_circular_decay_m

RHO0, H0, SCALE = 1e-9, 450e3, 60e3  # a dense exponential test atmosphere (as test_atmosphere)
SPHERE = ["electro.enabled=false", "environment.atmosphere=exponential",
          f"environment.exponential_density_kg_m3={RHO0}",
          f"environment.exponential_altitude_m={H0}",
          f"environment.exponential_scale_height_m={SCALE}", "tether.drag_coefficient=0",
          "sub.drag_area_m2=0", "main.drag_area_m2=10", "main.drag_coefficient=2.2"]
CASE1_AT_MAIN = ["model=dumbbell", "capture.node=main"]
ORBITS = 4


def test_drag_alone_decays_as_king_hele():
    scenario = load("reference", SPHERE)
    mu, omega = scenario.earth.mu_m3_s2, scenario.earth.rotation_rate_rad_s
    main, sub = ad.system_masses(scenario)
    a0 = ad.start_semi_major_axis_m(scenario)
    h0 = a0 - scenario.earth.equatorial_radius_m
    table = ad.rate_table(scenario, np.arange(h0 - 30e3, h0 + 2e3, 2e3))
    curve = ad.deorbit_curve(table, 0.0, h0, h0 - 20e3)
    rho_a0 = RHO0 * math.exp(-(h0 - H0) / SCALE)
    factor = (1.0 - omega * a0 / math.sqrt(mu / a0)) ** 2
    closed = np.array([king_hele_circular_decay_m(a0, t, mu, rho_a0, SCALE,
                                                  2.2 * 10.0 / (main + sub), factor)
                       for t in curve.t_s[1:]])
    assert curve.altitude_m[1:] - h0 == pytest.approx(closed, rel=3e-3)
    assert curve.deorbit_time_s > 0 and np.min(table.lorentz_m_s) == 0.0


@pytest.fixture(scope="module")
def case1_run():
    """A Case 1 dumbbell captured at the main satellite, always-on, ORBITS orbits of 1 s steps:
    per step the centre of mass (r, v), the tidal gravity, the applied Lorentz force and the
    angle from the vertical."""
    scenario = load("case1", CASE1_AT_MAIN)
    sim = Simulation(scenario)
    mu = scenario.earth.mu_m3_s2
    masses = np.array(ad.system_masses(scenario))
    total = masses.sum()
    sim.advance(1.0)  # the capture at t = 0, then one step
    rows = []
    while True:
        r, v = sim.center_of_mass()
        # Newton on each end minus the Kepler term of the whole mass at G
        gravity = -mu * sum(m * p / np.linalg.norm(p) ** 3 for m, p in zip(masses, sim.pos_eci_m))
        tidal = gravity + mu * total * r / np.linalg.norm(r) ** 3
        rows.append((sim.time_s, *r, *v, *tidal, *sim.applied_total_force_eci_n,
                     sim.libration_angles().paper_rad))
        if sim.time_s >= ORBITS * sim.orbital_period_s:
            break
        sim.advance(1.0)  # the force of this step is computed at its start and held
    a = np.array(rows)
    return {"scenario": scenario, "mass_kg": total, "t": a[:, 0], "r": a[:, 1:4],
            "v": a[:, 4:7], "tidal": a[:, 7:10], "force": a[:, 10:13], "angle_rad": a[:, 13],
            "period_s": sim.orbital_period_s}


def _osculating_a(run):
    mu = run["scenario"].earth.mu_m3_s2
    r = np.linalg.norm(run["r"], axis=1)
    v2 = np.einsum("ij,ij->i", run["v"], run["v"])
    return 1.0 / (2.0 / r - v2 / mu)


def test_semi_major_axis_change_is_gauss_with_the_runs_own_force(case1_run):
    run = case1_run
    mu = run["scenario"].earth.mu_m3_s2
    a_sim = _osculating_a(run)
    dt = np.diff(run["t"])
    # step k (from sample k to k + 1) applied force[k + 1] (computed at its start, held)
    force = run["force"][1:]
    lorentz_power = 0.5 * np.einsum("ij,ij->i", run["v"][:-1] + run["v"][1:], force)
    pt = np.einsum("ij,ij->i", run["v"], run["tidal"])
    tidal_power = 0.5 * (pt[:-1] + pt[1:])
    a_pred, a_lorentz = a_sim[0], a_sim[0]
    m = run["mass_kg"]
    for k in range(dt.size):
        a_pred += dt[k] * 2 * a_pred ** 2 / mu * (lorentz_power[k] + tidal_power[k]) / m
        a_lorentz += dt[k] * 2 * a_lorentz ** 2 / mu * lorentz_power[k] / m
    change = a_sim[-1] - a_sim[0]
    assert change < -1000.0  # the decay the test measures (~335 m per orbit)
    assert a_pred - a_sim[0] == pytest.approx(change, rel=1e-5)  # measured 1e-7
    # without the tidal term, the libration's along-track gravity shows (measured 1e-3)
    assert a_lorentz - a_sim[0] == pytest.approx(change, rel=3e-3)


def test_averaged_rate_matches_a_short_full_run(case1_run):
    run = case1_run
    scenario = run["scenario"]
    windows = orbit_windows(run["t"], run["r"], run["v"])
    a_mean = np.array([_osculating_a(run)[m].mean() for m in windows.masks(run["t"])])
    assert a_mean.size >= ORBITS - 1
    rate_sim = (a_mean[-1] - a_mean[0]) / ((a_mean.size - 1) * run["period_s"])
    h = a_mean.mean() - scenario.earth.equatorial_radius_m
    table = ad.rate_table(scenario, [h - 5e3, h + 5e3])
    ratio = rate_sim / ad.rate_m_s(table, h, 0.0, 1.0)
    # The model's tether is vertical; the run's librates (the Lorentz moment tilts it): a tilt
    # theta cuts E_m by cos theta and turns the force by theta, so the run's along-track force
    # lies between cos^2(theta_max) and 1 of the model's, with 1 % for the sampling of the
    # averages and the orbit means (measured: ratio 0.967, theta_max 17 deg, cos^2 0.91)
    angle_max = float(run["angle_rad"].max())
    assert math.cos(angle_max) ** 2 - 0.01 <= ratio <= 1.01, (ratio, math.degrees(angle_max))


def test_bad_inputs_are_refused():
    scenario = load("reference", SPHERE)
    with pytest.raises(InputError, match="ascending"):
        ad.rate_table(scenario, [450e3, 440e3])
    table = ad.rate_table(scenario, [400e3, 450e3])
    with pytest.raises(InputError, match="switch_fraction"):
        ad.deorbit_curve(table, 1.5, 449e3, 401e3)
    with pytest.raises(InputError, match="table"):
        ad.deorbit_curve(table, 0.0, 449e3, 300e3)


# --- a tether turned in the orbit plane (the tumbling check of the deorbit report) -----------
# Oracles: the closed forms of the OML current's two limits. The along-track force of a rigid
# tether turned by theta in the orbit plane is I(theta) L B cos(theta) and E_m = E_m(0) cos(theta)
# (B normal to the plane at the equator, v along-track); long against L* (ohmic: I = sigma A
# E_m) it goes as cos^2, short against L* (no ohmic drop: the bias E_m x along the tether, the
# OML current per length ~ sqrt(bias), I ~ E_m^(1/2) L^(3/2)) as cos^(3/2); past 90 deg the
# bias reverses and no electrons are emitted at the upper end: no current.
OHMIC = ["environment.plasma=constant", "electro.electron_density_m3=1e12",
         "electro.conductivity_s_m=3.5e6", "environment.atmosphere=none"]
SHORT = ["environment.plasma=constant", "electro.electron_density_m3=1e10",
         "electro.conductivity_s_m=3.5e9", "environment.atmosphere=none"]
TILT_SAMPLES = {"psi_samples": 1, "u_samples": 6, "ut_samples": 2}


def _tilt_ratio(overrides, tilt_deg):
    scenario = load("case1", CASE1_AT_MAIN + ["orbit.inclination_rad=0.0"] + overrides)
    ratio = []
    for tilt in (0.0, math.radians(tilt_deg)):
        table = ad.rate_table(scenario, [400e3, 410e3], tilt_rad=tilt, **TILT_SAMPLES)
        ratio.append(table.lorentz_m_s[0, 0])
    return ratio[1] / ratio[0]


@pytest.mark.parametrize("overrides, power", [(OHMIC, 2.0), (SHORT, 1.5)])
@pytest.mark.parametrize("tilt_deg", [30.0, 60.0])
def test_a_tilted_tethers_force_follows_the_oml_limits(overrides, power, tilt_deg):
    # 2 %: the ends' altitudes change by L/2 (1 - cos theta) with the tilt (B ~ r^-3, v ~ r),
    # and the limits are approached, not reached
    assert _tilt_ratio(overrides, tilt_deg) == pytest.approx(
        math.cos(math.radians(tilt_deg)) ** power, rel=0.02)


def test_an_upside_down_tether_carries_no_current():
    assert abs(_tilt_ratio(OHMIC, 150.0)) < 1e-6


def _pendulum_mean_cos2(energy_s2, n_rad_s):
    """scipy: theta'' = -3 n^2 sin(theta) cos(theta) from theta = 0 with 1/2 theta'^2 = H over
    a long time, the time mean of cos^2(theta)."""
    from scipy.integrate import solve_ivp

    def rhs(_t, y):
        return [y[1], -3 * n_rad_s ** 2 * math.sin(y[0]) * math.cos(y[0]), math.cos(y[0]) ** 2]

    span = 40 * 2 * math.pi / n_rad_s
    solution = solve_ivp(rhs, (0, span), [0.0, math.sqrt(2 * energy_s2), 0.0], rtol=1e-10,
                         atol=1e-12)
    return solution.y[2, -1] / span


@pytest.mark.parametrize("share", [0.3, 0.9, 1.2, 4.0])
def test_planar_angle_weights_are_the_pendulums_time(share):
    n = 1.13e-3
    energy = share * 1.5 * n ** 2  # below 1: librating; above: tumbling
    tilts, weights = ad.planar_angle_weights(energy, n)
    assert weights.sum() == pytest.approx(1.0)
    assert float(np.dot(weights, np.cos(tilts) ** 2)) == pytest.approx(
        _pendulum_mean_cos2(energy, n), abs=3e-3)
