"""./edt simulate: JSON summary, CSV trace, non-finite states (oracle: the issue's interface)."""

import csv
import json
import math
import subprocess

import pytest

from conftest import EDT, MECHANICS
from edt_sim_ros.core.errors import SimulationError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load

JSON_KEYS = {"sim_time_s", "wall_time_s", "steps", "libration_deg_max", "energy_rel_drift"}
TRACE_KEYS = {"t_s", "libration_rad", "libration_in_plane_rad", "libration_out_of_plane_rad",
              "energy_j"} | {f"{axis}_{body}_m" for axis in "xyz" for body in ("main", "sub")} | {
              f"v{axis}_{body}_mps" for axis in "xyz" for body in ("main", "sub")}


def edt(*args):
    return subprocess.run([EDT, *args], capture_output=True, text=True, timeout=300)


def test_json_summary_and_trace(tmp_path):
    trace = tmp_path / "trace.csv"
    result = edt("simulate", "reference", "--model", "dumbbell", "--duration-s", "100",
                 "--set", "initial.in_plane_offset_rad=0.1", "--set", MECHANICS[0], "--trace", str(trace),
                 "--sample-s", "10", "--json")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1
    summary = json.loads(lines[0])
    assert JSON_KEYS <= set(summary)
    assert summary["sim_time_s"] == pytest.approx(100.0)
    assert summary["steps"] == 100  # the dumbbell's 1 s automatic step
    assert summary["libration_deg_max"] == pytest.approx(math.degrees(0.1), rel=1e-3)
    with trace.open() as stream:
        rows = list(csv.DictReader(stream))
    assert TRACE_KEYS <= set(rows[0])
    assert [float(r["t_s"]) for r in rows] == pytest.approx([10.0 * i for i in range(11)])
    assert float(rows[0]["libration_in_plane_rad"]) == pytest.approx(0.1)


def test_orbits_option_runs_that_many_periods():
    result = edt("simulate", "reference", "--model", "dumbbell", "--orbits", "0.5", "--json")
    summary = json.loads(result.stdout)
    assert summary["sim_time_s"] == pytest.approx(summary["orbital_period_s"] / 2)


def test_unstable_step_stops_with_time_and_quantity_and_keeps_a_finite_state():
    sim = Simulation(load("reference", MECHANICS + ["tether.elements=10", "integrator.step_s=2.0",
                                         "integrator.allow_unstable_step=true",
                                         "integrator.max_strain=inf"]))  # the non-finite path
    with pytest.raises(SimulationError, match=r"node (position|velocity) turned non-finite .* t = "):
        sim.advance(2000.0)
    assert math.isfinite(sim.pos_eci_m.sum()) and math.isfinite(sim.vel_eci_m_s.sum())
    assert 0 < sim.time_s < 2000.0


def test_unstable_run_exits_1_without_traceback_and_closes_the_trace(tmp_path):
    trace = tmp_path / "trace.csv"
    result = edt("simulate", "reference", "--set", MECHANICS[0], "--set", "tether.elements=10",
                 "--set", "integrator.step_s=2.0", "--set", "integrator.allow_unstable_step=true",
                 "--set", "integrator.max_strain=inf", "--duration-s", "2000", "--trace", str(trace))
    assert result.returncode == 1
    assert "Traceback" not in result.stderr and "non-finite" in result.stderr
    rows = trace.read_text().strip().splitlines()
    assert rows[0].startswith("t_s,") and len(rows) > 2
    assert all("nan" not in row.lower() and "inf" not in row.lower() for row in rows[1:])


ELECTRO_TRACE_KEYS = {"current_a", "current_available_a", "force_x_n", "force_y_n", "force_z_n",
                      "switch"}
ELECTRO_JSON_KEYS = {"current_mean_a", "current_available_mean_a", "force_mean_n"}


@pytest.mark.parametrize("switch", ["on", "off"])
def test_switch_option_overrides_the_scenario_and_reaches_summary_and_trace(tmp_path, switch):
    """Oracle: the issue's interface; --switch wins over electro.switch set with --set."""
    trace = tmp_path / "trace.csv"
    opposite = "true" if switch == "off" else "false"
    result = edt("simulate", "reference", "--model", "dumbbell", "--duration-s", "20",
                 "--set", "electro.enabled=true", "--set", f"electro.switch={opposite}",
                 "--switch", switch, "--trace", str(trace), "--sample-s", "5", "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert ELECTRO_JSON_KEYS <= set(summary)
    assert summary["current_available_mean_a"] > 0.1
    with trace.open() as stream:
        rows = list(csv.DictReader(stream))
    assert ELECTRO_TRACE_KEYS <= set(rows[0]) and len(rows) == 5
    force = [float(rows[-1][f"force_{axis}_n"]) for axis in "xyz"]
    if switch == "on":
        assert summary["current_mean_a"] == summary["current_available_mean_a"]
        assert summary["force_mean_n"] > 0.01
        assert all(float(r["switch"]) == 1 for r in rows)
        assert float(rows[-1]["current_a"]) == float(rows[-1]["current_available_a"]) > 0
        assert math.hypot(*force) > 0.01
    else:
        assert summary["current_mean_a"] == 0 and summary["force_mean_n"] == 0
        assert all(float(r["switch"]) == 0 for r in rows)
        assert float(rows[-1]["current_a"]) == 0 and force == [0, 0, 0]


def test_switch_option_rejects_other_values():
    result = edt("simulate", "reference", "--switch", "closed")
    assert result.returncode == 2 and "invalid choice: 'closed'" in result.stderr


@pytest.mark.parametrize("args, words", [
    (["--controller", "nope"],
     "edt simulate: error: controller 'nope' is not a built-in law; known: on_off, passive"),
    (["--bag", "x.mcap"], "edt simulate: error: --bag needs --controller NAME"),
    (["--controller", "passive", "--switch", "on"],
     "edt simulate: error: --switch does not apply with --controller"),
])
def test_closed_loop_options_reject_bad_input_in_one_line(args, words):
    """Oracle: the issue's interface (an InputError is one line and exit status 2)."""
    result = edt("simulate", "reference", *args)
    assert result.returncode == 2
    assert result.stderr.startswith(words) and result.stderr.strip().count("\n") == 0
