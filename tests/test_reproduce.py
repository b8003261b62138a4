"""The paper's reproduction: the claims' judges on hand-built rows with known verdicts, and a
quick smoke run of the whole pipeline (every section, every sweep, the report).

Oracles: the verdict each hand-built table must get by the claim's own definition (written in
the test), and the files a report must have.
"""

import pytest

from edt_sim_ros.reproduce import claims as c
from edt_sim_ros.reproduce.claims import Results, Verdict
from edt_sim_ros.reproduce.report import reproduce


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


def test_figure_7_claim_separates_the_exact_and_the_uniform_dumbbell():
    def results(ancf, exact, uniform):
        return Results({"s41_models": (rows(
            {"label": "ancf", "libration_amplitude_max_deg": ancf},
            {"label": "dumbbell", "libration_amplitude_max_deg": exact},
            {"label": "dumbbell_uniform_load", "libration_amplitude_max_deg": uniform}), ".")})
    assert c.claim_2(results(3.9, 3.8, 3.0)).verdict is Verdict.HOLDS
    assert c.claim_2(results(3.77, 3.85, 3.03)).verdict is Verdict.INTERPRETATION
    assert c.claim_2(results(3.0, 3.85, 3.5)).verdict is Verdict.DOES_NOT_HOLD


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
    # claim 6: case 3 larger uncontrolled, cases 2 and 3 damp later than case 1 (orbit 3 vs 2)
    ordered = Results({
        "s43_case1_laws": (law_rows([2.3, 2.3, 2.3], None, growing, [1.2, 0.4, 0.4]), "."),
        "s43_case2_laws": (law_rows([4.6, 4.6, 4.6], None, growing, [2.4, 1.2, 0.8]), "."),
        "s43_case3_laws": (law_rows([3.8, 3.8, 3.8], None, growing, [2.0, 1.1, 0.7]), ".")})
    assert c.claim_6(ordered).verdict is Verdict.INTERPRETATION
    # all damp in the same orbit, but more is left after one orbit in cases 2 and 3
    finer = Results({
        "s43_case1_laws": (law_rows([2.3, 2.3, 2.3], None, growing, [1.2, 0.4, 0.4]), "."),
        "s43_case2_laws": (law_rows([4.6, 4.6, 4.6], None, growing, [2.4, 0.7, 0.5]), "."),
        "s43_case3_laws": (law_rows([3.8, 3.8, 3.8], None, growing, [2.0, 0.6, 0.5]), ".")})
    claim = c.claim_6(finer)
    assert claim.verdict is Verdict.INTERPRETATION and "left after one orbit" in claim.why
    reversed_order = Results({
        "s43_case1_laws": (law_rows([2.3, 2.3, 2.3], None, growing, [2.4, 1.2, 0.8]), "."),
        "s43_case2_laws": (law_rows([4.6, 4.6, 4.6], None, growing, [1.2, 0.4, 0.4]), "."),
        "s43_case3_laws": (law_rows([3.8, 3.8, 3.8], None, growing, [1.2, 0.4, 0.4]), ".")})
    assert c.claim_6(reversed_order).verdict is Verdict.DOES_NOT_HOLD


def test_oscillation_damping_orbit_and_bounded_readings():
    assert c.orbits_to_damp({"libration_oscillation_deg_per_orbit": [2.0, 0.9, 1.1, 0.5]}) == 4
    assert c.orbits_to_damp({"libration_oscillation_deg_per_orbit": [2.0, 1.5]}) is None
    summary = {"case1": {("main", "inertial"): 2.3, ("sub", "inertial"): 180.0},
               "case2": {("main", "inertial"): 4.6, ("sub", "inertial"): 60.0}}
    assert c.bounded_readings(summary) == [("main", "inertial")]


def test_a_section_not_run_is_reported_as_such():
    claims = c.judge(Results({}))
    assert [claim.number for claim in claims] == list(range(1, 8))
    assert all(claim.verdict is Verdict.NOT_RUN and "--section" in claim.why for claim in claims)


@pytest.mark.slow
def test_quick_reproduction_writes_the_report_with_every_claim_and_figure(tmp_path):
    """The whole pipeline in miniature (sweeps through the in-process loop, analysis, claims,
    figures, tables); every section's claims get a verdict other than 'not run'."""
    path, claims = reproduce(("4.1", "4.2", "4.3"), tmp_path / "runs", tmp_path / "report",
                             workers=0, quick=True, command="pytest")
    text = path.read_text()
    assert "quick smoke run" in text
    assert [claim.number for claim in claims] == list(range(1, 8))
    assert all(claim.verdict is not Verdict.NOT_RUN for claim in claims), claims
    for claim in claims:
        assert f"| {claim.number} | {claim.claim} |" in text
    figures = sorted(p.name for p in (tmp_path / "report" / "figures").glob("*.png"))
    for name in ("fig4_shape_ancf.png", "fig5_current.png", "fig7_libration_in_plane.png",
                 "fig9_current_mean_a.png", "fig11_current.png", "fig12_case1.png"):
        assert name in figures
    for figure in figures:
        assert f"figures/{figure}" in text
    tables = sorted(p.name for p in (tmp_path / "report" / "tables").glob("*.csv"))
    assert len(tables) == 9  # 1 + 2 + 6 sweeps
