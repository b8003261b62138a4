"""Plug-in controllers (issue 11, "Controllers"): laws from files and entry points, with parameters.

Oracles:

- a law whose switch sequence follows from its parameter alone (tests/data/closed_before_law.py:
  closed iff time_s < until_s), run by ``./edt simulate --controller FILE.py:Class
  --controller-param``, its bag read back by the independent rosbags AnyReader;
- a tiny separately "installed" package (a dist-info folder with entry_points.txt on PYTHONPATH,
  written here) whose law ``./edt`` must find by name, through importlib.metadata;
- the laws' own signatures and docstrings (``inspect``) for what ``./edt controllers`` lists and
  what the ROS parameters carry, read back from a bare rclpy node (parameter_overrides and
  ``--ros-args -p``; ROS_DOMAIN_ID 190-191);
- the issue's interface for bad input: one line on stderr, exit status 2.
"""

import inspect
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import rclpy
from rcl_interfaces.msg import ParameterType
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader

from conftest import EDT
from edt_controller_ros import plugins
from edt_controller_ros.errors import LawError
from edt_controller_ros.laws import LAWS, EnergyRateLaw
from edt_controller_ros.ros_parameters import declare_law_parameters, law_for_node
from edt_msgs_py.topics import SWITCH_STATE
from edt_sim_ros.cli.controllers import controller_ros_args, ros_value
from edt_sim_ros.cli.main import main as edt_main
from edt_sim_ros.core.errors import InputError

ROOT = Path(__file__).resolve().parent.parent
LAW_FILE = ROOT / "tests" / "data" / "closed_before_law.py"
SPEC = f"{LAW_FILE}:ClosedBefore"
SCENARIO = ["case1", "--set", "tether.elements=4"]
DURATION_S = 10
DOMAIN_IDS = (190, 191)  # 192: the graph run below


def edt(*args, env=None):
    return subprocess.run([EDT, *args], capture_output=True, text=True, timeout=300,
                          env=env, cwd=ROOT)


def bag_bools(bag, topic):
    """[(log time s, data), ...] of a std_msgs/Bool topic, decoded by rosbags."""
    with AnyReader([Path(bag)]) as reader:
        connections = [c for c in reader.connections
                       if c.topic.lstrip("/") == topic.name.lstrip("/")]
        return [(t * 1e-9, reader.deserialize(raw, c.msgtype).data)
                for c, t, raw in reader.messages(connections)]


@pytest.mark.parametrize("verb, until_s", [("simulate", 3.5), ("simulate", 7.0),
                                           pytest.param("run", 3.5, marks=pytest.mark.graph)])
def test_law_file_parameter_sets_the_recorded_switch(tmp_path, verb, until_s):
    """In-process (simulate) and through the graph (run: the generic controller node, the
    parameter a ROS parameter; ROS_DOMAIN_ID 192)."""
    bag = tmp_path / "run.mcap"
    result = edt(verb, *SCENARIO, "--duration-s", str(DURATION_S), "--controller", SPEC,
                 "--controller-param", f"until_s={until_s}", "--bag", str(bag), "--json",
                 env=dict(os.environ, ROS_DOMAIN_ID="192"))
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["controller"] == SPEC
    # the switch applied over the period before each state: open before the first command, then
    # the law's answer to the state one period earlier
    applied = bag_bools(bag, SWITCH_STATE)
    assert [t for t, _ in applied] == pytest.approx(range(DURATION_S + 1))
    assert [on for _, on in applied] == [False] + [t - 1 < until_s
                                                   for t in range(1, DURATION_S + 1)]
    closed_s = sum(1 for t in range(DURATION_S) if t < until_s)
    assert summary["switch_on_fraction"] == pytest.approx(closed_s / DURATION_S)


PLUGIN_LAW = '''
class ClosedFrom:
    """Closed from from_s on.

    Parameters
    ----------
    from_s : float
        Simulated time from which the circuit is closed, s (>= 0).
    """

    def __init__(self, from_s=1.0):
        self.from_s = from_s

    def command(self, state):
        return state.time_s >= self.from_s
'''


@pytest.fixture
def plugin_env(tmp_path):
    """The environment of ./edt with a package ``edt-demo-laws`` installed: law ``closed_from``."""
    site = tmp_path / "site"
    (site / "edt_demo_laws").mkdir(parents=True)
    (site / "edt_demo_laws" / "__init__.py").write_text("")
    (site / "edt_demo_laws" / "laws.py").write_text(PLUGIN_LAW)
    info = site / "edt_demo_laws-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: edt-demo-laws\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[edt_controller_ros.laws]\nclosed_from = edt_demo_laws.laws:ClosedFrom\n")
    return dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(site)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])))


def test_a_separately_installed_law_is_found_by_name(plugin_env):
    listed = edt("controllers", "--json", env=plugin_env)
    assert listed.returncode == 0, listed.stderr
    laws = {law["name"]: law for law in json.loads(listed.stdout)}
    assert laws["closed_from"]["distribution"] == "edt-demo-laws"
    assert laws["closed_from"]["parameters"] == [{
        "name": "from_s", "type": "float", "default": 1.0, "units": "s", "constraint": ">= 0",
        "description": "Simulated time from which the circuit is closed, s (>= 0)."}]
    result = edt("simulate", *SCENARIO, "--duration-s", str(DURATION_S), "--controller",
                 "closed_from", "--controller-param", "from_s=6", "--json", env=plugin_env)
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["controller"] == "closed_from"
    # closed over the periods that start at t = 6, 7, 8, 9 s
    assert summary["switch_on_fraction"] == pytest.approx(4 / DURATION_S)
    without = edt("controllers", "closed_from")  # not installed here
    assert without.returncode == 2 and "'closed_from' is not a built-in law" in without.stderr


def test_built_in_laws_are_registered_in_the_entry_point_group():
    registered = plugins.registered_laws()
    assert list(registered)[:len(LAWS)] == list(LAWS)
    for name, cls in LAWS.items():
        assert registered[name].load() is cls


BAD = {
    "syntax.py": "class Broken(:\n    pass\n",
    "raises.py": "raise RuntimeError('no hardware here')\n",
}


@pytest.mark.parametrize("spec, params, words", [
    ("nope", [], "controller 'nope' is not a built-in law; known: on_off, passive, always_on"),
    ("{tmp}/missing.py:Law", [], "missing.py: no such file"),
    ("{tmp}/syntax.py:Broken", [], "syntax.py:1: syntax error"),
    ("{tmp}/raises.py:Law", [], "raises.py: importing it failed: RuntimeError: no hardware here"),
    (f"{LAW_FILE}:Absent", [], "no 'Absent' in it; its classes: ClosedBefore, NoCommand, "
                               "ClosedEvery"),
    (f"{LAW_FILE}:NoCommand", [], "NoCommand is not a law class"),
    ("law.py", [], "a law file is given as path/to/file.py:ClassName"),
    (SPEC, ["until=3"], "no parameter 'until'; it takes: until_s"),
    (SPEC, ["until_s=soon"], "until_s = 'soon': expected a float (a number)"),
    (SPEC, ["until_s=true"], "until_s = True: expected a float"),
    (SPEC, ["until_s=-1"], "until_s = -1.0: must be >= 0 s"),
    (f"{LAW_FILE}:ClosedEvery", ["period=true"], "period = True: expected an int (a whole"),
    (f"{LAW_FILE}:ClosedEvery", ["period=2.0"], "period = 2.0: expected an int (a whole"),
    (f"{LAW_FILE}:ClosedEvery", ["period=0"], "period = 0: must be >= 1"),
    (SPEC, ["until_s"], "'until_s': expected NAME=VALUE"),
    ("energy_rate", ["inertia_kg_m2=0"], "inertia_kg_m2 = 0.0: must be > 0 kg m^2"),
    ("energy_rate", ["dwell_s=[1"], "dwell_s = '[1': not a YAML value"),
    ("energy_rate", ["dwell_s=.inf"],
     "EnergyRateLaw rejected its parameters: dwell_s = inf: must be a finite number >= 0"),
])
def test_bad_specs_and_params_are_one_line_and_exit_2(tmp_path, capsys, spec, params, words):
    for name, text in BAD.items():
        (tmp_path / name).write_text(text)
    spec = spec.format(tmp=tmp_path)
    args = ["simulate", "case1", "--duration-s", "1", "--controller", spec]
    for item in params:
        args += ["--controller-param", item]
    assert edt_main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("edt simulate: error: ") and err.count("\n") == 1, err
    assert words in err


def test_bad_param_through_the_front_door():
    result = edt("simulate", "case1", "--controller", "energy_rate", "--controller-param",
                 "dwell_s=abc")
    assert result.returncode == 2
    assert result.stderr == ("edt simulate: error: --controller-param of EnergyRateLaw: "
                             "dwell_s = 'abc': expected a float (a number)\n")
    alone = edt("simulate", "case1", "--controller-param", "dwell_s=1")
    assert alone.returncode == 2 and "--controller-param needs --controller" in alone.stderr


@pytest.fixture
def ros_context():
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_IDS[0])
    yield context
    rclpy.try_shutdown(context=context)


#: the first sentence of each parameter's entry in EnergyRateLaw's docstring, copied from it
ENERGY_RATE_DESCRIPTIONS = {
    "dwell_s": "Least time between two changes of the switch, s (>= 0; 0: it may change every "
               "control period).",
    "energy_floor_s2": "Libration energy per unit inertia H, 1/s^2 (>= 0), below which the "
                       "circuit stays closed whatever sigma (deorbit priority); 0 disables it.",
    "inertia_kg_m2": "Moment of inertia of the tether system about G, normal to the line, "
                     "kg m^2 (> 0); None: the held-period term is left out (module docstring, "
                     "\"Sampled switching\").",
}


@pytest.mark.graph
def test_declare_law_parameters_round_trip(ros_context):
    node = Node("energy_rate_test", context=ros_context, parameter_overrides=[
        Parameter("dwell_s", value=20), Parameter("energy_floor_s2", value=1e-9)])
    try:
        kwargs = declare_law_parameters(node, EnergyRateLaw)
        assert kwargs == {"dwell_s": 20.0, "energy_floor_s2": 1e-9, "inertia_kg_m2": None}
        assert type(kwargs["dwell_s"]) is float  # an int given for a float parameter
        for name in inspect.signature(EnergyRateLaw).parameters:
            described = node.describe_parameter(name)
            assert described.type == ParameterType.PARAMETER_DOUBLE
            assert described.read_only
            assert described.description == ENERGY_RATE_DESCRIPTIONS[name]
        assert node.get_parameter("dwell_s").value == 20.0
        assert node.get_parameter("energy_floor_s2").value == 1e-9
        ranges = node.describe_parameter("dwell_s").floating_point_range
        assert (ranges[0].from_value, ranges[0].to_value) == (0.0, math.inf)
        assert "units: kg m^2; > 0" in node.describe_parameter("inertia_kg_m2") \
            .additional_constraints
        assert not node.set_parameters([Parameter("dwell_s", value=1.0)])[0].successful
        law = EnergyRateLaw(**kwargs)
        assert (law.dwell_s, law.energy_floor_s2, law.inertia_kg_m2) == (20.0, 1e-9, None)
    finally:
        node.destroy_node()


@pytest.mark.parametrize("override, words", [
    (Parameter("dwell_s", value="abc"), "dwell_s = 'abc': expected a float (a number)"),
    (Parameter("dwell_s", value=True), "dwell_s = True: expected a float"),
    (Parameter("dwell_s", value=-2.0), "dwell_s = -2.0: must be >= 0 s"),
    (Parameter("inertia_kg_m2", value="big"), "expected a float (a number) or unset"),
])
@pytest.mark.graph
def test_declare_law_parameters_rejects_a_wrong_type_in_one_line(ros_context, override, words):
    node = Node("energy_rate_bad", context=ros_context, parameter_overrides=[override])
    try:
        with pytest.raises(LawError) as raised:
            declare_law_parameters(node, EnergyRateLaw)
        message = str(raised.value)
        assert message.startswith("node energy_rate_bad (EnergyRateLaw): ") and words in message
        assert "\n" not in message
    finally:
        node.destroy_node()


@pytest.mark.graph
def test_generic_controller_reads_law_and_its_parameters_from_ros_args():
    """``controller --ros-args -p law:=FILE.py:Class -p until_s:=3``, as ros2 run passes them."""
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_IDS[1],
               args=["controller", "--ros-args", "-p", f"law:={SPEC}", "-p", "until_s:=3"])
    node = Node("edt_controller", context=context)
    try:
        law = law_for_node(node)
        assert type(law).__name__ == "ClosedBefore" and law.until_s == 3.0
        assert node.get_parameter("law").value == SPEC
        assert node.describe_parameter("until_s").description == \
            "Simulated time before which the circuit is closed, s (>= 0)."
        object_law = EnergyRateLaw()
        assert law_for_node(node, object_law) is object_law  # an object runs as it is
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


@pytest.mark.graph
def test_generic_controller_without_a_law_says_how_to_give_one(ros_context):
    node = Node("edt_controller", context=ros_context)
    try:
        with pytest.raises(LawError, match=r"no law given; set -p law:=NAME"):
            law_for_node(node)
    finally:
        node.destroy_node()


def test_controllers_lists_every_built_in_law_with_its_parameters():
    listed = edt("controllers", "--json")
    assert listed.returncode == 0, listed.stderr
    laws = {law["name"]: law for law in json.loads(listed.stdout)}
    assert set(LAWS) <= set(laws)
    for name, cls in LAWS.items():
        law = laws[name]
        assert law["target"] == f"{cls.__module__}:{cls.__name__}" and not law["error"]
        assert law["doc"] == cls.__doc__.strip().splitlines()[0]
        signature = inspect.signature(cls).parameters
        assert [p["name"] for p in law["parameters"]] == list(signature)
        assert [p["default"] for p in law["parameters"]] == [p.default for p in signature.values()]
    assert {p["name"]: p["description"] for p in laws["energy_rate"]["parameters"]} == \
        ENERGY_RATE_DESCRIPTIONS
    text = edt("controllers")
    assert text.returncode == 0
    for name in LAWS:
        assert f"\n{name}  (" in "\n" + text.stdout
    for name in inspect.signature(EnergyRateLaw).parameters:
        assert f"--controller-param {name}=" in text.stdout


def test_example_law_of_the_readme_runs_with_its_parameter():
    example = ROOT / "examples" / "calm_on_off.py"
    law = plugins.build_law(f"{example}:CalmOnOff", ["max_libration_deg=10"])
    assert law.max_libration_rad == pytest.approx(math.radians(10))
    with pytest.raises(LawError, match="max_libration_deg = nan: must be >= 0 deg"):
        plugins.build_law(f"{example}:CalmOnOff", ["max_libration_deg=.nan"])
    assert sys.modules[type(law).__module__].__file__ == str(example)


@pytest.mark.parametrize("spec, params, expected", [
    ("energy_rate", ["dwell_s=20", "inertia_kg_m2=1e5"],
     {"dwell_s": 20.0, "energy_floor_s2": 0.0, "inertia_kg_m2": 1e5}),
    ("energy_rate", ["dwell_s=.inf"], None),
    ("tests/data/closed_before_law.py:ClosedBefore", ["until_s=.inf"], {"until_s": math.inf}),
])
@pytest.mark.graph
def test_controller_ros_args_give_the_generic_controller_the_same_law(monkeypatch, spec, params,
                                                                     expected):
    """What ``./edt run`` would pass the ``controller`` executable, read back by rclpy."""
    monkeypatch.chdir(ROOT)  # the law file's relative path is relative to here
    if expected is None:  # the law's own check runs before any process would start
        with pytest.raises(InputError, match="rejected its parameters: dwell_s = inf: must be "
                                             "a finite number >= 0"):
            controller_ros_args(spec, params)
        return
    ros_args = controller_ros_args(spec, params)
    assert ros_args[:2] == ["-p", f"law:={ROOT / spec}" if spec.endswith("Before") else
                            f"law:={spec}"]
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_IDS[1], args=["controller", "--ros-args",
                                                               *ros_args])
    node = Node("edt_controller", context=context)
    try:
        law = law_for_node(node)
        assert {name: getattr(law, name) for name in expected} == expected
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


@pytest.mark.graph
@pytest.mark.parametrize("value", [True, False, 3, -2, 2.5, 1e-9, math.inf, -math.inf, math.nan,
                                   "20", "true", "a b", "1e-3", ""])
def test_ros_value_reads_back_as_the_same_value_and_type(value):
    """Oracle: rcl's own parser of ``--ros-args -p name:=value``."""
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_IDS[1],
               args=["x", "--ros-args", "-p", f"x:={ros_value(value)}"])
    node = Node("read_back", context=context, automatically_declare_parameters_from_overrides=True)
    try:
        back = node.get_parameter("x").value
        assert type(back) is type(value)
        assert back == value or (math.isnan(value) and math.isnan(back))
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
