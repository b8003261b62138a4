"""Bad input never costs a traceback: property-based tests of the scenario loader, the ``--set``
parser and the command line's number types (oracle: the contract of ``InputError``).

The only outcomes allowed: a valid Scenario (finite, physically sensible), or the project's own
InputError whose message is one line naming where (the file or the --set) and what is allowed.
Examples per run (derandomized, so CI is reproducible): 400 trees + 200 byte strings + 100
non-UTF-8 texts + 50 deep nestings + 300 override lists + 3 x 150 command-line numbers = 1,500.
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
from edt_sim_ros.core.scenario import (CAPTURE_NODES, GA_MAX_STEP_ORBIT_FRACTION,
                                       MIN_ALTITUDE_M, Scenario)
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


@st.composite
def scenario_trees(draw):
    """Mostly real keys with their default, a random value or a random sub-tree; some unknown
    keys, wrong section shapes and non-string keys."""
    tree = {}
    for key in draw(st.lists(st.sampled_from(KEYS), max_size=6, unique=True)):
        value = draw(st.one_of(st.just(DEFAULTS[key]), values))
        *sections, leaf = key.split(".")
        node = tree
        for section in sections:
            node = node.setdefault(section, {})
        node[leaf] = value
    if draw(st.integers(0, 3)) == 0:  # an unknown key, or a whole section replaced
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


@fuzz(400)
@given(tree=scenario_trees())
def test_random_scenario_trees_give_a_scenario_or_one_line(scratch, tree):
    text = yaml.safe_dump(tree, allow_unicode=True)
    load_bytes(scratch, text.encode())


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
overrides = st.tuples(st.sampled_from(KEYS) | st.text(max_size=12),
                      st.sampled_from(["=", "", "==", " = "]), override_values).map("".join)


@fuzz(300)
@given(settings_=st.lists(overrides, min_size=1, max_size=4))
def test_random_overrides_give_a_scenario_or_one_line(settings_):
    accepted_or_one_line_error(lambda: load_scenario(None, settings_), "--set ")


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
