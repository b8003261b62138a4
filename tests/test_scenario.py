"""Scenario files: strict loading, overrides, clear errors, shipped files (oracle: the schema)."""

import dataclasses
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import EDT, scenario_leaves
from edt_sim_ros.core.electrodynamics import lorentz_state
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.rk4 import stable_step_kelvin_voigt
from edt_sim_ros.core.scenario import Scenario
from edt_sim_ros.core.run import run
from edt_sim_ros.core.scenario_loader import load_scenario, scenario_to_dict
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load, shipped_names

DATA = Path(__file__).parent / "data"




def _flatten(tree, prefix=""):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _flatten(value, prefix + key + ".")
        else:
            yield prefix + key


def test_every_option_file_sets_every_key_and_runs():
    path = DATA / "every_option.yaml"
    assert set(_flatten(yaml.safe_load(path.read_text()))) == {key for key, _ in scenario_leaves(Scenario())}
    scenario = load_scenario(path)
    assert scenario.tether.elements == 8 and scenario.capture.speed_frame == "relative"
    sim = Simulation(scenario)
    sim.advance(10.0)
    assert not sim.capture_pending


@pytest.mark.parametrize("name", ["reference", "case1", "case2", "case3", "deorbit2027"])
def test_shipped_scenarios_load_and_step(name):
    assert name in shipped_names()
    sim = Simulation(load(name))
    sim.advance(5.0)
    assert sim.time_s == pytest.approx(5.0)
    assert sim.electro_enabled and sim.switch_closed  # the paper's systems carry a current
    assert sim.current_a > 0.1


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
    ("tether.length_m=500000", ["orbit.altitude_m", "tether.length_m"]),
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


def test_electro_defaults_are_model_md_choices_and_the_kernel_defaults():
    """Oracle: MODEL.md's choices, as electrodynamics.py and oml.py also spell them."""
    from edt_sim_ros.core import electrodynamics as ed
    from edt_sim_ros.core import oml
    from edt_sim_ros.core.scenario import DUMBBELL_LOADS, FIELD_MODELS, Electro

    assert Scenario().electro == Electro() and Electro().enabled is True  # an EDT simulator
    electro = load("reference").electro
    assert electro == Electro()  # the paper's reference system: every default
    assert electro.switch is True
    assert electro.epoch == ed.DEFAULT_EPOCH == "2024-01-01T00:00:00Z"
    assert electro.conductivity_s_m == oml.ALUMINIUM_CONDUCTIVITY_S_M == 3.5e7
    assert electro.electron_density_m3 == ed.DEFAULT_ELECTRON_DENSITY_M3 == 1e11
    assert electro.ion_mass_kg == oml.ION_MASS_O_PLUS_KG == 2.6567e-26
    assert (electro.cathode_drop_v, electro.emitter_impedance_ohm) == (0.0, 0.0)
    assert electro.update_period_s == 0.0
    assert electro.oml_steps == ed.DEFAULT_OML_STEPS
    assert set(FIELD_MODELS) == set(ed.FIELD_MODELS) and electro.field_model == "linearised"
    assert set(DUMBBELL_LOADS) == set(ed.DUMBBELL_LOADS) and electro.dumbbell_load == "exact"


@pytest.mark.parametrize("override, words", [
    ("electro.epoch=2024-13-01T00:00:00Z", ["electro.epoch", "ISO-8601", "time zone"]),
    ("electro.epoch=2024-01-01T00:00:00", ["electro.epoch", "time zone"]),
    ("electro.epoch=yesterday", ["electro.epoch", "'yesterday'", "ISO-8601"]),
    ("electro.epoch=1850-01-01T00:00:00Z", ["electro.epoch", "IGRF-13", "1900.0 to 2025.0"]),
    ("electro.update_period_s=-1", ["electro.update_period_s", "must be >= 0"]),
    ("electro.electron_density_m3=0", ["electro.electron_density_m3", "must be > 0"]),
    ("electro.field_model=dipole", ["electro.field_model", "linearised, midpoints"]),
    ("electro.oml_steps=0", ["electro.oml_steps", "must be in [1, 100000]"]),
    ("electro.switch=closed", ["electro.switch", "true or false"]),
    ("electro.enable=true", ["unknown key 'electro.enable'", "enabled"]),
])
def test_bad_electro_values_name_the_key(override, words):
    with pytest.raises(InputError) as error:
        load("reference", [override])
    for word in words:
        assert word in str(error.value)


def test_epoch_may_be_an_unquoted_yaml_timestamp_or_carry_an_offset(tmp_path):
    """Oracle: frames.parse_epoch (an offset is converted to UTC by the electrodynamics)."""
    path = tmp_path / "epoch.yaml"
    path.write_text("electro:\n  enabled: true\n  epoch: 2024-06-01T12:00:00Z\n")
    assert load_scenario(path).electro.epoch == "2024-06-01T12:00:00+00:00"
    scenario = load("reference", ["electro.epoch=2024-06-01T14:00:00+02:00",
                                  "electro.enabled=true", "model=dumbbell"])
    from edt_sim_ros.core.frames import gmst_rad, parse_epoch
    sim = Simulation(scenario)
    assert sim.electrodynamics.gmst_epoch_rad == pytest.approx(
        gmst_rad(parse_epoch("2024-06-01T12:00:00Z")), abs=1e-12)


def test_electrodynamics_is_on_by_default_and_every_summary_says_whether_it_was():
    """Oracle: the schema (Electro.enabled defaults to true) and RunSummary.electro_enabled."""
    assert load_scenario(None).electro.enabled is True
    shipped = {name: load(name).electro.enabled for name in shipped_names()}
    assert all(shipped.values()), shipped
    coupled = run(Simulation(load_scenario(None, ["model=dumbbell"])), 5.0)
    assert coupled.electro_enabled is True and coupled.current_mean_a > 0.1
    alone = run(Simulation(load_scenario(None, ["model=dumbbell", "electro.enabled=false"])), 5.0)
    assert alone.electro_enabled is False and alone.current_mean_a == 0.0
    assert dataclasses.asdict(alone)["electro_enabled"] is False  # what --json and the node print


@pytest.mark.parametrize("how", ["--set inf", "--set .inf", "file .inf"])
def test_ion_mass_may_be_inf_and_then_no_ions_are_collected(tmp_path, how):
    """Oracle: OML with mu_i = 0 (MODEL.md, oml.py): where Phi < 0 the tether collects ions,
    dI/ds = -mu_i k_e sqrt|Phi| < 0 for O+; with m_i = inf, dI/ds = 0 there exactly.

    A cathode drop of 300 V pulls Phi below zero on the lower third of the reference tether
    (s_B near 6.6 km at t = 0); with O+ the current falls there by about 1e-4 A per element.
    """
    emitter = ["electro.cathode_drop_v=300"]
    if how == "file .inf":
        path = tmp_path / "no_ions.yaml"
        path.write_text("electro:\n  enabled: true\n  ion_mass_kg: .inf\n  cathode_drop_v: 300.0\n")
        scenario = load_scenario(path)
    else:
        scenario = load("reference", emitter + [f"electro.ion_mass_kg={how.split()[1]}"])
    assert scenario.electro.ion_mass_kg == math.inf
    dumped = tmp_path / "dumped.yaml"  # as a bag's metadata stores the scenario
    dumped.write_text(yaml.safe_dump(scenario_to_dict(scenario)))
    assert load_scenario(dumped) == scenario

    def profile(sim):
        state = lorentz_state(sim.electrodynamics, sim.pos_eci_m, sim.vel_eci_m_s, sim.time_s)
        negative = (state.phi_node_v[:-1] < 0) & (state.phi_node_v[1:] < 0)
        assert negative.sum() >= 4 and state.current_mean_a > 0.1
        return np.diff(state.i_node_a)[negative]

    with_ions = Simulation(load("reference", emitter))
    assert (profile(with_ions) < -1e-5).all()  # O+: ion collection lowers the current
    without = Simulation(scenario)
    np.testing.assert_array_equal(profile(without), 0.0)
    without.advance(5.0)
    np.testing.assert_array_equal(profile(without), 0.0)
    assert without.current_a > 0.1


@pytest.mark.parametrize("override, words", [
    ("electro.ion_mass_kg=-inf", ["electro.ion_mass_kg", "-inf", "finite number or +inf"]),
    ("electro.ion_mass_kg=nan", ["electro.ion_mass_kg", "nan", "finite number or +inf"]),
    ("electro.ion_mass_kg=0", ["electro.ion_mass_kg", "must be > 0"]),
    ("electro.conductivity_s_m=inf", ["electro.conductivity_s_m", "inf", "a finite number"]),
    ("tether.length_m=.inf", ["tether.length_m", "inf", "a finite number"]),
])
def test_only_the_ion_mass_may_be_infinite(override, words):
    with pytest.raises(InputError) as error:
        load("reference", [override])
    for word in words:
        assert word in str(error.value)
    if not override.startswith("electro.ion_mass_kg"):
        assert "+inf" not in str(error.value)


# Physical sense, refused at load time in one line (issue 10).  The expected messages are
# written out: they are the user's documentation of what is allowed.
@pytest.mark.parametrize("overrides, message", [
    (["tether.length_m=500000"],
     "--set tether.length_m=500000: orbit.altitude_m = 450000 must exceed tether.length_m = "
     "500000 (the sub-satellite hangs below the main satellite and must stay above the Earth's "
     "surface)"),
    (["orbit.altitude_m=0"],
     "--set orbit.altitude_m=0: orbit.altitude_m = 0.0: must be >= 100000 (the Karman line: "
     "below it the orbit decays within a revolution)"),
    (["orbit.altitude_m=-7e6"],
     "--set orbit.altitude_m=-7e6: orbit.altitude_m = -7000000.0: must be >= 100000 (the Karman "
     "line: below it the orbit decays within a revolution)"),
    (["tether.length_m=1000", "orbit.altitude_m=99999"],
     "--set orbit.altitude_m=99999: orbit.altitude_m = 99999.0: must be >= 100000 (the Karman "
     "line: below it the orbit decays within a revolution)"),
    (["capture.node=2"],
     "--set capture.node=2: capture.node = 2: must be a string"),
    (["capture.node=middle"],
     "--set capture.node=middle: capture.node = 'middle': must be one of main, sub"),
    (["tether.elements=10", "integrator.step_s=2.0"],
     "--set integrator.step_s=2.0: integrator.step_s = 2 s exceeds RK4's stability limit "
     "0.0897928 s for this ANCF tether: it must be <= the limit, or 0 for the automatic one "
     "(or set integrator.allow_unstable_step: true for a stability study)"),
    (["tether.youngs_modulus_pa=1e300"],
     "--set tether.youngs_modulus_pa=1e300: the ANCF tether's stiffest frequency sqrt(12 E / rho)"
     " / (L / N) (tether.youngs_modulus_pa, density_kg_m3, length_m, elements, damping_s) gives "
     "no usable RK4 step: choose values with a finite positive stability limit"),
])
def test_physically_impossible_scenarios_are_refused_in_one_line(overrides, message):
    with pytest.raises(InputError) as error:
        load("reference", overrides)
    assert str(error.value) == message


def test_a_step_beyond_the_stability_limit_is_refused_unless_a_study_asks_for_it():
    """Oracle: RK4's stability limit for the stiffest element, sqrt(12 E / rho) / l_e with
    alpha = 0.01 s (rk4.stable_step_kelvin_voigt, itself tested against RK4's stability
    polynomial); a step at the limit is accepted, one 1 % above it refused unless
    integrator.allow_unstable_step, the dumbbell has no limit."""
    limit = stable_step_kelvin_voigt(math.sqrt(12 * 131e9 / 1450) / 1000.0, 0.01, 1.0)
    assert load("reference", ["tether.elements=10", f"integrator.step_s={limit!r}"])
    with pytest.raises(InputError, match="exceeds RK4's stability limit"):
        load("reference", ["tether.elements=10", f"integrator.step_s={1.01 * limit!r}"])
    assert load("reference", ["tether.elements=10", f"integrator.step_s={1.01 * limit!r}",
                              "integrator.allow_unstable_step=true"]).integrator.step_s > limit
    assert load("reference", ["model=dumbbell", "integrator.step_s=2.0"]).integrator.step_s == 2.0


def test_a_binary_or_broken_file_is_one_line_with_where_and_what(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_bytes(b"tether:\n  length_m: \xff\n")
    with pytest.raises(InputError) as error:
        load_scenario(path)
    assert str(error.value) == (f"{path}: not a text file: byte 0xff at offset 20 is not UTF-8 "
                                "(a scenario file is UTF-8 YAML)")
    path.write_text("tether: [1, 2\n")
    with pytest.raises(InputError) as error:
        load_scenario(path)
    assert str(error.value) == (f"{path}: not valid YAML at line 2, column 1: expected ',' or "
                                "']', but got '<stream end>' (while parsing a flow sequence from "
                                "line 1, column 9)")
