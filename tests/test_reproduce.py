"""The paper's reproduction: the claims' judges on hand-built rows with known verdicts, and a
quick smoke run of the whole pipeline (every section, every sweep, the report).

Oracles: the verdict each hand-built table must get by the claim's own definition (written in
the test), and the files a report must have.
"""

import numpy as np
import pytest

from edt_sim_ros.reproduce import claims as c
from edt_sim_ros.reproduce.claims import Results, Verdict
from edt_sim_ros.reproduce.report import reproduce


#: the claims, in order (claim 2 is two lines: the ordering of Fig. 7 and its stated cause)
NUMBERS = ["1", "2a", "2b", "3", "4", "5", "6"]


def rows(*items):
    return [{"status": "ok", **item} for item in items]


def test_length_claim_holds_only_when_the_force_outgrows_the_current():
    grows = Results({"s42_length": (rows(
        {"tether.length_m": 5000.0, "current_mean_a": 0.2, "force_mean_n": 0.03},
        {"tether.length_m": 10000.0, "current_mean_a": 0.5, "force_mean_n": 0.12},
        {"tether.length_m": 20000.0, "current_mean_a": 0.8, "force_mean_n": 0.37}), ".")})
    assert c.claim_3(grows).verdict is Verdict.HOLDS  # x1.6 current, x3.1 force
    slower = Results({"s42_length": (rows(
        {"tether.length_m": 5000.0, "current_mean_a": 0.2, "force_mean_n": 0.03},
        {"tether.length_m": 10000.0, "current_mean_a": 0.5, "force_mean_n": 0.12},
        {"tether.length_m": 20000.0, "current_mean_a": 1.0, "force_mean_n": 0.20}), ".")})
    assert c.claim_3(slower).verdict is Verdict.DOES_NOT_HOLD  # x2 current, x1.67 force


def test_mean_current_claim_uses_its_five_percent_definition():
    def results(rod_a):
        return Results({"s41_models": (rows({"label": "ancf", "current_mean_a": 1.0},
                                            {"label": "dumbbell", "current_mean_a": rod_a}), ".")})
    assert c.claim_1(results(1.04)).verdict is Verdict.HOLDS
    assert c.claim_1(results(1.10)).verdict is Verdict.DOES_NOT_HOLD


def test_figure_7_claim_is_two_lines_the_ordering_and_its_cause():
    def results(ancf, exact, uniform):
        return Results({"s41_models": (rows(
            {"label": "ancf", "libration_amplitude_max_deg": ancf},
            {"label": "dumbbell", "libration_amplitude_max_deg": exact},
            {"label": "dumbbell_uniform_load", "libration_amplitude_max_deg": uniform}), ".")})
    # the flexible tether librates more than both dumbbells: both lines hold
    assert c.claim_2a(results(3.9, 3.8, 3.0)).verdict is Verdict.HOLDS
    assert c.claim_2b(results(3.9, 3.8, 3.0)).verdict is Verdict.HOLDS
    # what the reproduction found: larger than the uniform-load dumbbell, not the exact one
    assert c.claim_2a(results(6.09, 6.23, 4.87)).verdict is Verdict.HOLDS
    claim = c.claim_2b(results(6.09, 6.23, 4.87))
    assert claim.verdict is Verdict.DOES_NOT_HOLD and "uniform" in claim.why
    # below both: neither line holds
    assert c.claim_2a(results(3.0, 3.85, 3.5)).verdict is Verdict.DOES_NOT_HOLD
    assert c.claim_2b(results(3.0, 3.85, 3.5)).verdict is Verdict.DOES_NOT_HOLD


class CurrentSeries:
    """What reduced_current reads of a RunSeries: its length and current_a."""

    def __init__(self, current_a):
        self.current_a = current_a

    def __len__(self):
        return len(self.current_a)


class SeriesResults(Results):
    """Results whose bags are made-up current series: {(model, diameter): current array}."""

    def __init__(self, sweeps, currents):
        super().__init__(sweeps)
        self.currents = currents

    def series(self, name, row):
        return CurrentSeries(self.currents[(row["model"], row["tether.diameter_m"])])


def diameter_results(ancf_currents, rod_currents, means=(0.5, 1.3, 2.1)):
    diameters = (0.0005, 0.001, 0.0015)
    table = rows(*[{"model": m, "tether.diameter_m": d, "current_mean_a": i}
                   for m in ("ancf", "dumbbell") for d, i in zip(diameters, means)])
    currents = {}
    for d, a, b in zip(diameters, ancf_currents, rod_currents):
        currents[("ancf", d)], currents[("dumbbell", d)] = np.array(a), np.array(b)
    return SeriesResults({"s42_diameter": (table, ".")}, currents)


def test_reduced_current_and_claim_4_on_made_up_currents():
    """Oracle: the definitions. A shortfall is 1 - I_ancf / I_rod at the same sample (the first
    sample left out), counted when > 1 %."""
    same = [[0.0, 1.0, 1.0, 1.0, 1.0]] * 3
    dip = [[0.0, 1.0, 0.95, 0.97, 1.0]]  # 5 % and 3 % short at two of four samples
    results = diameter_results(same[:2] + dip, same)
    assert c.reduced_current(results, 0.0005) == (0.0, 0.0)
    largest, fraction = c.reduced_current(results, 0.0015)
    assert largest == pytest.approx(0.05) and fraction == pytest.approx(0.5)
    assert c.claim_4(results).verdict is Verdict.HOLDS
    assert c.claim_4(diameter_results(same, same)).verdict is Verdict.DOES_NOT_HOLD
    # short by 0.5 % at most: no interval of reduced current (the threshold is 1 %)
    slight = [[0.0, 1.0, 0.995, 1.0, 1.0]]
    assert c.reduced_current(diameter_results(same[:2] + slight, same), 0.0015)[1] == 0.0
    assert c.claim_4(diameter_results(same[:2] + slight, same)).verdict is Verdict.DOES_NOT_HOLD
    # the current does not grow with the diameter
    assert c.claim_4(diameter_results(same[:2] + dip, same, means=(0.5, 1.3, 1.2))).verdict \
        is Verdict.DOES_NOT_HOLD


def test_readings_summary_keeps_ok_rows_per_case():
    table = rows({"capture.node": "main", "capture.speed_frame": "inertial",
                  "libration_amplitude_max_deg": 2.3},
                 {"capture.node": "sub", "capture.speed_frame": "inertial",
                  "libration_amplitude_max_deg": 180.0})
    table.append({"status": "error", "capture.node": "sub", "capture.speed_frame": "relative",
                  "libration_amplitude_max_deg": None})
    summary = c.readings_summary(Results({"s43_case1_readings": (table, ".")}))
    assert summary == {"case1": {("main", "inertial"): 2.3, ("sub", "inertial"): 180.0}}
    assert c.bounded_readings(summary) == [("main", "inertial")]


def law_rows(passive, on_off_settle, on_off_oscillation, best_oscillation):
    return rows(
        {"controller": "passive", "libration_amplitude_deg_per_orbit": passive,
         "libration_amplitude_max_deg": max(passive), "settle_time_s": None,
         "libration_oscillation_deg_per_orbit": passive},
        {"controller": "on_off", "libration_amplitude_deg_per_orbit": [5.0, 3.0, 0.8],
         "libration_amplitude_max_deg": 5.0, "settle_time_s": on_off_settle,
         "libration_oscillation_deg_per_orbit": on_off_oscillation},
        {"controller": "energy_rate", "libration_amplitude_deg_per_orbit": [2.3, 2.1, 2.0],
         "libration_amplitude_max_deg": 2.3, "settle_time_s": None,
         "libration_oscillation_deg_per_orbit": best_oscillation})


def every_case(*args):
    return Results({f"s43_{case}_laws": (law_rows(*args), ".") for case in c.CASES})


def test_capture_claims_follow_their_definitions():
    damped, growing, best = [2.0, 1.0, 0.5], [8.0, 9.0, 8.5], [1.2, 0.4, 0.4]
    # the on-off law settles, constant without current: the claim holds as stated
    assert c.claim_5(every_case([2.3, 2.3, 2.31], 9000.0, damped, best)).verdict is Verdict.HOLDS
    # the angle never settles but the oscillation about the mean does: an interpretation
    assert c.claim_5(every_case([2.3, 2.3, 2.3], None, damped, best)).verdict \
        is Verdict.INTERPRETATION
    # the on-off law neither settles nor damps (what always-on does): does not hold, whatever
    # the best law achieves
    claim = c.claim_5(every_case([2.3, 2.3, 2.3], None, growing, best))
    assert claim.verdict is Verdict.DOES_NOT_HOLD and "energy_rate: the angle" in claim.why
    # the uncontrolled amplitude drifts by more than 10 %: does not hold
    assert c.claim_5(every_case([2.0, 2.5, 3.0], 9000.0, damped, best)).verdict \
        is Verdict.DOES_NOT_HOLD


def six_rows(amplitudes, settle):
    """Section 4.3's law tables with passive amplitudes and on_off settle times per case."""
    return Results({f"s43_{case}_laws": (rows(
        {"controller": "passive", "libration_amplitude_max_deg": a},
        {"controller": "on_off", "settle_time_s": t}), ".")
        for case, a, t in zip(c.CASES, amplitudes, settle)})


def test_claim_6_needs_case_3_above_cases_1_and_2_and_the_papers_law_to_settle():
    # what the reproduction found: Case 3 below Case 2; the paper's law never settles
    claim = c.claim_6(six_rows([2.38, 4.75, 3.92], [None, None, None]))
    assert claim.verdict is Verdict.DOES_NOT_HOLD and "2.00 times" in claim.why
    # the amplitudes ordered, the paper's law never settling: the settling cannot be judged
    assert c.claim_6(six_rows([2.4, 2.5, 3.9], [None, 9000.0, None])).verdict \
        is Verdict.UNJUDGED
    # ordered amplitudes, Cases 2 and 3 settle later: holds; Case 2 earlier: does not
    assert c.claim_6(six_rows([2.4, 2.5, 3.9], [5000.0, 9000.0, 8000.0])).verdict \
        is Verdict.HOLDS
    assert c.claim_6(six_rows([2.4, 2.5, 3.9], [5000.0, 4000.0, 8000.0])).verdict \
        is Verdict.DOES_NOT_HOLD


def test_oscillation_damping_orbit_and_bounded_readings():
    assert c.orbits_to_damp({"libration_oscillation_deg_per_orbit": [2.0, 0.9, 1.1, 0.5]}) == 4
    assert c.orbits_to_damp({"libration_oscillation_deg_per_orbit": [2.0, 1.5]}) is None
    summary = {"case1": {("main", "inertial"): 2.3, ("sub", "inertial"): 180.0},
               "case2": {("main", "inertial"): 4.6, ("sub", "inertial"): 60.0}}
    assert c.bounded_readings(summary) == [("main", "inertial")]


def test_a_section_not_run_is_reported_as_such():
    claims = c.judge(Results({}))
    assert [claim.number for claim in claims] == NUMBERS
    assert all(claim.verdict is Verdict.NOT_RUN and "--section" in claim.why for claim in claims)


@pytest.mark.slow
def test_quick_reproduction_writes_the_report_with_every_claim_and_figure(tmp_path):
    """The whole pipeline in miniature (sweeps through the in-process loop, analysis, claims,
    figures, tables); every section's claims get a verdict other than 'not run'."""
    path, claims = reproduce(("4.1", "4.2", "4.3", "price"), tmp_path / "runs",
                             tmp_path / "report",
                             workers=0, quick=True, command="pytest")
    text = path.read_text()
    assert "quick smoke run" in text
    assert [claim.number for claim in claims] == NUMBERS
    assert all(claim.verdict is not Verdict.NOT_RUN for claim in claims), claims
    for claim in claims:
        assert f"| {claim.number} | {claim.claim} |" in text
    figures = sorted(p.name for p in (tmp_path / "report" / "figures").glob("*.png"))
    for name in ("fig4_shape_ancf.png", "fig5_current.png", "fig7_libration_in_plane.png",
                 "fig9_current_mean_a.png", "fig11_current.png", "fig12_case1.png",
                 "price_of_a_quiet_tether.png"):
        assert name in figures
    for figure in figures:
        assert f"figures/{figure}" in text
    tables = sorted(p.name for p in (tmp_path / "report" / "tables").glob("*.csv"))
    assert len(tables) == 9  # 1 + 2 + 6 sweeps


def price_rows(law, setting, rates, angles):
    from edt_sim_ros.reproduce.price import PriceRow
    return [PriceRow(case, "ancf", law, setting, rate, angle, [2.0, 1.0], True, 0.1, "")
            for case, rate, angle in zip(c.CASES, rates, angles)]


def test_fastest_deorbit_under_an_angle_takes_the_slowest_case_of_laws_that_hold_it_in_all():
    from edt_sim_ros.reproduce.price import fastest_under
    table = (price_rows("always_on", "", [335.0, 332.0, 334.0], [13.8, 16.1, 15.3])
             + price_rows("modulator", "base_fraction=0.1", [28.0, 27.9, 28.5], [0.8, 0.9, 0.95])
             + price_rows("modulator", "base_fraction=0.2", [57.0, 56.0, 58.0], [1.6, 0.9, 1.2]))
    assert fastest_under(table, 1.0) == (27.9, ("modulator", "base_fraction=0.1"))
    assert fastest_under(table, 2.0) == (56.0, ("modulator", "base_fraction=0.2"))
    assert fastest_under(table, 20.0) == (332.0, ("always_on", ""))
    assert fastest_under(table, 0.5) is None
    # a run that stopped on an error does not count
    broken = table[:3] + [table[3]._replace(error="strain")] + table[4:6]
    assert fastest_under(broken, 1.0) is None


def test_price_summary_of_a_made_up_run():
    """Oracle: a circular orbit shrinking at c (v = sqrt(mu / r): the osculating a is r), a
    sine angle three times larger in the first two orbits, an energy falling by e per orbit,
    sampled every 5 s for 3.5 orbits."""
    from edt_sim_ros.analysis.metrics import MU_M3_S2
    from edt_sim_ros.reproduce.driver import LawRun
    from edt_sim_ros.reproduce.price import summarise
    r0, sink, period = 6.828e6, 0.02, 5612.0
    t = np.arange(0.0, 3.5 * period, 5.0)
    r = r0 - sink * t
    phase = 2 * np.pi * t / period  # the angle the orbits are counted by
    r_eci = np.column_stack((r * np.cos(phase), r * np.sin(phase), 0 * t))
    speed = np.sqrt(MU_M3_S2 / r)
    v_eci = np.column_stack((-speed * np.sin(phase), speed * np.cos(phase), 0 * t))
    angle = np.radians(0.5 + 0.3 * np.sin(2 * np.pi * t / 3000.0)) * (1 + 2 * (t < 2 * period))
    ends = np.zeros((t.size, 2, 3))
    run = LawRun(t, r_eci, v_eci, angle, 0 * t, 0 * t, 1e-9 * np.exp(-t / period),
                 np.full(t.size, 0.25), ends, ends, "")
    s = summarise(run)
    assert len(s["energy_per_orbit"]) == 3
    ratios = np.array(s["energy_per_orbit"][1:]) / np.array(s["energy_per_orbit"][:-1])
    np.testing.assert_allclose(ratios, np.exp(-1.0), rtol=1e-3)
    assert s["angle_max_from_orbit_3_deg"] == pytest.approx(0.8, rel=1e-3)  # 2.4 before
    assert s["deorbit_rate_m_per_orbit"] == pytest.approx(sink * period, rel=2e-3)
    assert s["duty"] == pytest.approx(0.25)


class MadeUpSeries:
    """What equilibrium_tilt reads of a RunSeries (its arrays and length)."""

    def __init__(self, **arrays):
        self.__dict__.update(arrays)

    def __len__(self):
        return len(self.t_s)


class TiltResults(Results):
    """Results with one made-up run: its series given."""

    def __init__(self, series):
        super().__init__({"s43_case1_laws": ([], ".")})
        self._made_up = series

    def series(self, name, row):
        return self._made_up


def test_equilibrium_tilt_of_a_made_up_dumbbell_run():
    """Oracle: sin 2 theta_eq = 2 Q / (3 I n^2) (MODEL.md) for a dumbbell held along the
    vertical, I = sum m |r - r_G|^2, Q = tau . h_hat = Q0 (1 + 0.3 sin(2 pi t / 3000 s)):
    the mean Q, the spectrum's strongest period 3000 s, std Q / mean Q = 0.3 / sqrt 2."""
    from edt_sim_ros.scenarios import load
    scenario = load("case1", ["model=dumbbell", "capture.node=main"])
    m_main = scenario.main.mass_kg + scenario.capture.mass_kg
    m_sub, length = scenario.sub.mass_kg, scenario.tether.length_m
    radius, n = 6.83e6, 1.1195e-3
    t = np.arange(0.0, 30000.0, 10.0)
    phase = n * t
    r_hat = np.column_stack((np.cos(phase), np.sin(phase), 0 * t))
    r_com = radius * r_hat
    v_com = radius * n * np.column_stack((-np.sin(phase), np.cos(phase), 0 * t))
    d_main, d_sub = length * m_sub / (m_main + m_sub), length * m_main / (m_main + m_sub)
    nodes = np.stack((r_com + d_main * r_hat, r_com - d_sub * r_hat), axis=1)
    inertia = m_main * d_main ** 2 + m_sub * d_sub ** 2
    q0 = 0.2 * 1.5 * inertia * n ** 2  # 2 Q / (3 I n^2) = 0.2
    q = q0 * (1 + 0.3 * np.sin(2 * np.pi * t / 3000.0))
    series = MadeUpSeries(t_s=t, in_plane_rad=np.full(t.size, -0.1), nodes_eci_m=nodes,
                          r_com_eci_m=r_com, v_com_eci_mps=v_com,
                          torque_closed_eci_nm=np.column_stack((0 * t, 0 * t, q)))
    tilt = c.equilibrium_tilt(TiltResults(series), "s43_case1_laws", {}, scenario)
    assert tilt.predicted_deg == pytest.approx(-np.degrees(0.5 * np.arcsin(0.2)), rel=1e-9)
    assert tilt.measured_deg == pytest.approx(np.degrees(-0.1), rel=1e-12)
    assert tilt.moment_periods_s[0] == pytest.approx(3000.0, rel=1e-9)
    assert tilt.moment_variation == pytest.approx(0.3 / np.sqrt(2), rel=1e-3)


@pytest.mark.slow
def test_the_batch_on_two_workers_gives_the_rows_and_series_of_the_batch_in_this_process(
        tmp_path):
    """Oracle: the same tasks one after the other in this process (the runs are deterministic).
    The batch submits every sweep run and every price run at once, the longest first; each row
    must land in its own sweep's table at its own place, each price row at its study index,
    and each run's series file must hold the series of the same run made in this process."""
    from edt_sim_ros.analysis.series_file import read_series
    from edt_sim_ros.reproduce.batch import run_batch
    from edt_sim_ros.reproduce.price import study_runs
    timing_keys = {"wall_time_s", "real_time_factor", "worker"}
    sections = ("4.1", "price")
    serial, serial_price, _ = run_batch(sections, tmp_path / "serial", workers=0, quick=True)
    dask, dask_price, timing = run_batch(sections, tmp_path / "dask", workers=2, quick=True)
    assert timing.tasks == 3 + len(study_runs(quick=True)) and timing.cpu_s > 0
    assert set(dask) == {"s41_models"}
    rows, serial_rows = dask["s41_models"][0], serial["s41_models"][0]
    assert [r["label"] for r in rows] == ["ancf", "dumbbell", "dumbbell_uniform_load"]
    for row, expected in zip(rows, serial_rows):
        assert row["status"] == "ok"
        assert ({k: v for k, v in row.items() if k not in timing_keys}
                == {k: v for k, v in expected.items() if k not in timing_keys})
        a = read_series(dask["s41_models"][1] / row["bag"])
        b = read_series(serial["s41_models"][1] / expected["bag"])
        assert np.array_equal(a.paper_rad, b.paper_rad) and np.array_equal(a.nodes_eci_m,
                                                                            b.nodes_eci_m)
    assert dask_price == serial_price
    assert [(r["law"], r["setting"]) for r in dask_price] == [
        (law, " ".join(f"{k}={v:g}" for k, v in params.items()))
        for _, _, law, params, _, _ in study_runs(quick=True)]
    assert (tmp_path / "dask" / "s41_models" / "table.csv").is_file()
    assert (tmp_path / "dask" / "price" / "rows.jsonl").read_text() == (
        tmp_path / "serial" / "price" / "rows.jsonl").read_text()
