"""Scenario files: strict loading, overrides, clear errors, shipped files (oracle: the schema)."""

import dataclasses
import subprocess
from pathlib import Path

import pytest
import yaml

from conftest import EDT
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.scenario import Scenario
from edt_sim_ros.core.scenario_loader import load_scenario
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load, shipped_names

DATA = Path(__file__).parent / "data"


def _keys(instance, prefix=""):
    for f in dataclasses.fields(instance):
        value = getattr(instance, f.name)
        if dataclasses.is_dataclass(value):
            yield from _keys(value, prefix + f.name + ".")
        else:
            yield prefix + f.name


def _flatten(tree, prefix=""):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _flatten(value, prefix + key + ".")
        else:
            yield prefix + key


def test_every_option_file_sets_every_key_and_runs():
    path = DATA / "every_option.yaml"
    assert set(_flatten(yaml.safe_load(path.read_text()))) == set(_keys(Scenario()))
    scenario = load_scenario(path)
    assert scenario.tether.elements == 8 and scenario.capture.speed_frame == "relative"
    sim = Simulation(scenario)
    sim.advance(10.0)
    assert not sim.capture_pending


@pytest.mark.parametrize("name", ["reference", "case1", "case2", "case3"])
def test_shipped_scenarios_load_and_step(name):
    assert name in shipped_names()
    sim = Simulation(load(name))
    sim.advance(5.0)
    assert sim.time_s == pytest.approx(5.0)


def test_shipped_cases_follow_the_paper_table_2():
    cases = {name: load(name) for name in ("case1", "case2", "case3")}
    table = {"case1": (50.0, 7800.0), "case2": (100.0, 7800.0), "case3": (50.0, 7900.0)}
    for name, scenario in cases.items():
        assert (scenario.capture.mass_kg, scenario.capture.speed_mps) == table[name]
        assert scenario.tether.diameter_m == 1e-3 and scenario.capture.enabled


def test_overrides_layer_on_top_and_read_numbers_like_yaml():
    scenario = load("reference", ["tether.length_m=5000", "tether.youngs_modulus_pa=131e9",
                                  "tether.slack=false", "model=dumbbell"])
    assert scenario.tether.length_m == 5000.0
    assert scenario.tether.youngs_modulus_pa == 131e9
    assert scenario.tether.slack is False and scenario.model == "dumbbell"


@pytest.mark.parametrize("override, words", [
    ("tether.lenght_m=5", ["unknown key 'tether.lenght_m'", "length_m"]),
    ("tether.length_m=-5", ["tether.length_m", "-5", "must be > 0"]),
    ("tether.elements=abc", ["tether.elements", "'abc'", "whole number"]),
    ("tether.slack=3", ["tether.slack", "true or false"]),
    ("model=rigid", ["model", "'rigid'", "ancf, dumbbell"]),
    ("capture.node=middle", ["capture.node", "main, sub"]),
    ("orbit.altitude_m=5000", ["orbit.altitude_m", "tether.length_m"]),
    ("tether=3", ["'tether' must be a section"]),
    ("nonsense", ["expected section.key=value"]),
])
def test_bad_overrides_name_the_field_the_value_and_what_is_allowed(override, words):
    with pytest.raises(InputError) as error:
        load("reference", [override])
    message = str(error.value)
    assert f"--set {override}" in message
    for word in words:
        assert word in message


def test_bad_file_names_the_file(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("tether:\n  length_m: -1\n")
    with pytest.raises(InputError, match=r"bad\.yaml: tether\.length_m = -1\.0: must be > 0"):
        load_scenario(path)
    path.write_text("tether: [1, 2\n")
    with pytest.raises(InputError, match="not valid YAML"):
        load_scenario(path)
    with pytest.raises(InputError, match="neither a file nor a shipped scenario"):
        load("no_such_scenario")


def test_command_line_reports_bad_input_in_one_line_with_exit_2():
    result = subprocess.run([EDT, "simulate", "reference", "--set", "tether.length_m=-5"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip().count("\n") == 0
    assert "tether.length_m = -5.0: must be > 0" in result.stderr
