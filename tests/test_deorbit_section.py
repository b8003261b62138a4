"""The deorbit section of the reproduction (reproduce/deorbit.py).

Oracles: the averaged model's deorbit time under a constant rate, (h0 - h_stop) / (u c) with u
the time mean of the switch fraction and h_stop the stop plus the run's a e; and a quick run of
the section end to end (its report and its rows).
"""

import math

import numpy as np
import pytest

from edt_sim_ros.analysis import averaged_deorbit as ad
from edt_sim_ros.core.orbit_record import ORBIT_FIELDS
from edt_sim_ros.reproduce import deorbit as d
from edt_sim_ros.scenarios import load


ECCENTRICITY = 1.2e-3  # J2's and the circular start's (~8 km of a e at 450 km)


def _records(mid_s, height_m, fraction, radius_m, span_s):
    rows = []
    for k, (t, h, u, s) in enumerate(zip(mid_s, height_m, fraction, span_s)):
        values = dict.fromkeys(ORBIT_FIELDS, 0.0)
        values.update(orbit=k + 1, t_start_s=t - s / 2, t_end_s=t + s / 2,
                      semi_major_axis_m=radius_m + h, switch_on_fraction=u,
                      eccentricity=ECCENTRICITY)
        rows.append([values[name] for name in ORBIT_FIELDS])
    return rows


def test_check_against_a_constant_rate():
    scenario = load(d.SCENARIO, d.SETTINGS)
    radius = scenario.earth.equatorial_radius_m
    rate = 0.05  # m/s of a - R_E at u = 1, everywhere
    altitudes = np.array([240e3, 460e3])
    table = ad.RateTable(altitudes, np.array([0.0]), np.full((2, 1), -rate), np.zeros((2, 1)),
                         np.ones((2, 1)), np.zeros(2))
    span = np.array([5000.0, 6000.0, 5000.0])  # unequal orbits: u is a time mean
    fraction = np.array([0.2, 0.6, 0.2])
    u = float(np.dot(fraction, span) / span.sum())
    mid = np.array([2500.0, 8000.0, 13500.0])
    height = 440e3 - u * rate * (mid - mid[0])
    run_days = 40.0
    row = {"records": _records(mid, height, fraction, radius, span),
           "summary": {"deorbit_time_s": run_days * d.DAY_S}}
    check = d.check_run(row, table, scenario)
    stop = d.STOP_ALTITUDE_M + (radius + height[-1]) * ECCENTRICITY
    expected_days = (mid[0] + (440e3 - stop) / (u * rate)) / d.DAY_S
    assert check.mean_switch_fraction == pytest.approx(u, rel=1e-12)
    assert check.model_deorbit_days == pytest.approx(expected_days, rel=1e-6)
    assert check.difference == pytest.approx((expected_days - run_days) / run_days, rel=1e-6)
    assert check.judged_on == "deorbit time"
    assert check.model_drop_km == pytest.approx(check.run_drop_km, rel=1e-6)
    # the tilted model: a factor of one half on the Lorentz part whatever the libration (the
    # model's drag is zero here) takes twice the time
    half = np.full((2, ad.TILTS_RAD.size), 0.5)
    tilted = d.check_run(row, table, scenario, half)
    assert tilted.tilt_factor == pytest.approx(0.5, rel=1e-9)
    assert tilted.tilted_deorbit_days == pytest.approx(
        (mid[0] + (440e3 - stop) / (0.5 * u * rate)) / d.DAY_S, rel=1e-6)
    assert tilted.model_deorbit_days == pytest.approx(expected_days, rel=1e-6)
    # no deorbit in the horizon: judged on the drop, which here agrees
    row["summary"] = {"deorbit_time_s": None}
    check = d.check_run(row, table, scenario)
    assert check.judged_on == "altitude drop over the horizon"
    assert abs(check.difference) < 1e-6 and check.holds
    assert check.final_altitude_km == pytest.approx(height[-1] / 1e3)


def test_largest_angle_is_not_folded():
    # a tumbling run's largest angle from the vertical reaches 179.8 deg: the report shows it,
    # not the 90 deg at which the tilt bound clips it
    scenario = load(d.SCENARIO, d.SETTINGS)
    radius = scenario.earth.equatorial_radius_m
    table = ad.RateTable(np.array([240e3, 460e3]), np.array([0.0]), np.full((2, 1), -0.05),
                         np.zeros((2, 1)), np.ones((2, 1)), np.zeros(2))
    records = _records(np.array([2500.0, 8000.0]), np.array([440e3, 439e3]),
                       np.array([1.0, 1.0]), radius, np.array([5000.0, 6000.0]))
    angle = d.ORBIT_FIELDS.index("angle_from_vertical_max_deg")
    records[0][angle], records[1][angle] = 12.0, 179.8
    check = d.check_run({"records": records, "summary": {}}, table, scenario)
    assert check.angle_max_deg == pytest.approx(179.8)


def test_ensemble_spread_and_the_one_second_runs():
    def row(label, days):
        return {"group": "ensemble", "label": label,
                "summary": {"deorbit_time_s": None if days is None else days * d.DAY_S}}

    rows = [row(f"ensemble, step 10 s, capture +{k} mm/s", days)
            for k, days in enumerate([110.0, 130.0, 120.0, None])]
    rows += [row("ensemble, step 1 s, capture +0 mm/s", 135.0)]
    spread = d.spread(rows[:4])
    assert spread.days == (110.0, 130.0, 120.0)
    assert (spread.median, spread.low, spread.high) == (120.0, 110.0, 130.0)
    text = d.ensemble_text(rows)
    assert "3 of 4 members" in text and "median 120.0 days" in text
    assert "0 of 1 inside the 10 s range" in text
    assert f"{d.EARLIER_ONE_SECOND_DAYS:g} days (outside" in text


@pytest.mark.slow
def test_quick_section_writes_its_report(tmp_path):
    path, rows, checks = d.run_section(tmp_path / "runs", tmp_path / "report", workers=0,
                                       quick=True, command="pytest")
    text = path.read_text()
    assert path.name == "DEORBIT.md" and "quick smoke run" in text
    assert (tmp_path / "report" / d.FIGURE_DIR / "deorbit.png").stat().st_size > 0
    assert len(rows) == 2 and all(row["error"] is None for row in rows)
    assert all(len(row["records"]) >= 2 for row in rows)
    assert all(check is not None and math.isfinite(check.difference) for check in checks)
    assert (tmp_path / "runs" / "deorbit" / d.ROWS_FILE).is_file()
    again, _, _ = d.run_section(tmp_path / "runs", tmp_path / "report", quick=True,
                                report_only=True, command="pytest --report-only")
    assert again.read_text().count("|") == text.count("|")


def test_end_state_of_a_tether_hanging_vertical():
    """Oracle: a rigid tether hanging along the local vertical of a circular orbit turns with
    it, at the orbital rate n (the initial state's own), and carries the gravity-gradient
    tension 3 n^2 L m_red (tests/test_tension_and_capture.py, 2 %); the stress is that tension
    over the wire's section pi d^2 / 4."""
    from edt_sim_ros.core.simulation import Simulation

    sim = Simulation(load("reference", ["model=dumbbell", "electro.enabled=false"]))
    end = d.end_state(sim)
    n = sim.orbit_rate_rad_s
    scenario = sim.scenario
    m_main, m_sub = scenario.main.mass_kg, scenario.sub.mass_kg
    m_red = m_main * m_sub / (m_main + m_sub)
    assert end["spin_rad_s"] == pytest.approx(n, rel=1e-6)
    assert end["tension_n"] == pytest.approx(3 * n ** 2 * scenario.tether.length_m * m_red,
                                             rel=0.02)
    area_m2 = math.pi * scenario.tether.diameter_m ** 2 / 4
    assert end["stress_pa"] == pytest.approx(end["tension_n"] / area_m2, rel=1e-12)


def test_load_text_gives_each_switchings_spin_and_stress():
    """Oracle: the rows' end states, written in the test: the range of each switching's."""
    rows = [{"switching": "always-on", "end_state": {"spin_rad_s": 0.19, "stress_pa": 2.3e10}},
            {"switching": "always-on", "end_state": {"spin_rad_s": 0.1, "stress_pa": 5e9}},
            {"switching": "current off", "end_state": {"spin_rad_s": 0.0011,
                                                       "stress_pa": 1e6}},
            {"switching": "damping law", "end_state": None}]
    text = d.load_text(rows)
    assert "always-on: 2 runs end spinning at 0.1-0.19 rad/s" in text
    assert "tension 5-23 GPa" in text
    assert "current off: 1 runs end spinning at 0.0011-0.0011 rad/s" in text
    assert "damping law" not in text.split(". A bare")[0]


def test_tilt_text_sets_the_aliased_runs_apart():
    """Oracle: the sampling theorem for the records' pitch differences (wrapped to half a turn):
    a tether turning by more than pi per control period (spin x period > pi) has an aliased H;
    the rows and checks are written in the test."""
    def check(difference):
        return d.Check(*([math.nan] * len(d.Check._fields)))._replace(
            angle_max_deg=180.0, tilted_difference=difference)

    rows = [{"label": "slow", "control_period_s": 10.0, "end_state": {"spin_rad_s": 0.19}},
            {"label": "fast", "control_period_s": 60.0, "end_state": {"spin_rad_s": 0.19}}]
    assert not d.aliased(rows[0]) and d.aliased(rows[1])
    text = d.tilt_text(rows, [check(0.05), check(-0.9)])
    assert "against the 1 runs that tumbled" in text and "+5.0 to +5.0 %" in text
    assert "tilted model of fast are wrong" in text
