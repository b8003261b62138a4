"""Bad input never costs a traceback: property-based tests of the scenario loader, the ``--set``
parser and the command line's number types (oracle: the contract of ``InputError``).

The only outcomes allowed: a valid Scenario (finite, physically sensible), or the project's own
InputError whose message is one line naming where (the file or the --set) and what is allowed.
Examples per run (derandomized, so CI is reproducible): 400 trees + 200 byte strings + 100
non-UTF-8 texts + 50 deep nestings + 300 override lists + 3 x 150 command-line numbers = 1,500.
The tree and override strategies write mostly plausible values, so that more than a third of
their examples are valid scenarios and the promises of a returned scenario are checked; every
key that is positive by its physics refuses 0 and negatives (a list of the test's own).
"""

import argparse
import math
import re
import subprocess
import sys

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import scenario_leaves
from edt_sim_ros.cli.options import non_negative_float, positive_float, whole_number
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.scenario import (CAPTURE_NODES, DUMBBELL_LOADS, FIELD_MODELS,
                                       GA_LORENTZ_FORCE_AT, GA_MAX_STEP_ORBIT_FRACTION,
                                       INTEGRATOR_METHODS, MIN_ALTITUDE_M, MODELS, SPEED_FRAMES,
                                       STEP_CONTROLS, Scenario)
from edt_sim_ros.core.scenario_loader import (INFINITE_ALLOWED, ancf_stable_step_s,
                                              load_scenario, orbital_period_s)


def fuzz(examples):
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


DEFAULTS = dict(scenario_leaves(Scenario()))
KEYS = sorted(DEFAULTS)
SECTIONS = sorted({key.split(".")[0] for key in KEYS})
# A message must say what is allowed (or what the file must be)
ALLOWED = re.compile(r"must|expected|allowed|not valid YAML|not a text file|cannot read")

SPECIAL_TEXT = ["ancf", "dumbbell", "rk4", "generalized_alpha", "main", "sub", "middle",
                "inertial", "relative", "exact",
                "linearised", "2024-01-01T00:00:00Z", "2024-13-01T00:00:00Z",
                "9999-12-31T23:59:59+00:00", "0001-01-01T00:00:00+01:00", ".inf", "-.inf",
                ".nan", "nan", "inf", "1e999", "-1e999", "131e9", "1_000", "0x10", "", " ",
                "a\nb", "\x00", "true", "null", "~", "[1, 2", "{a: 1}"]
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(),
    st.integers(min_value=-10 ** 400, max_value=10 ** 400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-320, 5e-324, 1e308, -1e308, 1e-3, 2.0, 1e5, 1e7, 4.5e5]),
    st.text(max_size=20), st.sampled_from(SPECIAL_TEXT))
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(st.text(max_size=8) | st.integers(), inner, max_size=3),
                      max_leaves=8)


# Physics, not the loader's table (core/scenario_loader.py VALIDATORS): the keys whose value
# has no meaning at zero or below (masses, lengths, material constants, step sizes, counts) and
# those that may be zero but not negative (a damping, a time, a speed, a resistance).
POSITIVE_ONLY = [
    "earth.gravitational_constant_m3_kg_s2", "earth.mass_kg", "earth.equatorial_radius_m",
    "tether.length_m", "tether.diameter_m", "tether.density_kg_m3", "tether.youngs_modulus_pa",
    "tether.elements", "tether.gauss_points", "main.mass_kg", "sub.mass_kg", "orbit.altitude_m",
    "integrator.stability_fraction", "integrator.dumbbell_step_s",
    "integrator.generalized_alpha_step_s", "integrator.newton_tolerance_m",
    "integrator.max_newton_iterations", "integrator.max_strain", "integrator.step_tolerance_m",
    "integrator.min_step_s", "capture.mass_kg",
    "electro.conductivity_s_m", "electro.electron_density_m3", "electro.ion_mass_kg",
    "electro.oml_steps"]
NON_NEGATIVE = [
    "tether.damping_s", "integrator.step_s", "integrator.spectral_radius",
    "integrator.constraint_rate_rad_s", "capture.time_s", "capture.speed_mps",
    "electro.cathode_drop_v", "electro.emitter_impedance_ohm", "electro.update_period_s"]
# The text keys that take one of a few words, and epochs inside IGRF-13
CHOICES = {"model": MODELS, "integrator.method": INTEGRATOR_METHODS,
           "integrator.generalized_alpha_lorentz_force_at": GA_LORENTZ_FORCE_AT,
           "integrator.step_control": STEP_CONTROLS,
           "capture.node": CAPTURE_NODES, "capture.speed_frame": SPEED_FRAMES,
           "electro.field_model": FIELD_MODELS, "electro.dumbbell_load": DUMBBELL_LOADS,
           "electro.epoch": ("2024-01-01T00:00:00Z", "2016-07-01T12:30:00+02:00",
                             "2023-12-31T23:59:59Z")}


def plausible(key):
    """Values a user would write for ``key``: one of its words, either boolean, or its default
    scaled by a modest factor or with its sign flipped (0 or a small value when the default is
    0); mostly valid, some not alone (a negative mass) or once combined (a step beyond RK4's
    limit, a fraction above 1)."""
    default = DEFAULTS[key]
    if key in CHOICES:
        return st.sampled_from(CHOICES[key])
    if isinstance(default, bool):
        return st.booleans()
    if isinstance(default, str):
        return st.text(max_size=20)
    if isinstance(default, int):
        return st.sampled_from([0.5, 1.0, 1.5, 2.0]).map(lambda f: max(1, round(default * f)))
    if default == 0.0:
        return st.sampled_from([0.0, 0.01, 0.1])
    return st.sampled_from([0.5, 0.8, 1.0, 1.25, 2.0, -1.0]).map(lambda f: default * f)


def valid_share(results):
    """The fraction of fuzz examples that loaded (not an InputError)."""
    return sum(result is not None for result in results) / len(results)


@st.composite
def scenario_trees(draw):
    """Real keys with a plausible value (seven in eight), else a random value or sub-tree; in
    one tree in five an unknown key, a wrong section shape or a non-string key."""
    tree = {}
    for key in draw(st.lists(st.sampled_from(KEYS), max_size=6, unique=True)):
        value = draw(values if draw(st.integers(0, 7)) == 7 else plausible(key))
        *sections, leaf = key.split(".")
        node = tree
        for section in sections:
            node = node.setdefault(section, {})
        node[leaf] = value
    if draw(st.integers(0, 4)) == 4:  # an unknown key, or a whole section replaced
        where = draw(st.sampled_from(SECTIONS) | st.text(max_size=6) | st.integers())
        tree[where] = draw(values)
    return tree


def accepted_or_one_line_error(call, where):
    """Run ``call``: a Scenario, or an InputError of one line naming ``where``; else fail."""
    try:
        result = call()
    except InputError as error:
        message = str(error)
        assert "\n" not in message and "\r" not in message, message
        assert where in message, message
        assert ALLOWED.search(message), message
        return None
    assert isinstance(result, Scenario)
    assert_physically_sensible(result)
    return result


def assert_physically_sensible(scenario):
    """What the loader promises of every scenario it returns."""
    for key, value in scenario_leaves(scenario):
        assert type(value) is type(DEFAULTS[key]), (key, value)
        if isinstance(value, float):
            assert math.isfinite(value) or (key in INFINITE_ALLOWED and value == math.inf)
        if key in POSITIVE_ONLY:
            assert value > 0, (key, value)
        if key in NON_NEGATIVE:
            assert value >= 0, (key, value)
    assert scenario.orbit.altitude_m >= MIN_ALTITUDE_M
    assert scenario.orbit.altitude_m > scenario.tether.length_m
    assert scenario.capture.node in CAPTURE_NODES
    integrator = scenario.integrator
    rk4_limited = integrator.method == "rk4" and not integrator.allow_unstable_step
    if scenario.model == "ancf" and rk4_limited:
        limit = ancf_stable_step_s(scenario.tether)
        assert limit is not None and integrator.step_s <= limit
    if scenario.model == "ancf" and integrator.method == "generalized_alpha":
        period = orbital_period_s(scenario)
        step = integrator.step_s or integrator.generalized_alpha_step_s
        assert period is None or step <= GA_MAX_STEP_ORBIT_FRACTION * period


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz") / "scenario.yaml"


def load_bytes(scratch, data, overrides=()):
    scratch.write_bytes(data)
    return accepted_or_one_line_error(lambda: load_scenario(scratch, overrides), str(scratch))


def test_random_scenario_trees_give_a_scenario_or_one_line(scratch):
    """400 trees; at least a third of them must be valid scenarios, so that what the loader
    promises of a scenario it returns is checked often (measured 2026-12-18: 50 %)."""
    results = []

    @fuzz(400)
    @given(tree=scenario_trees())
    def check(tree):
        text = yaml.safe_dump(tree, allow_unicode=True)
        results.append(load_bytes(scratch, text.encode()))
    check()
    assert valid_share(results) > 1 / 3


NEGATIVES = ["-1", "-1e-300", "-1e300"]


@pytest.mark.parametrize("key, value", [(key, value) for key in POSITIVE_ONLY
                                        for value in ["0"] + NEGATIVES]
                         + [(key, value) for key in NON_NEGATIVE for value in NEGATIVES])
def test_positive_only_keys_refuse_zero_and_negatives_in_one_line(key, value):
    override = f"{key}={value}"
    with pytest.raises(InputError) as error:
        load_scenario(None, [override])
    message = str(error.value)
    assert message.startswith(f"--set {override}: {key} = "), message
    assert "must" in message and "\n" not in message, message


def test_the_tree_strategy_reaches_valid_scenarios_too(scratch):
    """The defaults dumped and read back are the defaults (the property is not all errors)."""
    tree = {}
    for key, value in DEFAULTS.items():
        section, leaf = key.rsplit(".", 1) if "." in key else (None, key)
        (tree.setdefault(section, {}) if section else tree)[leaf] = value
    assert load_bytes(scratch, yaml.safe_dump(tree).encode()) == Scenario()


YAMLISH = st.text(alphabet=":-[]{}&*!|>'\"%@`#?,. \n\t\r\\0123456789abeflnrstux_", max_size=80)


@fuzz(200)
@given(data=st.binary(max_size=300) | YAMLISH.map(str.encode)
       | st.sampled_from([b"", b"\n", b"\xef\xbb\xbf", b"\x00", b"\xff\xfe\x00\x01",
                          b"tether: [1, 2\n", b"tether:\n  length_m: 1\n length_m: 2\n",
                          b"a: &a [*a]\n", b"tether: &t {length_m: *t}\n",
                          b"orbit:\n  altitude_m: 2024-13-01\n", b"!!python/object:os.system\n",
                          b"model: !!binary AAAA\n", b"tether:\n  elements: !!int x\n",
                          b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"]))
def test_binary_and_yaml_garbage_give_one_line(scratch, data):
    load_bytes(scratch, data)


@fuzz(100)
@given(text=st.text(min_size=1, max_size=40),
       codec=st.sampled_from(["utf-16", "utf-32", "latin-1", "cp1252", "shift_jis"]))
def test_non_utf8_files_give_one_line(scratch, text, codec):
    load_bytes(scratch, f"description: {text}\n".encode(codec, errors="replace"))


@fuzz(50)
@given(depth=st.integers(1, 1_500), kind=st.sampled_from(["[", "{a: ", "- ", "block"]))
def test_deep_nesting_gives_a_scenario_or_one_line(scratch, depth, kind):
    if kind == "block":
        text = "".join(f"{'  ' * i}k{i}:\n" for i in range(min(depth, 400)))
    elif kind == "- ":
        text = "- " * depth + "1\n"
    else:
        text = "tether: " + kind * depth + "1" + ("]" if kind == "[" else "}") * depth + "\n"
    load_bytes(scratch, text.encode())


override_values = st.one_of(
    st.sampled_from(SPECIAL_TEXT), st.text(max_size=20),
    st.integers(min_value=-10 ** 400, max_value=10 ** 400).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(1, 1500).map(lambda n: "[" * n), values.map(lambda v: yaml.safe_dump(v)))
garbage_overrides = st.tuples(st.sampled_from(KEYS) | st.text(max_size=12),
                              st.sampled_from(["=", "", "==", " = "]),
                              override_values).map("".join)


def as_text(value):
    """What a user types after ``key=``: YAML's words for booleans, Python's repr for floats
    (1e-06: the loader reads YAML 1.1's dotless exponents as numbers), the rest as is."""
    return {True: "true", False: "false"}.get(value, value) if isinstance(value, bool) else (
        repr(value) if isinstance(value, float) else str(value))


plausible_overrides = st.sampled_from(KEYS).flatmap(
    lambda key: plausible(key).map(lambda value: f"{key}={as_text(value)}"))
# Seven in eight a plausible key=value, else garbage
overrides = st.integers(0, 7).flatmap(
    lambda n: garbage_overrides if n == 7 else plausible_overrides)


def test_random_overrides_give_a_scenario_or_one_line():
    """300 lists of overrides; at least a third must give a valid scenario (measured
    2026-12-18: 62 %)."""
    results = []

    @fuzz(300)
    @given(settings_=st.lists(overrides, min_size=1, max_size=4))
    def check(settings_):
        results.append(accepted_or_one_line_error(lambda: load_scenario(None, settings_),
                                                  "--set "))
    check()
    assert valid_share(results) > 1 / 3


numbers = st.one_of(st.text(max_size=30), st.floats().map(repr), st.integers().map(str),
                    st.text(alphabet="0123456789", min_size=4000, max_size=5000),  # > int digits
                    st.sampled_from(["nan", "inf", "-inf", "1e999", "0", "-0", "0x1", " 5 ",
                                     "1_000", "\n", "", "5\n6", "٣"]))


@pytest.mark.parametrize("name, kind, holds", [
    ("positive_float", positive_float, lambda v: math.isfinite(v) and v > 0),
    ("non_negative_float", non_negative_float, lambda v: math.isfinite(v) and v >= 0),
    ("whole_number(0, 1024)", whole_number(0, 1024),
     lambda v: isinstance(v, int) and 0 <= v <= 1024),
])
def test_command_line_numbers_accept_or_refuse_in_one_line(name, kind, holds):
    @fuzz(150)
    @given(text=numbers)
    def check(text):
        try:
            value = kind(text)
        except argparse.ArgumentTypeError as error:
            message = str(error)
            assert "\n" not in message and "must be" in message, message
            assert len(message) < 200, message
            return
        assert holds(value), (name, text, value)
    check()


@pytest.mark.parametrize("content, words", [
    (b"\x89PNG\r\n\x1a\n\x00\xff\xfe binary", ["not a text file: byte 0x89 at offset 0 is not UTF-8"]),
    (b"tether: [1, 2\n", ["not valid YAML at line 2, column 1", "expected ',' or ']'",
                          "from line 1, column 9"]),
])
def test_command_line_bad_file_exits_2_with_one_line(tmp_path, content, words):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    result = subprocess.run([sys.executable, "-m", "edt_sim_ros.cli.main", "simulate", str(path),
                             "--duration-s", "1"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.endswith("\n") and result.stderr.count("\n") == 1, result.stderr
    assert result.stderr.startswith(f"edt simulate: error: {path}: ")
    for word in words:
        assert word in result.stderr
